//! Composites: sequences, fallbacks, `parallel` and `parallel_all`, and Nav2's `pipeline_sequence`, `recovery`
//! and `round_robin`.

use crate::status::Status;
use crate::tree::Tree;

impl Tree {
    /// `sequence`: what it does is the description of [`SEQUENCE`](lang::catalog::nodes::SEQUENCE).
    pub(crate) fn sequence(&mut self, id: u32, fresh: bool) -> Status {
        self.in_order(id, fresh, Status::Success)
    }

    /// `sequence` (`go_on` = SUCCESS) and `fallback` (`go_on` = FAILURE): tick children
    /// in order while they answer `go_on`; resume at a running child; the other result
    /// halts the rest and ends the node with it.
    fn in_order(&mut self, id: u32, fresh: bool, go_on: Status) -> Status {
        if fresh {
            self.node_mut(id).cursor = 0;
        }
        let len = self.nodes[id as usize].len;
        let mut i = self.nodes[id as usize].cursor;
        while i < len {
            let kid = self.kid(id, i);
            match self.tick_node(kid) {
                Status::Running => {
                    self.node_mut(id).cursor = i;
                    return Status::Running;
                }
                status @ (Status::Success | Status::Failure | Status::Idle) if status == go_on => i += 1,
                status @ (Status::Success | Status::Failure | Status::Idle) => {
                    self.halt_kids_from(id, i + 1);
                    self.node_mut(id).cursor = 0;
                    return if status == Status::Idle { Status::Failure } else { status };
                }
            }
        }
        self.node_mut(id).cursor = 0;
        go_on
    }

    /// `reactive_sequence`: what it does is the description of [`REACTIVE_SEQUENCE`](lang::catalog::nodes::REACTIVE_SEQUENCE).
    pub(crate) fn reactive_sequence(&mut self, id: u32) -> Status {
        let len = self.nodes[id as usize].len;
        for i in 0..len {
            let kid = self.kid(id, i);
            match self.tick_node(kid) {
                Status::Success => {}
                Status::Running => {
                    self.halt_kids_except(id, Some(i));
                    return Status::Running;
                }
                Status::Failure | Status::Idle => {
                    self.halt_kids_except(id, None);
                    return Status::Failure;
                }
            }
        }
        Status::Success
    }

    /// `sequence_with_memory`: what it does is the description of [`SEQUENCE_WITH_MEMORY`](lang::catalog::nodes::SEQUENCE_WITH_MEMORY).
    pub(crate) fn sequence_with_memory(&mut self, id: u32) -> Status {
        let len = self.nodes[id as usize].len;
        let mut i = self.nodes[id as usize].cursor;
        while i < len {
            let kid = self.kid(id, i);
            match self.tick_node(kid) {
                Status::Success => i += 1,
                Status::Running => {
                    self.node_mut(id).cursor = i;
                    return Status::Running;
                }
                Status::Failure | Status::Idle => {
                    self.halt_kids_from(id, i + 1);
                    self.node_mut(id).cursor = i;
                    return Status::Failure;
                }
            }
        }
        self.node_mut(id).cursor = 0;
        Status::Success
    }

    /// `fallback`: what it does is the description of [`FALLBACK`](lang::catalog::nodes::FALLBACK).
    pub(crate) fn fallback(&mut self, id: u32, fresh: bool) -> Status {
        self.in_order(id, fresh, Status::Failure)
    }

    /// `reactive_fallback`: what it does is the description of [`REACTIVE_FALLBACK`](lang::catalog::nodes::REACTIVE_FALLBACK).
    pub(crate) fn reactive_fallback(&mut self, id: u32) -> Status {
        let len = self.nodes[id as usize].len;
        for i in 0..len {
            let kid = self.kid(id, i);
            match self.tick_node(kid) {
                Status::Failure | Status::Idle => {}
                Status::Running => {
                    self.halt_kids_except(id, Some(i));
                    return Status::Running;
                }
                Status::Success => {
                    self.halt_kids_except(id, None);
                    return Status::Success;
                }
            }
        }
        Status::Failure
    }

    /// `parallel`: what it does is the description of [`PARALLEL`](lang::catalog::nodes::PARALLEL).
    pub(crate) fn parallel(&mut self, id: u32, fresh: bool, success: u32, failure: u32) -> Status {
        let len = self.nodes[id as usize].len;
        if fresh {
            let need_success = match self.int_arg(success, -1) {
                Ok(n) => n,
                Err(err) => return self.failed(id, err),
            };
            let need_failure = match self.int_arg(failure, 1) {
                Ok(n) => n,
                Err(err) => return self.failed(id, err),
            };
            let node = self.node_mut(id);
            node.limit = from_the_end(need_success, len);
            node.count = from_the_end(need_failure, len);
            self.restart_finished_kids(id);
        }
        let (need_success, need_failure) = (self.nodes[id as usize].limit, self.nodes[id as usize].count);
        let (mut successes, mut failures) = (0_i64, 0_i64);
        for i in 0..len {
            match self.status_of(self.kid(id, i)) {
                Status::Success => successes += 1,
                Status::Failure => failures += 1,
                Status::Running | Status::Idle => {}
            }
        }
        let all = i64::from(len);
        let decided = |s: i64, f: i64| {
            if s >= need_success {
                Some(Status::Success)
            } else if f >= need_failure.max(1) || all - f < need_success {
                Some(Status::Failure)
            } else {
                None
            }
        };
        if let Some(status) = decided(successes, failures) {
            self.halt_kids_except(id, None);
            return status;
        }
        for i in 0..len {
            let kid = self.kid(id, i);
            if self.status_of(kid).is_finished() {
                continue;
            }
            match self.tick_node(kid) {
                Status::Success => successes += 1,
                Status::Failure | Status::Idle => failures += 1,
                Status::Running => {}
            }
            if let Some(status) = decided(successes, failures) {
                self.halt_kids_except(id, None);
                return status;
            }
        }
        Status::Running
    }

    /// Children finished in an earlier run of `id` start again from IDLE (the parallels
    /// skip a finished child within a run).
    fn restart_finished_kids(&mut self, id: u32) {
        for i in 0..self.nodes[id as usize].len {
            let kid = self.kid(id, i);
            if self.status_of(kid).is_finished() {
                self.node_mut(kid).status = Status::Idle;
            }
        }
    }

    /// `parallel_all`: what it does is the description of [`PARALLEL_ALL`](lang::catalog::nodes::PARALLEL_ALL).
    pub(crate) fn parallel_all(&mut self, id: u32, fresh: bool, max_failures: u32) -> Status {
        let len = self.nodes[id as usize].len;
        if fresh {
            let max_failures = match self.int_arg(max_failures, 1) {
                Ok(n) => n,
                Err(err) => return self.failed(id, err),
            };
            let (threshold, all) = (from_the_end(max_failures, len), i64::from(len));
            if threshold > all {
                let why = format!("`max_failures` is {threshold}, more than its {all} children: it could never fail");
                return self.failed(id, crate::expr::EvalError::Runtime(why));
            }
            self.node_mut(id).limit = threshold;
            self.restart_finished_kids(id);
        }
        let mut running = false;
        for i in 0..len {
            let kid = self.kid(id, i);
            if !self.status_of(kid).is_finished() && self.tick_node(kid) == Status::Running {
                running = true;
            }
        }
        if running {
            return Status::Running;
        }
        let failures = (0..len).filter(|&i| self.status_of(self.kid(id, i)) != Status::Success).count();
        if i64::try_from(failures).unwrap_or(i64::MAX) >= self.nodes[id as usize].limit {
            Status::Failure
        } else {
            Status::Success
        }
    }

    /// `pipeline_sequence`: what it does is the description of [`PIPELINE_SEQUENCE`](lang::catalog::nodes::PIPELINE_SEQUENCE).
    /// `cursor` is the furthest child that has answered RUNNING in this run.
    pub(crate) fn pipeline_sequence(&mut self, id: u32) -> Status {
        let len = self.nodes[id as usize].len;
        for i in 0..len {
            let kid = self.kid(id, i);
            match self.tick_node(kid) {
                Status::Success => {}
                Status::Running if i >= self.nodes[id as usize].cursor => {
                    self.node_mut(id).cursor = i;
                    return Status::Running;
                }
                // an earlier step still runs: the later ones go on meanwhile
                Status::Running => {}
                Status::Failure | Status::Idle => {
                    self.halt_kids_except(id, None);
                    self.node_mut(id).cursor = 0;
                    return Status::Failure;
                }
            }
        }
        self.halt_kids_except(id, None);
        self.node_mut(id).cursor = 0;
        Status::Success
    }

    /// `recovery`: what it does is the description of [`RECOVERY`](lang::catalog::nodes::RECOVERY).
    /// `cursor` is the child ticking (0 the action, 1 the recovery), `count` the recoveries
    /// made in this run.
    pub(crate) fn recovery(&mut self, id: u32, fresh: bool, retries: u32) -> Status {
        let retries = match self.int_arg(retries, 1) {
            Ok(n) => n,
            Err(err) => return self.failed(id, err),
        };
        if fresh {
            let node = self.node_mut(id);
            node.cursor = 0;
            node.count = 0;
        }
        let (action, recovery) = (self.kid(id, 0), self.kid(id, 1));
        let end = |tree: &mut Tree, status: Status| {
            tree.halt_kids_except(id, None);
            let node = tree.node_mut(id);
            node.cursor = 0;
            node.count = 0;
            status
        };
        // each pass ticks the action or a recovery; recoveries are bounded by `retries`
        loop {
            if self.nodes[id as usize].cursor == 0 {
                match self.tick_node(action) {
                    Status::Success => return end(self, Status::Success),
                    Status::Running => return Status::Running,
                    Status::Failure | Status::Idle if self.nodes[id as usize].count < retries => {
                        self.node_mut(id).cursor = 1;
                    }
                    Status::Failure | Status::Idle => return end(self, Status::Failure),
                }
            } else {
                match self.tick_node(recovery) {
                    Status::Running => return Status::Running,
                    Status::Success => {
                        let node = self.node_mut(id);
                        node.count += 1;
                        node.cursor = 0;
                    }
                    Status::Failure | Status::Idle => return end(self, Status::Failure),
                }
            }
        }
    }

    /// `round_robin`: what it does is the description of [`ROUND_ROBIN`](lang::catalog::nodes::ROUND_ROBIN).
    /// `cursor` is the child to tick, kept after a SUCCESS for the next run; `count` the
    /// children that failed in this run.
    pub(crate) fn round_robin(&mut self, id: u32, fresh: bool, wrap_around: u32) -> Status {
        let wrap_around = match self.bool_arg(wrap_around, false) {
            Ok(wrap) => wrap,
            Err(err) => return self.failed(id, err),
        };
        let len = self.nodes[id as usize].len;
        if fresh {
            self.node_mut(id).count = 0;
        }
        let end = |tree: &mut Tree, status: Status, next: u32| {
            tree.halt_kids_except(id, None);
            let node = tree.node_mut(id);
            node.cursor = next;
            node.count = 0;
            status
        };
        while self.nodes[id as usize].count < i64::from(len) {
            let at = self.nodes[id as usize].cursor.min(len.saturating_sub(1));
            let status = self.tick_node(self.kid(id, at));
            // the child after this one, and whether the run went past the last child
            let (next, past_the_end) = if at + 1 >= len { (0, true) } else { (at + 1, false) };
            match status {
                Status::Running => {
                    self.node_mut(id).cursor = at;
                    return Status::Running;
                }
                Status::Success => return end(self, Status::Success, next),
                Status::Failure | Status::Idle => {
                    let node = self.node_mut(id);
                    node.count += 1;
                    node.cursor = next;
                    if past_the_end && !wrap_around {
                        break;
                    }
                }
            }
        }
        end(self, Status::Failure, 0)
    }
}

/// A parallel's threshold of `children`, as BehaviorTree.CPP counts it: a negative one counts
/// from the end, -1 = all children.
fn from_the_end(threshold: i64, children: u32) -> i64 {
    let all = i64::from(children);
    if threshold < 0 {
        (all + threshold + 1).max(0)
    } else {
        threshold
    }
}
