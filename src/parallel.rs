//! Independent jobs on every core, their results in order: the episodes of the
//! evaluations and of the training data.

use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;

/// Runs `job(i)` for every `i` below `count`, as many at once as there are cores, and
/// returns the results in index order. On a terminal a bar on stderr counts the jobs done.
pub fn in_order<T: Send>(count: usize, job: impl Fn(usize) -> T + Sync) -> Vec<T> {
    let bar = crate::output::progress(count, "episodes");
    let next = AtomicUsize::new(0);
    let results: Mutex<Vec<Option<T>>> = Mutex::new((0..count).map(|_| None).collect());
    let workers = std::thread::available_parallelism().map_or(1, |n| n.get()).min(count.max(1));
    std::thread::scope(|scope| {
        for _ in 0..workers {
            scope.spawn(|| loop {
                let index = next.fetch_add(1, Ordering::Relaxed);
                if index >= count {
                    break;
                }
                let result = job(index);
                bar.inc(1);
                if let Some(slot) = results.lock().unwrap_or_else(|p| p.into_inner()).get_mut(index) {
                    *slot = Some(result);
                }
            });
        }
    });
    bar.finish_and_clear();
    // every index below `count` was taken by one worker, which filled its slot
    results.into_inner().unwrap_or_else(|p| p.into_inner()).into_iter().flatten().collect()
}

#[cfg(test)]
mod tests {
    #[test]
    fn results_come_back_in_order() {
        assert_eq!(super::in_order(50, |i| i * i), (0..50).map(|i| i * i).collect::<Vec<_>>());
        assert!(super::in_order(0, |i| i).is_empty());
    }
}
