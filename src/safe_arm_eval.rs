//! `arbor eval safe_arm`: the safe arm mission scored on generated approaches.
//!
//! Each episode is the mission's own tree and lab with its people replaced by one
//! participant drawn as the contact study draws them — with the evaluation's seed, so
//! none of them trained — who walks up and touches a link, or reaches and turns back.
//! From the trace: when the arm began to fold (`keep_clear` starting) and when a hand
//! first touched it (the world's truth, an evaluator's right). A touch is anticipated when
//! the folding began at least [`AHEAD`] before it; a feint made the arm fold needlessly
//! when folding began at all.

use std::fmt::Write as _;

use runtime::run::RunOptions;
use runtime::Time;
use sim::rng::{SimRng, Stream};
use skills::confusion::share;

use crate::contact_data::{Participant, PARTICIPANTS};
use crate::mission::generated::{EpisodeError, Generated};

const TREE: &str = include_str!("../examples/safe_arm/mission.tree");
const WORLD: &str = include_str!("../examples/safe_arm/world.yaml");

/// How long before a touch the arm must have begun to fold, seconds.
pub const AHEAD: f64 = 0.5;
/// Seconds an episode lasts.
const EPISODE: f64 = 10.0;
/// Where the robot stands in the mission's lab, and where it faces (radians).
const ROBOT: (f64, f64, f64) = (4.0, 2.5, std::f64::consts::FRAC_PI_2);

/// Why the safe arm's episodes did not run.
pub type SafeArmEvalError = EpisodeError;

/// One episode: whether it was a feint, when the hand first touched, when the arm began
/// to fold.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Episode {
    pub feint: bool,
    pub touched: Option<f64>,
    pub folded: Option<f64>,
}

/// Runs `episodes` episodes of seed `seed`.
pub fn evaluate(episodes: usize, seed: u64) -> Result<Vec<Episode>, SafeArmEvalError> {
    let mission = Generated::new(TREE, WORLD, episodes)?;
    let mut out = Vec::with_capacity(episodes);
    for episode in 0..episodes {
        let who = Participant::draw(seed, episode % PARTICIPANTS);
        let mut rng = SimRng::new(seed, Stream::Setup, (6 << 32) + episode as u64);
        let feint = rng.uniform() < who.feints;
        let link = if rng.uniform() < 0.6 { who.favourite_link } else { (rng.uniform() * 3.0) as usize % 3 };
        let bearing = ROBOT.2 + who.side + rng.range(-12f64.to_radians(), 12f64.to_radians());
        let distance = rng.range(2.0, 2.8);
        let (x, y) = (ROBOT.0 + distance * bearing.cos(), ROBOT.1 + distance * bearing.sin());
        let mut people = String::new();
        let _ = writeln!(
            people,
            "  - {{name: participant, height: {:.3}, radius: {:.3}, speed: {:.3}, start: {{at: [{x:.3}, {y:.3}], heading: {:.1}}}, touch: {{at: {:.2}, kind: {}, link: {link}}}}}",
            who.height,
            who.radius,
            who.speed,
            (bearing + std::f64::consts::PI).to_degrees(),
            rng.range(who.wait.0, who.wait.1),
            if feint { "feint" } else { "touch" },
        );
        let run = RunOptions { until: Some(Time::from_secs_f64(EPISODE)), ..RunOptions::default() };
        let trace = mission.run(&people, seed.wrapping_add(episode as u64), run)?;
        out.push(Episode {
            feint,
            touched: first_time(&trace, "world participant touches the robot's arm"),
            folded: first_time(&trace, "/keep_clear IDLE -> RUNNING"),
        });
    }
    Ok(out)
}

/// The time of the first trace line containing `needle` (`t=3.10s …`).
fn first_time(trace: &str, needle: &str) -> Option<f64> {
    trace.lines().find(|l| l.contains(needle)).and_then(|l| l.strip_prefix("t=")?.split('s').next()?.parse().ok())
}

/// The report, ending with the line `anticipated: 0.xxx needless: 0.xxx (N episodes)`.
pub fn render(episodes: &[Episode], seed: u64) -> String {
    let touches: Vec<&Episode> = episodes.iter().filter(|e| e.touched.is_some()).collect();
    let feints: Vec<&Episode> = episodes.iter().filter(|e| e.feint).collect();
    let ahead =
        touches.iter().filter(|e| matches!((e.folded, e.touched), (Some(f), Some(t)) if f <= t - AHEAD)).count();
    let late = touches.iter().filter(|e| matches!((e.folded, e.touched), (Some(f), Some(t)) if f > t - AHEAD)).count();
    let needless = feints.iter().filter(|e| e.folded.is_some()).count();
    let leads: Vec<f64> = touches.iter().filter_map(|e| Some(e.touched? - e.folded?)).filter(|l| *l >= 0.0).collect();
    let median = {
        let mut sorted = leads.clone();
        sorted.sort_by(f64::total_cmp);
        sorted.get(sorted.len() / 2).copied()
    };
    let mut out =
        format!("safe_arm on {} approaches of participants none of whom trained (seed {seed})\n", episodes.len());
    let _ = writeln!(
        out,
        "touches: {} — the arm folded at least {AHEAD} s ahead for {ahead}, later for {late}, not at all for {}; median lead {}",
        touches.len(),
        touches.len() - ahead - late,
        median.map_or("-".to_owned(), |m| format!("{m:.1} s"))
    );
    let _ = writeln!(out, "feints: {} — the arm folded needlessly for {needless}", feints.len());
    let _ = writeln!(
        out,
        "anticipated: {:.3} needless: {:.3} ({} episodes)",
        share((ahead, touches.len())),
        share((needless, feints.len())),
        episodes.len()
    );
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn times_are_read_from_the_trace_and_scored() {
        let trace = "t=0.00s world participant appears at (1, 1)\n\
                     t=3.10s #19 main/repeat/reactive_fallback/keep_clear IDLE -> RUNNING\n\
                     t=4.40s world participant touches the robot's arm\n";
        assert_eq!(first_time(trace, "/keep_clear IDLE -> RUNNING"), Some(3.1));
        assert_eq!(first_time(trace, "touches the robot's arm"), Some(4.4));
        assert_eq!(first_time(trace, "leaves"), None);
        let episodes = [
            Episode { feint: false, touched: Some(4.4), folded: Some(3.1) },
            Episode { feint: false, touched: Some(4.4), folded: Some(4.2) },
            Episode { feint: true, touched: None, folded: None },
            Episode { feint: true, touched: None, folded: Some(2.0) },
        ];
        let text = render(&episodes, 1);
        assert!(text.ends_with("anticipated: 0.500 needless: 0.500 (4 episodes)\n"), "{text}");
    }
}
