//! Ticking W1–W4 allocates nothing once they are warm: a counting global allocator sees
//! zero allocations over 100 ticks of each. (One test only in this file: the counter is
//! global, and tests run on several threads.)

use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};

use arbor_runtime::run::FixedClock;
use arbor_runtime::{workloads, CompileOptions, Registry, Time};

mod support;

struct Counting;

static COUNTING: AtomicBool = AtomicBool::new(false);
static ALLOCATIONS: AtomicUsize = AtomicUsize::new(0);

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        if COUNTING.load(Ordering::Relaxed) {
            ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
        }
        // SAFETY: forwarded unchanged to the system allocator.
        unsafe { System.alloc(layout) }
    }

    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: `ptr` came from `System.alloc` with this layout.
        unsafe { System.dealloc(ptr, layout) }
    }

    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        if COUNTING.load(Ordering::Relaxed) {
            ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
        }
        // SAFETY: forwarded unchanged to the system allocator.
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

#[test]
fn ticking_the_workloads_allocates_nothing() {
    let registry = Registry::new();
    let clock = FixedClock(Time::ZERO);
    let mut counts = Vec::new();
    for workload in [workloads::flat(), workloads::deep(), workloads::running(), workloads::blackboard()] {
        let mut tree = support::build(&workload.source, &registry, &CompileOptions::default());
        for _ in 0..3 {
            assert_eq!(tree.tick(&clock), workload.expect, "{}", workload.name);
        }
        ALLOCATIONS.store(0, Ordering::Relaxed);
        COUNTING.store(true, Ordering::Relaxed);
        for _ in 0..100 {
            tree.tick(&clock);
        }
        COUNTING.store(false, Ordering::Relaxed);
        counts.push((workload.name, ALLOCATIONS.load(Ordering::Relaxed)));
    }
    assert_eq!(counts, [("W1-flat", 0), ("W2-deep", 0), ("W3-running", 0), ("W4-blackboard", 0)]);
}
