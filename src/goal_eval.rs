//! `estimate_goal`'s measure: the goal model on trajectories of `crate::goal_data`, how
//! often its most probable intention is the person's after seeing 10 %, 20 %, … 100 % of
//! the walk (up to their arrival; a wanderer's whole watch), and the confusion at 50 %.
//!
//! Both `arbor train goal` (on the validation episodes) and `arbor eval goal` (on
//! trajectories of another seed) measure with it.

use skills::confusion::Confusion;
use skills::goal::model::{GoalModel, GoalModelError};
use skills::goal::observation::Observation;

use crate::goal_data::{Episode, GOALS};

/// The fractions of a walk observed, in tenths.
pub const TENTHS: std::ops::RangeInclusive<usize> = 1..=10;

/// An episode's symbols, and how many of them belong to the walk proper. Samples outside
/// the room (a track's estimate beyond a wall) are left out, as the skill leaves them out.
pub fn symbols(observation: &Observation, episode: &Episode) -> (Vec<usize>, usize) {
    let mut symbols = Vec::with_capacity(episode.samples.len());
    let mut walk = 0;
    for (i, sample) in episode.samples.iter().enumerate() {
        if let Ok(symbol) = observation.symbol(sample.position.x, sample.position.y, sample.velocity) {
            symbols.push(symbol);
            if i < episode.walk {
                walk = symbols.len();
            }
        }
    }
    (symbols, walk)
}

/// How many of a walk's `walk` symbols make `tenths` tenths of it (at least one).
pub fn observed(walk: usize, tenths: usize) -> usize {
    (walk * tenths).div_ceil(10).max(1)
}

/// The model's accuracy along the walk and its confusion at half way.
#[derive(Debug, Clone)]
pub struct GoalEvaluation {
    /// For each tenth in [`TENTHS`]: right, out of all.
    pub right: Vec<(usize, usize)>,
    /// At 50 % observed: truth (row) against the most probable intention (column).
    pub confusion: Confusion,
    /// The same at 80 % observed.
    pub confusion_late: Confusion,
    /// Episodes left out for having no walk seen at all.
    pub unseen: usize,
}

impl GoalEvaluation {
    pub fn accuracy(&self, tenths: usize) -> f64 {
        let (right, all) = self.right[tenths - 1];
        right as f64 / all.max(1) as f64
    }

    pub fn trajectories(&self) -> usize {
        self.right[0].1
    }
}

fn most_probable(probabilities: &[f64]) -> usize {
    probabilities.iter().enumerate().max_by(|a, b| a.1.total_cmp(b.1)).map_or(0, |(i, _)| i)
}

/// Measures `model` on `episodes`.
pub fn evaluate<'a>(
    model: &GoalModel,
    episodes: impl IntoIterator<Item = &'a Episode>,
) -> Result<GoalEvaluation, GoalModelError> {
    let labels: Vec<&str> = model.intentions().iter().map(|i| i.label.as_str()).collect();
    if labels != GOALS {
        return Err(GoalModelError::Format(format!(
            "its intentions are {labels:?}, the living room's trajectories {GOALS:?}"
        )));
    }
    let mut right = vec![(0, 0); TENTHS.count()];
    let mut confusion = Confusion::new(GOALS.to_vec());
    let mut confusion_late = Confusion::new(GOALS.to_vec());
    let mut unseen = 0;
    for episode in episodes {
        let (symbols, walk) = symbols(model.observation(), episode);
        if walk == 0 {
            unseen += 1;
            continue;
        }
        let mut filter = model.filter();
        let mut seen = 0;
        for tenths in TENTHS {
            let until = observed(walk, tenths);
            while seen < until {
                model.observe(&mut filter, symbols[seen])?;
                seen += 1;
            }
            let guess = most_probable(filter.probabilities());
            let slot = &mut right[tenths - 1];
            slot.1 += 1;
            if guess == episode.goal {
                slot.0 += 1;
            }
            match tenths {
                5 => confusion.add(episode.goal, guess),
                8 => confusion_late.add(episode.goal, guess),
                _ => {}
            }
        }
    }
    Ok(GoalEvaluation { right, confusion, confusion_late, unseen })
}

/// The accuracy curve as a table: one row per tenth.
pub fn curve_table(evaluation: &GoalEvaluation) -> String {
    let mut out = String::from("observed  accuracy\n");
    for tenths in TENTHS {
        out.push_str(&format!("{:>7}%  {:.3}\n", tenths * 10, evaluation.accuracy(tenths)));
    }
    out
}

/// The report of `arbor eval goal`: the curve, the confusion at half way, the last line.
pub fn render(evaluation: &GoalEvaluation) -> String {
    let unseen = if evaluation.unseen > 0 {
        format!("{} trajectories left out: the tracker never saw their walk\n", evaluation.unseen)
    } else {
        String::new()
    };
    format!(
        "{}\nat 50 % observed:\n{}\nat 80 % observed:\n{}{unseen}accuracy at 80 % observed: {:.3}\naccuracy: {:.3} ({} trajectories)\n",
        curve_table(evaluation),
        evaluation.confusion.table("trajectories"),
        evaluation.confusion_late.table("trajectories"),
        evaluation.accuracy(8),
        evaluation.accuracy(5),
        evaluation.trajectories()
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_tenth_of_a_walk_is_at_least_one_observation_and_all_of_it_is_all() {
        assert_eq!(observed(35, 1), 4);
        assert_eq!(observed(35, 10), 35);
        assert_eq!(observed(3, 1), 1);
        assert_eq!(observed(20, 5), 10);
    }
}
