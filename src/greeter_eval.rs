//! `arbor eval corridor_greeter`: the corridor greeter mission scored on generated visits.
//!
//! Each episode is the mission's own tree and hall with its people replaced by three
//! visitors who come one after another, each acting out an interaction drawn at random,
//! people drawn as `arbor train intention` draws them (with the evaluation's seed: none
//! of them trained). What the robot did while each visitor was in the hall is read from
//! the trace — a greeting (`say "Hello`), stepping aside (its `step_aside` tree starting),
//! or nothing — and compared with what the mission means to do: greet those who come to
//! it (`meeting`, `towards_*`), step aside for those who would pass (`avoiding_*`), and do
//! nothing for the others.

use std::fmt::Write as _;

use runtime::run::RunOptions;

use sim::rng::{SimRng, Stream};
use skills::intention::Intention;

use crate::intention_data::{Walker, DISTANCE};
use crate::mission::generated::{EpisodeError, Generated};

const TREE: &str = include_str!("../examples/corridor_greeter/mission.tree");
const WORLD: &str = include_str!("../examples/corridor_greeter/world.yaml");

/// Visitors an episode, and the seconds between their arrivals (each stays 12 s).
const VISITORS: usize = 3;
const SPACING: f64 = 13.0;

/// What the robot did about a visitor.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Action {
    Greeted,
    SteppedAside,
    Nothing,
}

impl Action {
    fn name(self) -> &'static str {
        match self {
            Action::Greeted => "greeted",
            Action::SteppedAside => "stepped aside",
            Action::Nothing => "did nothing",
        }
    }
}

/// What the mission means to do about someone acting out `intention`.
pub fn intended(intention: Intention) -> Action {
    match intention {
        Intention::Meeting | Intention::TowardsLeft | Intention::TowardsRight => Action::Greeted,
        Intention::AvoidingLeft | Intention::AvoidingRight => Action::SteppedAside,
        Intention::CrossingLeft | Intention::CrossingRight | Intention::Leaving | Intention::Standing => {
            Action::Nothing
        }
    }
}

/// Why the greeter's episodes did not run.
pub type GreeterEvalError = EpisodeError;

/// Every visitor: what they acted out, and what the robot did.
#[derive(Debug, Clone, PartialEq)]
pub struct GreeterReport {
    pub visits: Vec<(Intention, Action)>,
}

/// Runs `episodes` episodes of seed `seed`.
pub fn evaluate(episodes: usize, seed: u64) -> Result<GreeterReport, GreeterEvalError> {
    let mission = Generated::new(TREE, WORLD, episodes)?;
    let mut visits = Vec::with_capacity(episodes * VISITORS);
    for episode in 0..episodes {
        let mut rng = SimRng::new(seed, Stream::Setup, (2 << 32) + episode as u64);
        let mut people = String::new();
        let mut acted = Vec::with_capacity(VISITORS);
        for visitor in 0..VISITORS {
            let intention = Intention::ALL[(rng.range(0.0, 9.0) as usize).min(8)];
            let walker = Walker::draw(seed, episode * VISITORS + visitor, false);
            let appear = visitor as f64 * SPACING;
            let _ = writeln!(
                people,
                "  - {{name: visitor_{visitor}, appear: {appear}, leave: {}, height: {:.3}, radius: {:.3}, speed: {:.3}, behaviour: {{kind: {}, distance: {:.2}}}}}",
                appear + SPACING - 1.0,
                walker.height,
                walker.radius,
                walker.speed,
                intention.label(),
                rng.range(DISTANCE.0, DISTANCE.1)
            );
            acted.push(intention);
        }
        let trace = mission.run(&people, seed.wrapping_add(episode as u64), RunOptions::default())?;
        for (visitor, intention) in acted.into_iter().enumerate() {
            visits.push((intention, action_for(&trace, visitor)));
        }
    }
    Ok(GreeterReport { visits })
}

/// What the robot did from `visitor_N appears` until the next visitor appears.
fn action_for(trace: &str, visitor: usize) -> Action {
    let start = format!("world visitor_{visitor} appears");
    let next = format!("world visitor_{} appears", visitor + 1);
    let lines = trace.lines().skip_while(|l| !l.contains(&start)).take_while(|l| !l.contains(&next));
    let mut action = Action::Nothing;
    for line in lines {
        if line.contains(" say \"Hello") {
            return Action::Greeted;
        }
        if line.contains("/step_aside IDLE -> RUNNING") {
            action = Action::SteppedAside;
        }
    }
    action
}

impl GreeterReport {
    /// The report, ending with `right: 0.xxx (N visitors)`.
    pub fn render(&self) -> String {
        let mut out = String::from("acted out        greeted  stepped aside  did nothing\n");
        for intention in Intention::ALL {
            let of = |action| self.visits.iter().filter(|(i, a)| *i == intention && *a == action).count();
            let _ = writeln!(
                out,
                "{:<15}  {:>7}  {:>13}  {:>11}",
                intention.label(),
                of(Action::Greeted),
                of(Action::SteppedAside),
                of(Action::Nothing)
            );
        }
        let should_greet = self.visits.iter().filter(|(i, _)| intended(*i) == Action::Greeted).count();
        let greeted_right =
            self.visits.iter().filter(|(i, a)| intended(*i) == Action::Greeted && *a == Action::Greeted).count();
        let greeted_wrong =
            self.visits.iter().filter(|(i, a)| intended(*i) != Action::Greeted && *a == Action::Greeted).count();
        let right = self.visits.iter().filter(|(i, a)| intended(*i) == *a).count();
        let _ = writeln!(
            out,
            "\ngreeted {greeted_right} of the {should_greet} who came to the robot, and {greeted_wrong} of the {} who did not",
            self.visits.len() - should_greet
        );
        let _ = writeln!(
            out,
            "what the mission means to do ({}, {}, {} by what they act out) was done for {right} of {}",
            Action::Greeted.name(),
            Action::SteppedAside.name(),
            Action::Nothing.name(),
            self.visits.len()
        );
        let share = if self.visits.is_empty() { 0.0 } else { right as f64 / self.visits.len() as f64 };
        let _ = writeln!(out, "right: {share:.3} ({} visitors)", self.visits.len());
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_visitors_lines_are_read_until_the_next_appears() {
        let trace = "t=0.00s world visitor_0 appears at (1, 1)\n\
                     t=1.00s #26 say \"Hello! Can I help you?\"\n\
                     t=13.00s world visitor_1 appears at (1, 1)\n\
                     t=14.00s #31 main/force_success/repeat/read_next/if/fallback/respond/switch/step_aside IDLE -> RUNNING\n\
                     t=26.00s world visitor_2 appears at (1, 1)\n";
        assert_eq!(action_for(trace, 0), Action::Greeted);
        assert_eq!(action_for(trace, 1), Action::SteppedAside);
        assert_eq!(action_for(trace, 2), Action::Nothing);
    }
}
