//! The run loop: tick at a fixed rate of simulated time until the root finishes or a limit.

use crate::clock::{Clock, SimClock, Time};
use crate::status::Status;
use crate::trace::Event;
use crate::tree::Tree;

/// Without `--ticks` or `--until`, a run stops after this many ticks, so a tree that never
/// finishes cannot hang the command.
pub const DEFAULT_MAX_TICKS: u64 = 100_000;

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RunOptions {
    pub max_ticks: Option<u64>,
    /// Stop once simulated time reaches this.
    pub until: Option<Time>,
    /// Ticks per simulated second.
    pub hz: f64,
}

impl Default for RunOptions {
    fn default() -> Self {
        RunOptions { max_ticks: None, until: None, hz: 10.0 }
    }
}

/// How a run ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct RunSummary {
    /// The root's last answer; RUNNING when a limit stopped the run.
    pub status: Status,
    pub ticks: u64,
    /// Simulated time of the last tick.
    pub time: Time,
    pub faults: u32,
}

impl RunSummary {
    /// `ticks=12 status=SUCCESS time=1.10s faults=0`
    pub fn line(&self) -> String {
        format!("ticks={} status={} time={} faults={}", self.ticks, self.status, self.time, self.faults)
    }
}

/// Ticks `tree` from time zero. After each tick, `on_events` gets what happened. When a
/// limit stops a tree that still runs, everything running is halted (and the halts are
/// reported too), so skills stop cleanly.
pub fn run(tree: &mut Tree, options: &RunOptions, on_events: impl FnMut(&Tree, Vec<Event>)) -> RunSummary {
    run_with(tree, options, on_events, |_| {})
}

/// [`run`], calling `between(next)` after each tick that is followed by another, with the
/// time of the next tick: where a simulator advances the world to that time.
pub fn run_with(
    tree: &mut Tree,
    options: &RunOptions,
    mut on_events: impl FnMut(&Tree, Vec<Event>),
    mut between: impl FnMut(Time),
) -> RunSummary {
    let mut clock = SimClock::at_rate(options.hz);
    let max_ticks = match (options.max_ticks, options.until) {
        (Some(n), _) => n,
        (None, Some(_)) => u64::MAX,
        (None, None) => DEFAULT_MAX_TICKS,
    };
    let mut ticks = 0;
    let mut status = Status::Idle;
    let mut time = clock.now();
    if max_ticks == 0 {
        return RunSummary { status, ticks, time, faults: tree.faults() };
    }
    loop {
        time = clock.now();
        status = tree.tick(&clock);
        ticks += 1;
        let events = tree.take_events();
        on_events(tree, events);
        if status.is_finished() || ticks >= max_ticks {
            break;
        }
        clock.advance();
        if options.until.is_some_and(|until| clock.now() > until) {
            break;
        }
        between(clock.now());
    }
    if status == Status::Running {
        tree.halt(&FixedClock(time));
        let events = tree.take_events();
        on_events(tree, events);
    }
    RunSummary { status, ticks, time, faults: tree.faults() }
}

/// Several trees ticked together, one after another at each tick, as several robots in
/// one world run their own trees: like [`run_with`] for each, with `between(next)` called
/// once per tick for all of them. A tree that has finished is ticked no more; the run ends
/// when every tree has finished, or at a limit (which halts what still runs). `on_events`
/// gets each tree's index with its events. One summary per tree, in their order.
pub fn run_many(
    trees: &mut [Tree],
    options: &RunOptions,
    mut on_events: impl FnMut(usize, &Tree, Vec<Event>),
    mut between: impl FnMut(Time),
) -> Vec<RunSummary> {
    let mut clock = SimClock::at_rate(options.hz);
    let max_ticks = match (options.max_ticks, options.until) {
        (Some(n), _) => n,
        (None, Some(_)) => u64::MAX,
        (None, None) => DEFAULT_MAX_TICKS,
    };
    let mut summaries: Vec<RunSummary> = trees
        .iter()
        .map(|tree| RunSummary { status: Status::Idle, ticks: 0, time: clock.now(), faults: tree.faults() })
        .collect();
    if max_ticks == 0 {
        return summaries;
    }
    let mut ticks = 0;
    loop {
        let time = clock.now();
        for (index, (tree, summary)) in trees.iter_mut().zip(&mut summaries).enumerate() {
            if summary.status.is_finished() {
                continue;
            }
            summary.status = tree.tick(&clock);
            summary.ticks += 1;
            summary.time = time;
            let events = tree.take_events();
            on_events(index, tree, events);
        }
        ticks += 1;
        if summaries.iter().all(|s| s.status.is_finished()) || ticks >= max_ticks {
            break;
        }
        clock.advance();
        if options.until.is_some_and(|until| clock.now() > until) {
            break;
        }
        between(clock.now());
    }
    for (index, (tree, summary)) in trees.iter_mut().zip(&mut summaries).enumerate() {
        if summary.status == Status::Running {
            tree.halt(&FixedClock(summary.time));
            let events = tree.take_events();
            on_events(index, tree, events);
        }
        summary.faults = tree.faults();
    }
    summaries
}

/// Several trees' summaries as one: FAILURE if any failed, else RUNNING if any still
/// runs, else SUCCESS (IDLE when none ticked); the most ticks, the latest time, every
/// fault.
pub fn combined(summaries: &[RunSummary]) -> RunSummary {
    let any = |status: Status| summaries.iter().any(|s| s.status == status);
    let status = if any(Status::Failure) {
        Status::Failure
    } else if any(Status::Running) {
        Status::Running
    } else if any(Status::Idle) || summaries.is_empty() {
        Status::Idle
    } else {
        Status::Success
    };
    RunSummary {
        status,
        ticks: summaries.iter().map(|s| s.ticks).max().unwrap_or(0),
        time: summaries.iter().map(|s| s.time).max().unwrap_or_default(),
        faults: summaries.iter().map(|s| s.faults).sum(),
    }
}

/// A clock stopped at one time.
pub struct FixedClock(pub Time);

impl Clock for FixedClock {
    fn now(&self) -> Time {
        self.0
    }
}
