//! The sweep behind `minilm::TUNING` (docs/SKILLS.md): each setting fine-tunes the
//! installed encoder on the project's training sentences and CLINC150's training split,
//! trains the head, and prints the validation figures (ours and CLINC's). Ignored: it
//! needs the encoder, `shared/` beside the repository, and minutes.
//!
//! ```text
//! SWEEP="0,0,0,0,1,0;8,16,2,3,32,0.001,1" cargo test -p arbor-skills --test intent_tuning_sweep -- --ignored --nocapture
//! ```
//!
//! A setting is `rank,alpha,layers,epochs,batch,learning_rate[,seed]`; rank 0 is no tuning.
use std::path::Path;
use std::sync::Arc;

use arbor_skills::dialogue::intent::evaluation::Evaluation;
use arbor_skills::dialogue::intent::minilm::{self, Encoder, MinilmModel, TRAINING};
use arbor_skills::dialogue::intent::tuning::Tuning;
use arbor_skills::dialogue::intent::IntentModel;
use arbor_skills::dialogue::intent_data::{
    builtin_splits, read_extra_file, Example, TRAINING_SPLITS, VALIDATION_SPLITS,
};

fn figures(model: &dyn IntentModel, examples: &[Example]) -> Evaluation {
    let texts: Vec<&str> = examples.iter().map(|e| e.text.as_str()).collect();
    Evaluation::new(examples, &model.classify(&texts).expect("classifies"))
}

#[test]
#[ignore]
fn sweep() {
    let shared = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../shared/datasets/clinc150-subset");
    if !minilm::is_installed() || !shared.is_dir() {
        println!("skipped: needs the encoder (`arbor models install minilm`) and shared/ beside the repository");
        return;
    }
    let clinc = |f: &str| {
        read_extra_file(Path::new(env!("CARGO_MANIFEST_DIR")).join("../../shared/datasets/clinc150-subset").join(f))
            .expect("sweep")
            .0
    };
    let extra = clinc("train.tsv");
    let clinc_val = clinc("val.tsv");
    let train = builtin_splits(&TRAINING_SPLITS).expect("sweep");
    let validation = builtin_splits(&VALIDATION_SPLITS).expect("sweep");
    let encoder = Arc::new(Encoder::installed().expect("sweep"));
    let spec = std::env::var("SWEEP").unwrap_or_default();
    for item in spec.split(';').filter(|s| !s.is_empty()) {
        let v: Vec<f64> = item.split(',').map(|x| x.parse().expect("sweep")).collect();
        let tuning = Tuning {
            rank: v[0] as usize,
            alpha: v[1],
            layers: v[2] as usize,
            epochs: v[3] as usize,
            batch: v[4] as usize,
            learning_rate: v[5],
            seed: v.get(6).copied().unwrap_or(1.0) as u64,
        };
        let model =
            MinilmModel::train_with_extra(Arc::clone(&encoder), &train, &extra, &validation, &TRAINING, &tuning)
                .expect("sweep");
        let e = figures(&model, &validation);
        let c = figures(&model, &clinc_val);
        println!(
            "SWEEP {item}: ours acc {:.3} in {:.3?} unk {:.3?} | clinc val in {:.3?} unk {:.3?}",
            e.accuracy(),
            e.in_scope_accuracy(),
            e.unknown_recall(),
            c.in_scope_accuracy(),
            c.unknown_recall()
        );
    }
}
