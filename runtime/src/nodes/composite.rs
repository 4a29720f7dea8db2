//! Composites: sequences, fallbacks and `parallel`.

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
            // as BehaviorTree.CPP: a negative threshold counts from the end, -1 = all children
            let all = i64::from(len);
            let threshold = |n: i64| if n < 0 { (all + n + 1).max(0) } else { n };
            let node = self.node_mut(id);
            node.limit = threshold(need_success);
            node.count = threshold(need_failure);
            // children finished in an earlier run of the parallel start again
            for i in 0..len {
                let kid = self.kid(id, i);
                if self.status_of(kid).is_finished() {
                    self.node_mut(kid).status = Status::Idle;
                }
            }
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
}
