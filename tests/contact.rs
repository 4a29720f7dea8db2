//! The shipped contact models on approaches of people they never met (seed 77: another
//! study, so none of them is anyone trained on or held out): the labeller's labels against
//! the simulator's true contacts, and the anticipation network against labels it must see
//! coming — a constant answer scores an MCC of 0 and fails here.

use arbor::commands::train_contact::{self, GRACE};
use arbor::contact_data::{self, StudyOptions};
use skills::contact::anticipation::{self, HORIZON};
use skills::contact::labels::LabelScore;

const SEED: u64 = 77;

#[test]
fn the_shipped_labeller_finds_the_true_contacts_and_little_else() {
    let labeller = skills::contact::shipped_labeller().expect("the shipped labeller loads");
    let options = StudyOptions { seed: SEED, approaches: 6 };
    let approaches = contact_data::approaches(&options, &[0, 1], |_| {}).expect("generates");
    let mut score = LabelScore::default();
    for approach in &approaches {
        let (_, labels) = train_contact::labelled(&labeller, approach, SEED).expect("labels");
        score.add(&labels, &contact_data::step_truth(approach), GRACE);
    }
    assert!(score.contacts > 0, "no touches among {} approaches", approaches.len());
    assert!(score.recall() >= 0.9, "{}", train_contact::render_label_score(&score));
    assert!(score.precision() >= 0.8, "{}", train_contact::render_label_score(&score));
    assert!(score.median_delay().is_some_and(|d| d <= 5), "{}", train_contact::render_label_score(&score));
}

#[test]
fn the_shipped_network_sees_pushes_coming_better_than_any_constant() {
    let labeller = skills::contact::shipped_labeller().expect("the shipped labeller loads");
    let model = skills::contact::shipped_anticipation().expect("the shipped network loads");
    let options = StudyOptions { seed: SEED, approaches: 6 };
    let approaches = contact_data::approaches(&options, &[2, 3], |_| {}).expect("generates");
    let sequences: Vec<_> =
        approaches.iter().map(|a| train_contact::labelled(&labeller, a, SEED).expect("labels").0).collect();
    let counts = anticipation::horizon_counts(&model, &sequences, 0.5).expect("runs");
    let all = anticipation::all_horizons(&counts);
    assert!(all.labelled() > 0 && all.labelled() < all.total());
    // a constant answer has an MCC of 0 at every horizon
    assert!(all.mcc() > 0.3, "MCC over all horizons {:.3}: {counts:?}", all.mcc());
    assert!(counts[0].mcc() > 0.3, "MCC at t+1 {:.3}", counts[0].mcc());
    assert_eq!(counts.len(), HORIZON);
}
