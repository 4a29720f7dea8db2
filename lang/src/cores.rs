//! Sharing large inputs between cores, for the parser and the checker: how many threads
//! to use, and contiguous runs of items of about equal weight, one per thread.

/// Inputs smaller than this (in bytes of source) are handled on one thread: starting
/// threads costs more than it saves.
pub(crate) const PARALLEL_FROM_BYTES: usize = 64 * 1024;

/// Threads worth starting on this machine: its cores, at most 8.
pub(crate) fn threads() -> usize {
    std::thread::available_parallelism().map_or(1, std::num::NonZeroUsize::get).min(8)
}

/// Cuts `items` into at most `parts` contiguous runs whose weights are about equal, in
/// order, so that joining the results of the runs keeps the items' order.
pub(crate) fn balanced_runs<T>(items: &[T], parts: usize, weight: impl Fn(&T) -> usize) -> Vec<&[T]> {
    let total: usize = items.iter().map(&weight).sum();
    let per_part = total / parts.max(1) + 1;
    let mut runs = Vec::new();
    let (mut first, mut size) = (0, 0);
    for (i, item) in items.iter().enumerate() {
        size += weight(item);
        if size >= per_part || i + 1 == items.len() {
            runs.push(&items[first..=i]);
            first = i + 1;
            size = 0;
        }
    }
    runs
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn runs_are_contiguous_and_about_equal() {
        let items = [5, 1, 1, 1, 1, 1, 5, 5];
        // 20 in all, so a run ends once it holds 11 or more
        let runs = balanced_runs(&items, 2, |n| *n);
        assert_eq!(runs, [&[5, 1, 1, 1, 1, 1, 5][..], &[5][..]]);
        assert_eq!(balanced_runs(&items, 1, |n| *n), [&items[..]]);
        assert!(balanced_runs(&[] as &[usize], 2, |n| *n).is_empty());
    }
}
