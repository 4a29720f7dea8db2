//! A confusion matrix over named labels and the figures read from it — accuracy, each
//! label's precision and recall — with the table `arbor eval` prints, shared by every
//! learned skill's evaluation.

use std::fmt::Write as _;

/// `counts[truth][answer]`, in `labels` order.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Confusion {
    pub labels: Vec<&'static str>,
    pub counts: Vec<Vec<usize>>,
}

impl Confusion {
    pub fn new(labels: Vec<&'static str>) -> Confusion {
        let n = labels.len();
        Confusion { labels, counts: vec![vec![0; n]; n] }
    }

    /// Counts one item; indices past the labels are ignored.
    pub fn add(&mut self, truth: usize, answer: usize) {
        if let Some(cell) = self.counts.get_mut(truth).and_then(|row| row.get_mut(answer)) {
            *cell += 1;
        }
    }

    /// How many items were counted.
    pub fn total(&self) -> usize {
        self.counts.iter().flatten().sum()
    }

    /// Items whose truth is in `rows`: how many were answered right, of how many.
    pub fn right(&self, rows: std::ops::Range<usize>) -> (usize, usize) {
        let right = rows.clone().map(|i| self.counts[i][i]).sum();
        let all = rows.map(|i| self.counts[i].iter().sum::<usize>()).sum();
        (right, all)
    }

    /// The share answered right, of all items.
    pub fn accuracy(&self) -> f64 {
        share(self.right(0..self.labels.len()))
    }

    /// Precision and recall of a label (`None` when nothing was answered as it, or when no
    /// item is it).
    pub fn precision_recall(&self, label: usize) -> (Option<f64>, Option<f64>) {
        let answered: usize = self.counts.iter().map(|row| row[label]).sum();
        let actual: usize = self.counts[label].iter().sum();
        let right = self.counts[label][label];
        ((answered > 0).then(|| share((right, answered))), (actual > 0).then(|| share((right, actual))))
    }

    /// Each label's precision, recall and count (`items` names what is counted), then the
    /// matrix.
    pub fn table(&self, items: &str) -> String {
        let width = self.labels.iter().map(|l| l.len()).max().unwrap_or(7).max(9);
        let figure = |x: Option<f64>| x.map_or_else(|| "-".to_string(), |x| format!("{x:.3}"));
        let mut out = String::new();
        let _ = writeln!(out, "{:<width$}  precision  recall  {items}", "label");
        for (i, label) in self.labels.iter().enumerate() {
            let (precision, recall) = self.precision_recall(i);
            let actual: usize = self.counts[i].iter().sum();
            let count_width = items.len();
            let _ = writeln!(
                out,
                "{label:<width$}  {:>9}  {:>6}  {actual:>count_width$}",
                figure(precision),
                figure(recall)
            );
        }
        let _ = writeln!(out, "\nconfusion (rows: the truth, columns: the answer)");
        let _ = write!(out, "{:<width$}", "");
        for label in &self.labels {
            let short: String = label.chars().take(8).collect();
            let _ = write!(out, " {short:>8}");
        }
        out.push('\n');
        for (label, row) in self.labels.iter().zip(&self.counts) {
            let _ = write!(out, "{label:<width$}");
            for count in row {
                let _ = write!(out, " {count:>8}");
            }
            out.push('\n');
        }
        out
    }
}

/// A classifier's answer: the index of the largest score (the first of equals).
pub fn argmax(values: &[f32]) -> usize {
    values.iter().enumerate().fold((0, f32::MIN), |best, (i, &v)| if v > best.1 { (i, v) } else { best }).0
}

/// `n / of`, 0 when there is nothing.
pub fn share((n, of): (usize, usize)) -> f64 {
    if of == 0 {
        0.0
    } else {
        n as f64 / of as f64
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn figures_follow_from_the_counts() {
        let mut confusion = Confusion::new(vec!["a", "b", "c"]);
        for (truth, answer) in [(0, 0), (0, 1), (1, 1), (9, 0)] {
            confusion.add(truth, answer);
        }
        assert_eq!(confusion.total(), 3);
        assert!((confusion.accuracy() - 2.0 / 3.0).abs() < 1e-12);
        assert_eq!(confusion.precision_recall(1), (Some(0.5), Some(1.0)));
        assert_eq!(confusion.precision_recall(0), (Some(1.0), Some(0.5)));
        assert_eq!(confusion.precision_recall(2), (None, None));
        let table = confusion.table("windows");
        assert!(
            table.starts_with("label      precision  recall  windows\na              1.000   0.500        2\n"),
            "{table}"
        );
    }
}
