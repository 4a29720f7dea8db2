//! The special forms `if`, `while`, `switch` and `for`, and tree calls.

use rhai::Dynamic;

use crate::expr::EvalError;
use crate::status::Status;
use crate::tree::Tree;

/// Most elements a `for` takes from one range or list.
const MAX_LOOP_ELEMENTS: usize = 100_000;

impl Tree {
    /// Evaluates the condition once, when it starts; then the chosen branch to completion.
    /// No `else` and the condition false: FAILURE.
    pub(crate) fn if_node(&mut self, id: u32, fresh: bool, cond: u32, has_else: bool) -> Status {
        if fresh {
            let holds = match self.condition(cond) {
                Ok(b) => b,
                Err(err) => return self.failed(id, err),
            };
            if !holds && !has_else {
                return Status::Failure;
            }
            self.node_mut(id).cursor = u32::from(!holds);
        }
        let branch = self.kid(id, self.nodes[id as usize].cursor);
        self.tick_node(branch)
    }

    /// Evaluates the condition every tick: the body while it holds, the `else` branch (or
    /// FAILURE) while it does not; switching branch halts the other.
    pub(crate) fn while_node(&mut self, id: u32, cond: u32, has_else: bool) -> Status {
        let holds = match self.condition(cond) {
            Ok(b) => b,
            Err(err) => {
                self.halt_kids_except(id, None);
                return self.failed(id, err);
            }
        };
        let branch = u32::from(!holds);
        self.halt_kids_except(id, Some(branch));
        if !holds && !has_else {
            return Status::Failure;
        }
        self.node_mut(id).cursor = branch;
        let kid = self.kid(id, branch);
        self.tick_node(kid)
    }

    /// Evaluates the subject once, when it starts; then the first matching arm to
    /// completion. No match: FAILURE.
    pub(crate) fn switch(&mut self, id: u32, fresh: bool, subject: u32, arms: u32) -> Status {
        if fresh {
            let value = match self.eval_script(subject) {
                Ok(v) => v,
                Err(err) => return self.failed(id, err),
            };
            let arm = self.switches[arms as usize].patterns.iter().find_map(|(pattern, arm)| match pattern {
                None => Some(*arm),
                Some(p) => same_value(p, &value).then_some(*arm),
            });
            let Some(arm) = arm else { return Status::Failure };
            self.node_mut(id).cursor = arm;
        }
        let kid = self.kid(id, self.nodes[id as usize].cursor);
        self.tick_node(kid)
    }

    /// Evaluates the list once, when it starts; then the body once per element, as a
    /// sequence: FAILURE stops the loop, after the last element SUCCESS.
    pub(crate) fn for_node(&mut self, id: u32, fresh: bool, iter: u32, state: u32) -> Status {
        if fresh {
            let value = match self.eval_script(iter) {
                Ok(v) => v,
                Err(err) => return self.failed(id, err),
            };
            let items = match elements(value) {
                Ok(items) => items,
                Err(err) => return self.failed(id, err),
            };
            self.loops[state as usize].items = items;
            self.node_mut(id).cursor = 0;
        }
        let body = self.kid(id, 0);
        loop {
            let at = self.nodes[id as usize].cursor as usize;
            let state_ref = &self.loops[state as usize];
            let Some(item) = state_ref.items.get(at).cloned() else { break };
            let (var, name) = (state_ref.var, state_ref.var_name.clone());
            if self.status_of(body) != Status::Running {
                self.bind(id, var, &name, item);
            }
            match self.tick_node(body) {
                Status::Success => self.node_mut(id).cursor += 1,
                Status::Running => return Status::Running,
                Status::Failure | Status::Idle => {
                    self.loops[state as usize].items.clear();
                    return Status::Failure;
                }
            }
        }
        self.loops[state as usize].items.clear();
        Status::Success
    }

    /// A tree call: when it starts, evaluate the arguments in the caller's scope, clear
    /// the callee's names, set the parameters in order (a default may read the ones
    /// before it); then tick its body.
    pub(crate) fn call(&mut self, id: u32, fresh: bool, frame: u32) -> Status {
        // `main`'s names are set once, when the run starts, and keep their values from
        // one run of the root to the next, like a BehaviorTree.CPP root blackboard.
        let is_root = id == self.root;
        let initialise = if is_root { self.nodes[id as usize].count == 0 } else { fresh };
        if initialise {
            if let Err(err) = self.set_parameters(frame) {
                return self.failed(id, err);
            }
            self.node_mut(id).count = 1;
        }
        let body = self.kid(id, 0);
        self.tick_node(body)
    }

    fn set_parameters(&mut self, frame: u32) -> Result<(), EvalError> {
        let count = self.frames[frame as usize].params.len();
        let mut given = Vec::with_capacity(count);
        for i in 0..count {
            let param = &self.frames[frame as usize].params[i];
            given.push(if param.is_default {
                None
            } else {
                let src = param.src.clone();
                Some(self.eval_src(&src)?)
            });
        }
        let (start, len) = (self.frames[frame as usize].start, self.frames[frame as usize].len);
        self.bb.clear_range(start, len);
        for (i, value) in given.into_iter().enumerate() {
            let slot = self.frames[frame as usize].params[i].slot;
            let value = match value {
                Some(value) => value,
                None => {
                    let src = self.frames[frame as usize].params[i].src.clone();
                    self.eval_src(&src)?
                }
            };
            self.bb.set_local(slot, value);
        }
        Ok(())
    }

    fn condition(&mut self, cond: u32) -> Result<bool, EvalError> {
        self.eval_condition(cond)
    }
}

/// Pattern equality: same type and value; an int pattern also matches the same float.
fn same_value(pattern: &Dynamic, value: &Dynamic) -> bool {
    if let (Ok(a), Ok(b)) = (pattern.as_int(), value.as_int()) {
        return a == b;
    }
    if let (Some(a), Some(b)) = (crate::tree::number(pattern), crate::tree::number(value)) {
        return a == b;
    }
    if let (Ok(a), Ok(b)) = (pattern.as_bool(), value.as_bool()) {
        return a == b;
    }
    if pattern.is_string() && value.is_string() {
        return pattern.to_string() == value.to_string();
    }
    false
}

/// The elements of a list or a range, at most [`MAX_LOOP_ELEMENTS`].
fn elements(value: Dynamic) -> Result<Vec<Dynamic>, EvalError> {
    let too_many = || EvalError::Limit(format!("`for` over more than {MAX_LOOP_ELEMENTS} elements"));
    if value.is_array() {
        let items = value.into_array().map_err(|t| EvalError::Runtime(format!("expected a list, found {t}")))?;
        return if items.len() > MAX_LOOP_ELEMENTS { Err(too_many()) } else { Ok(items) };
    }
    if let Some(range) = value.read_lock::<std::ops::Range<i64>>().map(|r| r.clone()) {
        if range.end.saturating_sub(range.start) > MAX_LOOP_ELEMENTS as i64 {
            return Err(too_many());
        }
        return Ok(range.map(Dynamic::from_int).collect());
    }
    if let Some(range) = value.read_lock::<std::ops::RangeInclusive<i64>>().map(|r| r.clone()) {
        if range.end().saturating_sub(*range.start()) >= MAX_LOOP_ELEMENTS as i64 {
            return Err(too_many());
        }
        return Ok(range.map(Dynamic::from_int).collect());
    }
    Err(EvalError::Runtime(format!("`for` needs a list or a range, found {}", value.type_name())))
}
