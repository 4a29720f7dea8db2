//! Decorators: one child, whose result they change, repeat, limit or delay.

use crate::status::Status;
use crate::tree::Tree;

/// `once`'s stored result in `Node::count`.
const NOT_DONE: i64 = 0;
const DONE_SUCCESS: i64 = 1;
const DONE_FAILURE: i64 = 2;

impl Tree {
    fn child(&self, id: u32) -> u32 {
        self.kid(id, 0)
    }

    /// `invert`: what it does is the description of [`INVERT`](lang::catalog::nodes::INVERT).
    pub(crate) fn invert(&mut self, id: u32) -> Status {
        match self.tick_node(self.child(id)) {
            Status::Success => Status::Failure,
            Status::Failure | Status::Idle => Status::Success,
            Status::Running => Status::Running,
        }
    }

    /// `force_success` and `force_failure` ([`FORCE_SUCCESS`](lang::catalog::nodes::FORCE_SUCCESS)): a finished child gives `forced`.
    pub(crate) fn force(&mut self, id: u32, forced: Status) -> Status {
        match self.tick_node(self.child(id)) {
            Status::Success | Status::Failure | Status::Idle => forced,
            Status::Running => Status::Running,
        }
    }

    /// `repeat`: what it does is the description of [`REPEAT`](lang::catalog::nodes::REPEAT).
    pub(crate) fn repeat(&mut self, id: u32, fresh: bool, times: u32) -> Status {
        self.again(id, fresh, times, Status::Success)
    }

    /// `retry`: what it does is the description of [`RETRY`](lang::catalog::nodes::RETRY).
    pub(crate) fn retry(&mut self, id: u32, fresh: bool, attempts: u32) -> Status {
        self.again(id, fresh, attempts, Status::Failure)
    }

    /// `repeat` (`again` = SUCCESS) and `retry` (`again` = FAILURE): start the child again
    /// each time it answers `again`, up to the limit; the other result ends it at once.
    fn again(&mut self, id: u32, fresh: bool, limit_arg: u32, again: Status) -> Status {
        if fresh {
            let limit = match self.int_arg(limit_arg, -1) {
                Ok(n) => n,
                Err(err) => return self.failed(id, err),
            };
            let node = self.node_mut(id);
            node.limit = limit;
            node.count = 0;
        }
        loop {
            let node = &self.nodes[id as usize];
            if node.limit >= 0 && node.count >= node.limit {
                self.node_mut(id).count = 0;
                return again;
            }
            let child = self.child(id);
            let was_running = self.status_of(child) == Status::Running;
            match self.tick_node(child) {
                Status::Running => return Status::Running,
                status @ (Status::Success | Status::Failure | Status::Idle) if status == again => {
                    let node = self.node_mut(id);
                    node.count += 1;
                    if node.limit >= 0 && node.count >= node.limit {
                        node.count = 0;
                        return again;
                    }
                    if !was_running {
                        return Status::Running;
                    }
                }
                Status::Success | Status::Failure | Status::Idle => {
                    self.node_mut(id).count = 0;
                    return if again == Status::Success { Status::Failure } else { Status::Success };
                }
            }
        }
    }

    /// `timeout`: what it does is the description of [`TIMEOUT`](lang::catalog::nodes::TIMEOUT).
    pub(crate) fn timeout(&mut self, id: u32, fresh: bool, after: u32) -> Status {
        if fresh {
            if let Err(err) = self.start_timer(id, after) {
                return self.failed(id, err);
            }
        }
        if self.elapsed(id) >= self.nodes[id as usize].limit {
            let child = self.child(id);
            self.halt_node(child);
            return Status::Failure;
        }
        self.tick_node(self.child(id))
    }

    /// `delay`: what it does is the description of [`DELAY`](lang::catalog::nodes::DELAY).
    pub(crate) fn delay(&mut self, id: u32, fresh: bool, by: u32) -> Status {
        if fresh {
            if let Err(err) = self.start_timer(id, by) {
                return self.failed(id, err);
            }
            self.node_mut(id).count = 0;
        }
        if self.nodes[id as usize].count == 0 {
            if self.elapsed(id) < self.nodes[id as usize].limit {
                return Status::Running;
            }
            self.node_mut(id).count = 1;
        }
        self.tick_node(self.child(id))
    }

    /// `once`: what it does is the description of [`ONCE`](lang::catalog::nodes::ONCE).
    pub(crate) fn once(&mut self, id: u32) -> Status {
        match self.nodes[id as usize].count {
            DONE_SUCCESS => return Status::Success,
            DONE_FAILURE => return Status::Failure,
            _ => {}
        }
        let status = self.tick_node(self.child(id));
        let node = self.node_mut(id);
        node.count = match status {
            Status::Success => DONE_SUCCESS,
            Status::Failure => DONE_FAILURE,
            Status::Running | Status::Idle => NOT_DONE,
        };
        status
    }

    /// `cooldown`: what it does is the description of [`COOLDOWN`](lang::catalog::nodes::COOLDOWN).
    ///
    /// `count` is 1 once the child has finished, `since` when it did.
    pub(crate) fn cooldown(&mut self, id: u32, period: u32) -> Status {
        let child = self.child(id);
        if self.status_of(child) != Status::Running {
            let limit = match self.duration_arg(period) {
                Ok(n) => n,
                Err(err) => return self.failed(id, err),
            };
            if self.nodes[id as usize].count == 1 && self.elapsed(id) < limit {
                return Status::Failure;
            }
        }
        let status = self.tick_node(child);
        if status.is_finished() {
            let now = self.now;
            let node = self.node_mut(id);
            node.count = 1;
            node.since = now;
        }
        status
    }

    /// `rate`: what it does is the description of [`RATE`](lang::catalog::nodes::RATE).
    ///
    /// when `1/hz` has passed since its last start; RUNNING meanwhile. `count` is 1 once
    /// the child has started, `since` when it last did.
    pub(crate) fn rate(&mut self, id: u32, hz: u32) -> Status {
        let child = self.child(id);
        if self.status_of(child) != Status::Running {
            let hz_value = match self.eval_arg(hz) {
                Ok(v) => v,
                Err(err) => return self.failed(id, err),
            };
            let Some(hz_value) = crate::tree::number(&hz_value).filter(|h| *h > 0.0) else {
                return self.failed(id, crate::expr::EvalError::Runtime("`hz` should be a number above 0".to_owned()));
            };
            let period = i64::try_from(crate::clock::nanos_of(1.0 / hz_value)).unwrap_or(i64::MAX);
            if self.nodes[id as usize].count == 1 && self.elapsed(id) < period {
                return Status::Running;
            }
            let now = self.now;
            let node = self.node_mut(id);
            node.count = 1;
            node.since = now;
        }
        self.tick_node(child)
    }

    /// `until_failure`: what it does is the description of [`UNTIL_FAILURE`](lang::catalog::nodes::UNTIL_FAILURE).
    pub(crate) fn until_failure(&mut self, id: u32) -> Status {
        match self.tick_node(self.child(id)) {
            Status::Success | Status::Running => Status::Running,
            Status::Failure | Status::Idle => Status::Failure,
        }
    }
}
