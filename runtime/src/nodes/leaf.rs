//! Leaves: `wait`, `log`, `check`, `do` and skill calls. (`succeed`, `fail` and `running`
//! are answered in `Tree::tick_node` itself.)

use crate::skill::{Inputs, SkillContext};
use crate::status::Status;
use crate::trace::EventKind;
use crate::tree::Tree;

impl Tree {
    /// `wait`: what it does is the description of [`WAIT`](lang::catalog::nodes::WAIT).
    pub(crate) fn wait(&mut self, id: u32, fresh: bool, duration: u32) -> Status {
        if fresh {
            if let Err(err) = self.start_timer(id, duration) {
                return self.failed(id, err);
            }
        }
        if self.elapsed(id) >= self.nodes[id as usize].limit {
            Status::Success
        } else {
            Status::Running
        }
    }

    /// `log`: what it does is the description of [`LOG`](lang::catalog::nodes::LOG).
    ///
    /// The text is evaluated even with tracing off, so that a run's result never depends
    pub(crate) fn log(&mut self, id: u32, text: u32) -> Status {
        match self.eval_arg(text) {
            Ok(value) => {
                if self.tracing {
                    self.event(id, EventKind::Log(value.to_string()));
                }
                Status::Success
            }
            Err(err) => self.failed(id, err),
        }
    }

    /// SUCCESS when the expression is `true`; FAILURE otherwise.
    pub(crate) fn check(&mut self, id: u32, expr: u32) -> Status {
        match self.eval_condition(expr) {
            Ok(true) => Status::Success,
            Ok(false) => Status::Failure,
            Err(err) => self.failed(id, err),
        }
    }

    /// Runs the script; SUCCESS, or FAILURE on a run-time error.
    pub(crate) fn run_script(&mut self, id: u32, script: u32) -> Status {
        match self.exec_script(id, script) {
            Ok(()) => Status::Success,
            Err(err) => self.failed(id, err),
        }
    }

    /// A skill: `on_start` with its inputs when ticked from IDLE, `on_running` after.
    pub(crate) fn skill(&mut self, id: u32, fresh: bool, index: u32) -> Status {
        let index = index as usize;
        self.output = None;
        let result = if fresh {
            let count = self.skills[index].inputs.len();
            let mut values = std::mem::take(&mut self.input_buf);
            values.clear();
            for i in 0..count {
                let src = self.skills[index].inputs[i].clone();
                match self.eval_src(&src) {
                    Ok(value) => values.push(value),
                    Err(err) => {
                        self.input_buf = values;
                        return self.failed(id, err);
                    }
                }
            }
            let node = &mut self.skills[index];
            let inputs = Inputs { spec: node.spec, values: &values };
            let mut ctx = SkillContext { now: self.now, output: &mut self.output, messages: &mut self.skill_messages };
            let result = node.skill.on_start(&inputs, &mut ctx);
            self.input_buf = values;
            result
        } else {
            let node = &mut self.skills[index];
            let mut ctx = SkillContext { now: self.now, output: &mut self.output, messages: &mut self.skill_messages };
            node.skill.on_running(&mut ctx)
        };
        self.flush_skill_messages(id);
        let status = match result {
            Ok(Status::Idle) => {
                return self.fault(id, format!("skill `{}` answered IDLE", self.skills[index].spec.name));
            }
            Ok(status) => status,
            Err(err) => return self.fault(id, err.0),
        };
        if let Some((slot, name)) = self.skills[index].output.clone() {
            match status {
                Status::Success => match self.output.take() {
                    Some(value) => {
                        let spec = self.skills[index].spec;
                        if let Some(ty) = spec.output.filter(|ty| !fits(*ty, &value)) {
                            return self.fault(
                                id,
                                format!(
                                    "skill `{}` output {} for `{name}`, where its spec says {}",
                                    spec.name,
                                    value.type_name(),
                                    ty.name()
                                ),
                            );
                        }
                        self.bind(id, slot, &name, value);
                    }
                    None => {
                        return self.fault(
                            id,
                            format!(
                                "skill `{}` succeeded without an output for `{name}`",
                                self.skills[index].spec.name
                            ),
                        );
                    }
                },
                // a name bound by a skill that failed holds nothing
                Status::Failure => self.bb.clear_local(slot),
                Status::Running | Status::Idle => {}
            }
        }
        status
    }

    pub(crate) fn halt_skill(&mut self, id: u32, index: u32) {
        let Some(node) = self.skills.get_mut(index as usize) else { return };
        let mut ctx = SkillContext { now: self.now, output: &mut self.output, messages: &mut self.skill_messages };
        node.skill.on_halted(&mut ctx);
        self.output = None;
        self.flush_skill_messages(id);
    }

    /// Writes what a skill said and logged to the trace. `say` lines are always kept (a run
    /// shows what the robot says even with tracing off); logs and reasons only when tracing.
    fn flush_skill_messages(&mut self, id: u32) {
        if self.skill_messages.is_empty() {
            return;
        }
        let mut messages = std::mem::take(&mut self.skill_messages);
        for kind in messages.drain(..) {
            if self.tracing || matches!(kind, EventKind::Say(_)) {
                self.event(id, kind);
            }
        }
        self.skill_messages = messages;
    }
}

/// Whether a value a skill output is of the type its spec declares: the blackboard is
/// typed by the specs, and a skill that breaks its own is a fault, not a surprise later.
fn fits(ty: lang::catalog::PortType, value: &rhai::Dynamic) -> bool {
    use lang::catalog::PortType;
    match ty {
        PortType::Any => true,
        PortType::Int => value.is_int(),
        PortType::Bool => value.is_bool(),
        PortType::String => value.is_string(),
        PortType::Float | PortType::Duration | PortType::Angle | PortType::Distance => {
            value.is_float() || value.is_int()
        }
        PortType::List => value.is_array(),
        PortType::Map | PortType::Record(_) => value.is_map(),
        PortType::Place => value.is_string() || value.is_array() || value.is_map(),
        PortType::Person => value.is_string() || value.is_map(),
    }
}
