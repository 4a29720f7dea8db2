//! `arbor bench [WORKLOAD]`: ticks the workloads W1–W5 of `shared/bench/WORKLOADS.md`,
//! built from `.tree` sources, and prints one `RESULT` line each in the peers' format, so
//! a log can hold Arbor and the peer engines measured in the same rounds.
//!
//! Method (the peers'): tick once and check the root's status; warm up for 0.3 ×
//! `BENCH_SECS`; then `BENCH_RUNS` runs of at least `BENCH_SECS` seconds each, ticking in
//! batches that double until a batch is 1/20 of a run; a run's value is its time per tick,
//! and the median run is printed. `BENCH_TICKS=N` ticks exactly N times, untimed, for
//! callgrind. Tracing is off.

#![allow(clippy::disallowed_methods, reason = "a benchmark measures wall-clock time; trees never see it")]

use std::time::{Duration, Instant};

use runtime::run::FixedClock;
use runtime::workloads::{self, Workload};
use runtime::{CompileOptions, Time, Tree};

use super::Outcome;
use crate::output::{eprint_str, print_str};

/// Tick the benchmark workloads and print RESULT lines.
#[derive(Debug, Clone, clap::Args)]
pub struct Args {
    /// Only workloads whose name contains this (exact when it ends with `$`), e.g. `W5`
    #[arg(value_name = "WORKLOAD")]
    pub filter: Option<String>,
}

struct Settings {
    runs: usize,
    secs: f64,
    fixed_ticks: Option<u64>,
}

fn env_or<T: std::str::FromStr>(name: &str, default: T) -> T {
    std::env::var(name).ok().and_then(|v| v.parse().ok()).unwrap_or(default)
}

fn wanted(filter: Option<&str>, name: &str) -> bool {
    match filter {
        None => true,
        Some(f) => match f.strip_suffix('$') {
            Some(exact) => name == exact,
            None => name.contains(f),
        },
    }
}

pub fn run(args: &Args) -> Outcome {
    let settings = Settings {
        runs: env_or("BENCH_RUNS", 7_usize).max(1),
        secs: env_or("BENCH_SECS", 1.0_f64).max(0.001),
        fixed_ticks: std::env::var("BENCH_TICKS").ok().and_then(|v| v.parse().ok()),
    };
    let mut cases: Vec<(Workload, CompileOptions, &str)> = Vec::new();
    for workload in workloads::all() {
        let is_script = workload.name == "W5-script";
        cases.push((workload, CompileOptions::default(), ""));
        if is_script {
            // the same conditions through rhai, to measure the native fast path against it
            let native_off = CompileOptions { native_fast_path: false, ..CompileOptions::default() };
            cases.push((workloads::script(), native_off, "-rhai"));
        }
    }
    let mut outcome = Outcome::Clean;
    for (workload, options, suffix) in cases {
        let name = format!("{}{suffix}", workload.name);
        if !wanted(args.filter.as_deref(), &name) {
            continue;
        }
        let mut tree = match build(&workload, &options) {
            Ok(tree) => tree,
            Err(why) => {
                eprint_str(&format!("error: workload {name} does not compile: {why}\n"));
                outcome = Outcome::Failed;
                continue;
            }
        };
        let clock = FixedClock(Time::ZERO);
        let status = tree.tick(&clock);
        if status != workload.expect {
            eprint_str(&format!("error: workload {name}: root answered {status}, expected {}\n", workload.expect));
            outcome = Outcome::Failed;
            continue;
        }
        let mut tick = || {
            std::hint::black_box(tree.tick(&clock));
        };
        if let Some(n) = settings.fixed_ticks {
            for _ in 0..n {
                tick();
            }
            print_str(&format!("TICKS peer=arbor workload={name} visits={} ticks={n}\n", workload.visits));
            continue;
        }
        one_run((settings.secs * 0.3).max(0.05), &mut tick);
        let (mut wall, mut cpu): (Vec<f64>, Vec<f64>) =
            (0..settings.runs).map(|_| one_run(settings.secs, &mut tick)).unzip();
        let median_wall = median(&mut wall);
        let median_cpu = median(&mut cpu);
        print_str(&format!(
            "RESULT peer=arbor workload={name} visits={} runs={} ns_tick_median={median_wall:.1} ns_tick_min={:.1} ns_tick_max={:.1} ticks_per_s={:.1} ns_per_visit={:.3} cpu_ns_tick_median={median_cpu:.1}\n",
            workload.visits,
            wall.len(),
            wall.first().copied().unwrap_or(0.0),
            wall.last().copied().unwrap_or(0.0),
            1e9 / median_wall,
            median_wall / workload.visits as f64,
        ));
    }
    print_str(&format!("# arena: {} bytes per compiled node\n", Tree::arena_bytes_per_node()));
    outcome
}

/// Checks and compiles a workload's source.
pub fn build(workload: &Workload, options: &CompileOptions) -> Result<Tree, String> {
    runtime::compile_source("bench.tree", &workload.source, &crate::program::registry(), options)
        .map_err(|diags| diags.first().map(|d| d.message.clone()).unwrap_or_default())
}

/// One timed run: (wall ns per tick, thread-CPU ns per tick).
fn one_run(secs: f64, tick: &mut dyn FnMut()) -> (f64, f64) {
    let target = Duration::from_secs_f64(secs);
    let mut batch: u64 = 1;
    let mut ticks: u64 = 0;
    let start = Instant::now();
    let cpu_start = thread_cpu_ns();
    loop {
        for _ in 0..batch {
            tick();
        }
        ticks += batch;
        let elapsed = start.elapsed();
        if elapsed >= target {
            let cpu = thread_cpu_ns().saturating_sub(cpu_start) as f64;
            return (elapsed.as_nanos() as f64 / ticks as f64, cpu / ticks as f64);
        }
        if elapsed < target / 20 {
            batch *= 2;
        }
    }
}

/// CPU time of this thread in ns, from `/proc/thread-self/schedstat` (Linux); 0 elsewhere.
fn thread_cpu_ns() -> u64 {
    std::fs::read_to_string("/proc/thread-self/schedstat")
        .ok()
        .and_then(|s| s.split_whitespace().next().and_then(|n| n.parse().ok()))
        .unwrap_or(0)
}

fn median(values: &mut [f64]) -> f64 {
    values.sort_by(f64::total_cmp);
    match values.len() {
        0 => 0.0,
        n if n % 2 == 1 => values[n / 2],
        n => (values[n / 2 - 1] + values[n / 2]) / 2.0,
    }
}
