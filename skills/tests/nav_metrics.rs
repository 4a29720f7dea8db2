//! The social-navigation metrics on hand-built trajectories whose answers are known.

use arbor_skills::motion::metrics::{
    episode_header, episode_metrics, episode_row, summarise, Episode, EpisodeMetrics, Outcome, PersonSample, Sample,
};
use nalgebra::Point2;

const DT: f64 = 0.1;
const ROBOT_RADIUS: f64 = 0.2;

fn close(actual: f64, expected: f64) -> bool {
    (actual - expected).abs() < 1e-9
}

/// A sample at `time` at `(x, y)` heading `heading` at `speed`, far from walls, nobody near.
fn sample(time: f64, x: f64, y: f64, heading: f64, speed: f64) -> Sample {
    Sample { time, position: Point2::new(x, y), heading, speed, people: Vec::new(), wall_clearance: 5.0 }
}

/// Along the x axis from 0 to `length` m at 1 m/s, one sample every 0.1 s.
fn straight(length: f64) -> Vec<Sample> {
    let steps = (length / DT).round() as usize;
    (0..=steps).map(|k| sample(k as f64 * DT, k as f64 * DT, 0.0, 0.0, 1.0)).collect()
}

fn episode(samples: Vec<Sample>, optimal_length: f64, outcome: Outcome) -> Episode {
    let goal = samples.last().map_or(Point2::origin(), |s| s.position);
    Episode { start: Point2::origin(), goal, optimal_length, robot_radius: ROBOT_RADIUS, samples, outcome }
}

fn person(id: usize, x: f64, y: f64, radius: f64, is_target: bool) -> PersonSample {
    PersonSample { id, position: Point2::new(x, y), radius, is_target }
}

/// The straight 10 m run with one person standing at `(5, y)`.
fn passing(y: f64, radius: f64, is_target: bool) -> Vec<Sample> {
    let mut samples = straight(10.0);
    for s in &mut samples {
        s.people.push(person(7, 5.0, y, radius, is_target));
    }
    samples
}

#[test]
fn a_straight_run_at_constant_speed_is_ideal() {
    let m = episode_metrics(&episode(straight(10.0), 10.0, Outcome::Success));
    assert!(m.success);
    assert_eq!(m.collisions, 0);
    assert!(!m.timeout);
    assert!(close(m.time_to_goal.unwrap(), 10.0));
    assert!(close(m.path_length, 10.0));
    assert!(close(m.path_ratio, 1.0));
    assert!(close(m.spl, 1.0));
    assert_eq!(m.mean_abs_jerk, 0.0);
    assert_eq!(m.path_irregularity, 0.0);
    assert_eq!(m.stalled_time, 0.0);
    assert_eq!(m.min_person_distance, f64::INFINITY);
    assert_eq!(m.min_ttc, None);
    assert_eq!((m.personal_time, m.intimate_time, m.intimate_intrusions, m.danger_frequency), (0.0, 0.0, 0, 0.0));
}

#[test]
fn a_detour_lengthens_the_path_and_counts_its_needless_turn() {
    // Out at 45° to (5, 5), then back down at −45° to (10, 0): 2 × 5√2 m against 10 m.
    let leg = 50f64.sqrt();
    let (up, down) = (std::f64::consts::FRAC_PI_4, -std::f64::consts::FRAC_PI_4);
    let mut samples = Vec::new();
    for k in 0..=50 {
        let f = k as f64 / 50.0;
        samples.push(sample(f * leg, 5.0 * f, 5.0 * f, up, 1.0));
    }
    for k in 1..=50 {
        let f = k as f64 / 50.0;
        samples.push(sample(leg + f * leg, 5.0 + 5.0 * f, 5.0 - 5.0 * f, down, 1.0));
    }
    let m = episode_metrics(&episode(samples, 10.0, Outcome::Success));
    assert!(close(m.path_length, 2.0 * leg));
    assert!(close(m.path_ratio, 2f64.sqrt()));
    assert!(close(m.spl, 1.0 / 2f64.sqrt()));
    assert!(close(m.time_to_goal.unwrap(), 2.0 * leg));
    // It turned π/2 in all; facing the goal from the first heading needed π/4.
    assert!(close(m.path_irregularity, std::f64::consts::FRAC_PI_4 / (2.0 * leg)));
}

#[test]
fn a_person_passed_at_0_3_m_is_one_intimate_intrusion() {
    let m = episode_metrics(&episode(passing(0.3, 0.05, false), 10.0, Outcome::Success));
    // Zones are measured to the robot's body (radius 0.2 m): its body is within 0.45 m of
    // her centre while |x − 5| < √(0.65² − 0.3²) ≈ 0.577: x = 4.5 … 5.5, eleven samples.
    assert_eq!(m.intimate_intrusions, 1);
    assert!(close(m.intimate_time, 1.1), "{}", m.intimate_time);
    // Within 1.2 m while |x − 5| < √(1.4² − 0.3²) ≈ 1.367: x = 3.7 … 6.3, 27 samples.
    assert!(close(m.personal_time, 2.7), "{}", m.personal_time);
    assert!(close(m.min_person_distance, 0.3));
    // The gap is below 0.2 m exactly where the distance is below 0.45 m.
    assert!(close(m.danger_frequency, 7.0 / 101.0));
    assert_eq!(m.collisions, 0);
    assert!(m.success);
}

#[test]
fn a_target_person_inside_the_intimate_zone_counts_nothing() {
    let m = episode_metrics(&episode(passing(0.3, 0.05, true), 10.0, Outcome::Success));
    assert_eq!(m.intimate_intrusions, 0);
    assert_eq!(m.intimate_time, 0.0);
    assert_eq!(m.personal_time, 0.0);
    assert_eq!(m.danger_frequency, 0.0);
    // Safety still counts the target.
    assert!(close(m.min_person_distance, 0.3));
}

#[test]
fn leaving_and_reentering_the_intimate_zone_is_two_intrusions() {
    // Stand still next to a person who steps away at sample 10 and back at sample 20.
    let samples: Vec<Sample> = (0..30)
        .map(|k| {
            let mut s = sample(k as f64 * DT, 0.0, 0.0, 0.0, 0.0);
            let x = if (10..20).contains(&k) { 2.0 } else { 0.4 };
            s.people.push(person(1, x, 0.0, 0.1, false));
            s
        })
        .collect();
    let m = episode_metrics(&episode(samples, 1.0, Outcome::Timeout));
    assert_eq!(m.intimate_intrusions, 2);
    // 20 samples inside, but the last sample weighs nothing.
    assert!(close(m.intimate_time, 1.9));
    assert!(close(m.stalled_time, 2.9));
}

#[test]
fn touching_a_person_is_one_collision_event() {
    // Radii 0.2 + 0.3 at 0.3 m lateral: in contact while |x − 5| < 0.4, for several samples.
    let m = episode_metrics(&episode(passing(0.3, 0.3, false), 10.0, Outcome::Success));
    assert_eq!((m.person_collisions, m.wall_collisions, m.collisions), (1, 0, 1));
    assert!(!m.success, "a run with contact is no success");
    assert_eq!(m.time_to_goal, None);
    assert_eq!(m.spl, 0.0);
    assert_eq!(m.min_ttc, Some(0.0));
}

#[test]
fn grazing_a_wall_twice_is_two_wall_collisions() {
    let mut samples = straight(10.0);
    for (k, s) in samples.iter_mut().enumerate() {
        if (20..25).contains(&k) || (60..62).contains(&k) {
            s.wall_clearance = 0.15;
        }
    }
    let m = episode_metrics(&episode(samples, 10.0, Outcome::Collision));
    assert_eq!((m.person_collisions, m.wall_collisions, m.collisions), (0, 2, 2));
    assert!(!m.success);
}

#[test]
fn a_collision_outcome_the_samples_missed_still_counts_once() {
    let m = episode_metrics(&episode(straight(3.0), 10.0, Outcome::Collision));
    assert_eq!((m.person_collisions, m.wall_collisions, m.collisions), (0, 0, 1));
    assert!(!m.success && !m.timeout);
}

#[test]
fn a_timeout_is_no_success_and_has_no_time_to_goal() {
    let m = episode_metrics(&episode(straight(4.0), 10.0, Outcome::Timeout));
    assert!(m.timeout);
    assert!(!m.success);
    assert_eq!(m.time_to_goal, None);
    assert_eq!(m.spl, 0.0);
    assert!(close(m.path_ratio, 0.4));
}

#[test]
fn time_to_collision_with_a_person_standing_ahead() {
    // One sample: 5 m to the person's centre, radii 0.5 in all, closing at 1 m/s.
    let mut s = sample(0.0, 0.0, 0.0, 0.0, 1.0);
    s.people.push(person(1, 5.0, 0.0, 0.3, false));
    let m = episode_metrics(&episode(vec![s.clone()], 5.0, Outcome::Timeout));
    assert!(close(m.min_ttc.unwrap(), 4.5));
    // Driving away, or passing 2 m to the side, never collides.
    s.heading = std::f64::consts::PI;
    assert_eq!(episode_metrics(&episode(vec![s.clone()], 5.0, Outcome::Timeout)).min_ttc, None);
    s.heading = 0.0;
    s.people[0].position = Point2::new(5.0, 2.0);
    assert_eq!(episode_metrics(&episode(vec![s], 5.0, Outcome::Timeout)).min_ttc, None);
}

#[test]
fn time_to_collision_uses_the_persons_own_velocity() {
    // The robot stands still; the person walks towards it at 1 m/s from 3 m.
    let samples: Vec<Sample> = (0..3)
        .map(|k| {
            let mut s = sample(k as f64 * DT, 0.0, 0.0, 0.0, 0.0);
            s.people.push(person(1, 3.0 - k as f64 * DT, 0.0, 0.3, false));
            s
        })
        .collect();
    let m = episode_metrics(&episode(samples, 1.0, Outcome::Timeout));
    // At the last sample the centres are 2.8 m apart, the circles 2.3 m.
    assert!(close(m.min_ttc.unwrap(), 2.3));
}

#[test]
fn jerk_is_the_second_difference_of_speed() {
    // v = t³/6 has jerk t: the central second difference of v at t is exactly t.
    let samples: Vec<Sample> =
        (0..=20).map(|k| k as f64 * DT).map(|t| sample(t, t.powi(4) / 24.0, 0.0, 0.0, t.powi(3) / 6.0)).collect();
    let m = episode_metrics(&episode(samples, 1.0, Outcome::Timeout));
    // Mean of t over the interior samples t = 0.1 … 1.9.
    assert!((m.mean_abs_jerk - 1.0).abs() < 1e-6, "{}", m.mean_abs_jerk);
    // Constant acceleration: no jerk.
    let samples: Vec<Sample> = (0..=20).map(|k| k as f64 * DT).map(|t| sample(t, t * t / 2.0, 0.0, 0.0, t)).collect();
    assert!(episode_metrics(&episode(samples, 1.0, Outcome::Timeout)).mean_abs_jerk.abs() < 1e-9);
}

#[test]
fn degenerate_episodes_do_not_panic() {
    let empty = episode_metrics(&episode(Vec::new(), 10.0, Outcome::Success));
    assert!(empty.success);
    assert_eq!(empty.time_to_goal, None);
    assert_eq!(
        (empty.path_length, empty.path_ratio, empty.mean_abs_jerk, empty.danger_frequency),
        (0.0, 0.0, 0.0, 0.0)
    );

    let one = episode_metrics(&episode(vec![sample(0.0, 1.0, 1.0, 0.0, 0.0)], 0.0, Outcome::Success));
    assert_eq!(one.time_to_goal, Some(0.0));
    assert_eq!(one.path_length, 0.0);
    assert!(one.path_ratio.is_nan() && one.spl.is_nan(), "undefined over a zero optimal length");
    assert_eq!(one.stalled_time, 0.0);

    let mut bad = straight(2.0);
    bad[3].position.x = f64::NAN;
    bad[5].time = f64::NAN;
    bad[7].speed = f64::INFINITY;
    bad[8].wall_clearance = f64::NAN;
    bad[9].heading = f64::NAN;
    bad[10].people.push(person(1, f64::NAN, 0.0, 0.1, false));
    let m = episode_metrics(&episode(bad, f64::NAN, Outcome::Failure("no path".into())));
    assert!(m.path_length.is_finite() && m.path_length < 2.0, "segments touching NaN are dropped");
    assert!(m.mean_abs_jerk.is_finite() && m.path_irregularity.is_finite() && m.stalled_time.is_finite());
    assert_eq!((m.collisions, m.intimate_intrusions), (0, 0));
    assert_eq!(m.min_person_distance, f64::INFINITY);
    let summary = summarise(std::slice::from_ref(&m));
    assert_eq!(summary.failures, 1);
    assert_eq!(
        summary.line(),
        "success: 0.00 collisions: 0 timeouts: 0 path_ratio: n/a intimate_intrusions: 0 (1 episode)"
    );
    assert!(episode_row(1, &m).ends_with(" no path"));

    let nothing = summarise(&[]);
    assert_eq!(
        nothing.line(),
        "success: n/a collisions: 0 timeouts: 0 path_ratio: n/a intimate_intrusions: 0 (0 episodes)"
    );
    assert!(!nothing.table().is_empty());
}

/// 99 successes with path ratio 1.08 and a timeout.
fn hundred() -> Vec<EpisodeMetrics> {
    let mut metrics: Vec<EpisodeMetrics> =
        (0..99).map(|_| episode_metrics(&episode(straight(10.8), 10.0, Outcome::Success))).collect();
    metrics.push(episode_metrics(&episode(straight(3.0), 10.0, Outcome::Timeout)));
    metrics
}

#[test]
fn the_summary_line_has_the_exact_format() {
    let summary = summarise(&hundred());
    assert_eq!(
        summary.line(),
        "success: 0.99 collisions: 0 timeouts: 1 path_ratio: 1.08 intimate_intrusions: 0 (100 episodes)"
    );
    assert_eq!((summary.episodes, summary.collisions, summary.timeouts, summary.failures), (100, 0, 1, 0));
    assert!(close(summary.mean_time_to_goal, 10.8));
    assert!(close(summary.max_path_ratio, 1.08));
    assert!(close(summary.spl, 0.99 / 1.08));
}

#[test]
fn the_summary_aggregates_collisions_intrusions_and_distances() {
    let metrics = [
        episode_metrics(&episode(passing(0.3, 0.05, false), 10.0, Outcome::Success)),
        episode_metrics(&episode(passing(0.3, 0.3, false), 10.0, Outcome::Collision)),
        episode_metrics(&episode(passing(1.0, 0.05, false), 10.0, Outcome::Success)),
    ];
    let summary = summarise(&metrics);
    assert!(close(summary.success_rate, 2.0 / 3.0));
    assert_eq!(summary.collisions, 1);
    assert_eq!(summary.intimate_intrusions, 2);
    assert!(close(summary.min_person_distance, 0.3));
    assert_eq!(summary.min_ttc, Some(0.0));
    assert!(close(summary.mean_path_ratio, 1.0));
}

#[test]
fn the_tables_line_up() {
    let metrics = hundred();
    let header = episode_header();
    for (i, m) in metrics.iter().enumerate() {
        assert_eq!(episode_row(i + 1, m).len(), header.len(), "{}", episode_row(i + 1, m));
    }
    let table = summarise(&metrics).table();
    let lines: Vec<&str> = table.lines().collect();
    assert_eq!(lines[0], "| metric | value | unit | definition |");
    assert_eq!(lines.len(), 2 + 18);
    assert!(lines.iter().any(|l| l.starts_with("| path_ratio | 1.080 | ratio |")), "{table}");
    assert!(lines.iter().all(|l| l.starts_with("| ") && l.ends_with(" |") && l.matches('|').count() == 5), "{table}");
}
