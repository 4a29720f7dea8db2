//! The built-in intent model: the shipped weights load and answer, and `arbor train
//! intent`'s training reproduces them from the shipped data.

use arbor_skills::dialogue::intent::builtin::{BuiltinModel, TRAINING};
use arbor_skills::dialogue::intent::evaluation::Evaluation;
use arbor_skills::dialogue::intent::word_vectors::WordVectors;
use arbor_skills::dialogue::intent::{quiet, Intent, IntentModel};
use arbor_skills::dialogue::intent_data::{builtin_splits, Example, TRAINING_SPLITS, VALIDATION_SPLITS};

fn validation() -> Vec<Example> {
    builtin_splits(&VALIDATION_SPLITS).expect("shipped")
}

fn accuracy(model: &dyn IntentModel, examples: &[Example]) -> Evaluation {
    let texts: Vec<&str> = examples.iter().map(|e| e.text.as_str()).collect();
    Evaluation::new(examples, &model.classify(&texts).expect("classifies"))
}

#[test]
fn the_shipped_model_understands_plain_requests() {
    let model = BuiltinModel::shipped().expect("the shipped weights load");
    let cases = [
        ("Excuse me, where are the toilets?", "bathroom"),
        ("Could you show me around the station?", "tour"),
        ("What time is it, please?", "time"),
        ("Can you remember me?", "add_to_db"),
        ("Thanks, goodbye!", "goodbye"),
        ("hello there", "greeting"),
        ("I think I left my umbrella on the train.", "unknown"),
    ];
    for (text, label) in cases {
        let intent = &model.classify(&[text]).expect("classifies")[0];
        assert_eq!(intent.label, label, "{text}: {intent:?}");
        assert!((0.0..=1.0).contains(&intent.confidence), "{intent:?}");
    }
    // nothing to go on is unknown, not a panic
    assert_eq!(model.classify(&["?!"]).expect("classifies")[0].label, "unknown");
    assert!(model.classify(&[]).expect("classifies").is_empty());
}

#[test]
fn training_from_the_shipped_data_is_deterministic_and_remakes_the_shipped_model() {
    let train = builtin_splits(&TRAINING_SPLITS).expect("shipped");
    let validation = validation();
    let vectors = WordVectors::shipped().expect("the shipped word vectors load");
    let (measured, final_model) =
        BuiltinModel::train_final(&train, &validation, &TRAINING, vectors, &quiet).expect("trains");
    let figures = accuracy(&measured, &validation);
    // the figure `arbor train intent` prints for the shipped settings (docs/SKILLS.md)
    assert!(figures.accuracy() >= 0.87, "validation accuracy {}", figures.accuracy());
    // the shipped weights are what this training writes: `arbor train intent`, run in
    // another process (and maybe on another machine), made the same weights
    let shipped = BuiltinModel::shipped().expect("loads");
    assert_eq!(shipped.threshold(), final_model.threshold());
    let all = builtin_splits(&TRAINING_SPLITS).expect("shipped");
    let texts: Vec<&str> = all.iter().map(|e| e.text.as_str()).collect();
    let a = shipped.probabilities(&texts).expect("runs");
    let b = final_model.probabilities(&texts).expect("runs");
    for (x, y) in a.iter().flatten().zip(b.iter().flatten()) {
        assert!((x - y).abs() < 1e-4, "the shipped weights are stale: run `arbor train intent` ({x} vs {y})");
    }
}

#[test]
fn unknown_wins_below_the_threshold_or_when_it_is_likeliest() {
    let confident = Intent::decide(&[0.9, 0.02, 0.02, 0.02, 0.02, 0.02], 0.5);
    assert_eq!((confident.label, confident.confidence), ("greeting", 0.9));
    assert_eq!(Intent::decide(&[0.4, 0.3, 0.1, 0.1, 0.05, 0.05], 0.5).label, "unknown");
    assert_eq!(Intent::decide(&[0.3, 0.0, 0.0, 0.0, 0.0, 0.0, 0.7], 0.2).label, "unknown");
}

/// The intent records a tree binds, by name, after one run of `source`.
fn intents_bound(source: &str) -> Vec<(String, rhai::Map)> {
    let mut registry = runtime::Registry::new();
    arbor_skills::register_intents(&mut registry, Some(arbor_skills::dialogue::intent::Backend::Builtin));
    let mut tree = runtime::compile_source("main.tree", source, &registry, &runtime::CompileOptions::default())
        .unwrap_or_else(|diags| panic!("{diags:#?}"));
    tree.set_trace(runtime::TraceMode::On);
    let options = runtime::run::RunOptions { max_ticks: Some(3), until: None, hz: 10.0 };
    let mut bound = Vec::new();
    runtime::run::run_with(
        &mut tree,
        &options,
        |_, events| {
            for event in events {
                if let runtime::EventKind::Write { name, value } = event.kind {
                    bound.push((name, value.try_cast::<rhai::Map>().expect("a record")));
                }
            }
        },
        |_| {},
    );
    bound
}

#[test]
fn min_confidence_makes_an_answer_unknown_below_it_and_never_lowers_the_models_threshold() {
    let bound = intents_bound(
        r#"tree main {
  sequence {
    classify_intent(text: "where are the toilets?") -> plain
    classify_intent(text: "where are the toilets?", min_confidence: 0.999) -> strict
    classify_intent(text: "I left my umbrella on the train", min_confidence: 0) -> loose
  }
}
"#,
    );
    let label = |name: &str| {
        let (_, record) = bound.iter().find(|(n, _)| n == name).unwrap_or_else(|| panic!("no {name}: {bound:?}"));
        record.get("label").map(|l| l.to_string()).unwrap_or_default()
    };
    assert_eq!(label("plain"), "bathroom");
    assert_eq!(label("strict"), "unknown");
    // 0 keeps the model's own threshold: what it calls unknown stays unknown
    assert_eq!(label("loose"), "unknown");
}
