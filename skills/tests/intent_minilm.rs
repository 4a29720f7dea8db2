//! The sentence-encoder intent backend. Without the real model: a tiny random BERT written
//! here (its own vocabulary and tokenizer) shows that encoding pools, normalises, batches
//! and truncates, that a head trains and round-trips, and that every missing or damaged
//! file is an error naming it. With the real model installed (`arbor models install
//! minilm`; otherwise these tests write a `SKIPPED:` line and pass, or fail under
//! `ARBOR_REQUIRE_MODELS=1`, see `support/models.rs`): the README's similarities, the
//! shipped head's accuracy, and (with CLINC150 beside the repository) that the shipped head
//! is what training writes.

mod support;

use std::fs;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use arbor_skills::dialogue::intent::bert::{Bert, BertConfig};
use arbor_skills::dialogue::intent::classifier::Training;
use arbor_skills::dialogue::intent::evaluation::Evaluation;
use arbor_skills::dialogue::intent::minilm::{self, head_inputs, Encoder, MinilmModel, TRAINING};
use arbor_skills::dialogue::intent::tuning::Tuning;
use arbor_skills::dialogue::intent::{quiet, Backend, IntentModel};
use arbor_skills::dialogue::intent_data::{
    builtin_clinc_train, builtin_splits, read_extra_file, Example, TRAINING_SPLITS, VALIDATION_SPLITS,
};
use candle_core::{DType, Device, Tensor};
use candle_nn::{VarBuilder, VarMap};
use support::models::skip_without_model;

/// A scratch folder, removed when dropped.
struct Scratch(PathBuf);

impl Scratch {
    fn new(name: &str) -> Scratch {
        let dir = std::env::temp_dir().join(format!("arbor-minilm-{}-{name}", std::process::id()));
        let _ = fs::remove_dir_all(&dir);
        fs::create_dir_all(&dir).expect("temp dir");
        Scratch(dir)
    }
}

impl Drop for Scratch {
    fn drop(&mut self) {
        let _ = fs::remove_dir_all(&self.0);
    }
}

const WORDS: &[&str] = &[
    "hello", "where", "are", "the", "toilets", "what", "time", "is", "it", "a", "tour", "please", "bye", "good",
    "morning", "remember", "me", "my", "face", "?", ",", ".", "##s",
];

/// A 1-layer BERT with 8-dimensional states, 32 positions, and a tokenizer that pads every
/// sentence to 16 tokens, as the real one pads to 128.
fn write_tiny_model(dir: &Path) {
    let special = ["[PAD]", "[UNK]", "[CLS]", "[SEP]"];
    let vocab: Vec<String> = special.iter().chain(WORDS).enumerate().map(|(i, w)| format!("{:?}: {i}", w)).collect();
    let added: Vec<String> = special
        .iter()
        .enumerate()
        .map(|(i, w)| {
            format!(
                r#"{{"id": {i}, "content": "{w}", "single_word": false, "lstrip": false, "rstrip": false, "normalized": false, "special": true}}"#
            )
        })
        .collect();
    let tokenizer = format!(
        r###"{{
  "version": "1.0",
  "truncation": {{"max_length": 16, "strategy": "LongestFirst", "stride": 0}},
  "padding": {{"strategy": {{"Fixed": 16}}, "direction": "Right", "pad_to_multiple_of": null, "pad_id": 0, "pad_type_id": 0, "pad_token": "[PAD]"}},
  "added_tokens": [{added}],
  "normalizer": {{"type": "BertNormalizer", "clean_text": true, "handle_chinese_chars": true, "strip_accents": null, "lowercase": true}},
  "pre_tokenizer": {{"type": "BertPreTokenizer"}},
  "post_processor": {{
    "type": "TemplateProcessing",
    "single": [{{"SpecialToken": {{"id": "[CLS]", "type_id": 0}}}}, {{"Sequence": {{"id": "A", "type_id": 0}}}}, {{"SpecialToken": {{"id": "[SEP]", "type_id": 0}}}}],
    "pair": [{{"SpecialToken": {{"id": "[CLS]", "type_id": 0}}}}, {{"Sequence": {{"id": "A", "type_id": 0}}}}, {{"SpecialToken": {{"id": "[SEP]", "type_id": 0}}}}, {{"Sequence": {{"id": "B", "type_id": 1}}}}, {{"SpecialToken": {{"id": "[SEP]", "type_id": 1}}}}],
    "special_tokens": {{
      "[CLS]": {{"id": "[CLS]", "ids": [2], "tokens": ["[CLS]"]}},
      "[SEP]": {{"id": "[SEP]", "ids": [3], "tokens": ["[SEP]"]}}
    }}
  }},
  "decoder": {{"type": "WordPiece", "prefix": "##", "cleanup": true}},
  "model": {{"type": "WordPiece", "unk_token": "[UNK]", "continuing_subword_prefix": "##", "max_input_chars_per_word": 100, "vocab": {{{vocab}}}}}
}}"###,
        added = added.join(", "),
        vocab = vocab.join(", ")
    );
    fs::write(dir.join("tokenizer.json"), tokenizer).expect("write tokenizer.json");
    let config = format!(
        r#"{{"architectures": ["BertModel"], "model_type": "bert", "vocab_size": {}, "hidden_size": 8,
  "num_hidden_layers": 1, "num_attention_heads": 2, "intermediate_size": 16, "hidden_act": "gelu",
  "hidden_dropout_prob": 0.1, "attention_probs_dropout_prob": 0.1, "max_position_embeddings": 32,
  "type_vocab_size": 2, "initializer_range": 0.02, "layer_norm_eps": 1e-12, "pad_token_id": 0,
  "position_embedding_type": "absolute", "use_cache": true}}"#,
        special.len() + WORDS.len()
    );
    fs::write(dir.join("config.json"), &config).expect("write config.json");
    // random weights: building the model through a VarMap creates every tensor it asks for
    let config: BertConfig = serde_json::from_str(&config).expect("a BERT configuration");
    let varmap = VarMap::new();
    Bert::load(VarBuilder::from_varmap(&varmap, DType::F32, &Device::Cpu), &config).expect("builds");
    // the map starts them at zero; the same arbitrary numbers in every run
    let mut vars: Vec<(String, candle_core::Var)> =
        varmap.data().lock().expect("the map").iter().map(|(k, v)| (k.clone(), v.clone())).collect();
    vars.sort_by(|a, b| a.0.cmp(&b.0));
    for (n, (_, var)) in vars.iter().enumerate() {
        let values: Vec<f32> = (0..var.elem_count()).map(|i| ((i * 7 + n * 13) as f32 * 0.61).sin() * 0.5).collect();
        var.set(&Tensor::from_vec(values, var.shape(), &Device::Cpu).expect("values")).expect("sets");
    }
    varmap.save(dir.join("model.safetensors")).expect("write model.safetensors");
}

fn tiny(name: &str) -> (Scratch, Encoder) {
    let dir = Scratch::new(name);
    write_tiny_model(&dir.0);
    let encoder = Encoder::load(&dir.0).unwrap_or_else(|e| panic!("{e}"));
    (dir, encoder)
}

fn dot(a: &[f32], b: &[f32]) -> f32 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

fn close(a: &[Vec<f32>], b: &[Vec<f32>]) -> bool {
    a.len() == b.len() && a.iter().flatten().zip(b.iter().flatten()).all(|(x, y)| (x - y).abs() < 1e-4)
}

#[test]
fn an_embedding_is_a_unit_vector_that_does_not_depend_on_its_batch() {
    let (_dir, encoder) = tiny("unit");
    assert_eq!(encoder.dimensions(), 8);
    let texts = ["hello", "where are the toilets?", "what time is it, please", "zebra crossing"];
    let together = encoder.encode(&texts).expect("encodes");
    assert_eq!(together.len(), texts.len());
    for row in &together {
        assert_eq!(row.len(), 8);
        assert!((dot(row, row) - 1.0).abs() < 1e-4, "{row:?}");
    }
    // padding is left out of the mean: a sentence alone (no padding) encodes the same
    for (text, row) in texts.iter().zip(&together) {
        assert!(close(&encoder.encode(&[text]).expect("encodes"), std::slice::from_ref(row)), "{text}");
    }
    assert_ne!(together[0], together[1]);
    assert!(encoder.encode(&[]).expect("encodes nothing").is_empty());
}

#[test]
fn more_than_a_batch_of_sentences_come_back_in_order() {
    let (_dir, encoder) = tiny("batches");
    let texts: Vec<String> = (0..150).map(|i| WORDS[..1 + i % WORDS.len()].join(" ")).collect();
    let refs: Vec<&str> = texts.iter().map(String::as_str).collect();
    let all = encoder.encode(&refs).expect("encodes");
    assert_eq!(all.len(), 150);
    for i in [0, 63, 64, 127, 128, 149] {
        assert!(close(&encoder.encode(&refs[i..=i]).expect("encodes"), &all[i..=i]), "sentence {i}");
    }
}

#[test]
fn a_sentence_longer_than_the_model_is_cut_not_refused() {
    // 32 positions: 200 words only encode if the tokenizer truncates them
    let (_dir, encoder) = tiny("long");
    let long = vec!["hello"; 200].join(" ");
    let rows = encoder.encode(&[long.as_str(), "hello"]).expect("encodes");
    assert_eq!(rows.len(), 2);
    assert!((dot(&rows[0], &rows[0]) - 1.0).abs() < 1e-4);
}

#[test]
fn a_head_trains_on_the_embeddings_and_its_file_loads_back() {
    let (_dir, encoder) = tiny("head");
    let encoder = Arc::new(encoder);
    let ex = |text: &str, label: &str| Example { text: text.to_string(), label: label.to_string() };
    let train = vec![
        ex("hello", "greeting"),
        ex("good morning", "greeting"),
        ex("bye", "goodbye"),
        ex("good bye", "goodbye"),
        ex("where are the toilets", "bathroom"),
        ex("toilets?", "bathroom"),
        ex("a tour please", "tour"),
        ex("the tour", "tour"),
        ex("what time is it", "time"),
        ex("time?", "time"),
        ex("remember me", "add_to_db"),
        ex("remember my face", "add_to_db"),
        ex("zebra", "unknown"),
    ];
    let validation = vec![ex("hello hello", "greeting"), ex("time please", "time"), ex("elephant", "unknown")];
    let training = Training { steps: 50, ..TRAINING };
    let tuning = Tuning { rank: 2, alpha: 4.0, layers: 1, epochs: 3, batch: 4, learning_rate: 0.01, seed: 3 };
    let (measured, shipped) =
        MinilmModel::train_final(Arc::clone(&encoder), &train, &[], &validation, &training, &tuning, &quiet)
            .expect("trains");
    assert_eq!(measured.backend(), Backend::Minilm);
    // the tuned encoder reads sentences differently from the shipped one, and still in unit vectors
    assert_eq!(measured.adapter().size(), 2 * (2 * 8 + 8 * 2));
    let plain = encoder.encode(&["hello", "bye"]).expect("encodes");
    let tuned = measured.embeddings(&["hello", "bye"]).expect("encodes");
    assert!(!close(&plain, &tuned), "the adapter changed nothing");
    assert!(tuned.iter().all(|e| (dot(e, e) - 1.0).abs() < 1e-4));
    assert_eq!(measured.head().inputs(), head_inputs(&encoder));
    assert_eq!(measured.threshold(), shipped.threshold());
    let texts = ["hello", "where are the toilets", "something else entirely"];
    let rows = shipped.probabilities(&texts).expect("runs");
    assert!(rows.iter().all(|r| r.len() == 7 && (r.iter().sum::<f32>() - 1.0).abs() < 1e-4), "{rows:?}");
    assert_eq!(shipped.classify(&texts).expect("classifies").len(), 3);
    // the same seed trains the same head; extra sentences are training sentences too
    let again = MinilmModel::train_with_extra(
        Arc::clone(&encoder),
        &train[..6],
        &train[6..],
        &validation,
        &training,
        &tuning,
        &quiet,
    )
    .expect("trains");
    assert_eq!(again.probabilities(&texts).expect("runs"), measured.probabilities(&texts).expect("runs"));
    let dir = Scratch::new("head-file");
    let path = dir.0.join("head.safetensors");
    shipped.save_head(&path).expect("writes");
    let loaded = MinilmModel::with_head(Arc::clone(&encoder), &fs::read(&path).expect("reads")).expect("loads");
    assert_eq!(loaded.threshold(), shipped.threshold());
    assert_eq!(loaded.probabilities(&texts).expect("runs"), rows);
    assert_eq!(loaded.adapter().size(), shipped.adapter().size());
    // without tuning the file holds no adapter, and the encoder runs as it ships
    let untuned = MinilmModel::train(Arc::clone(&encoder), &train, &validation, &training).expect("trains");
    assert!(untuned.adapter().is_empty());
    assert!(close(&untuned.embeddings(&["hello"]).expect("encodes"), &encoder.encode(&["hello"]).expect("encodes")));
    // a head for another encoder is refused
    let builtin = include_bytes!("../models/intent_builtin.safetensors");
    assert_eq!(
        MinilmModel::with_head(encoder, builtin).err().map(|e| e.to_string()),
        Some(format!(
            "the head is for {} inputs and 7 classes, not {} and 7 (the intents and `unknown`)",
            64 + 4096,
            8 + 4096
        ))
    );
}

/// The error `Encoder::load` gives for `dir`, with the folder written as `DIR`.
fn load_error(dir: &Path) -> String {
    match Encoder::load(dir) {
        Ok(_) => panic!("expected an error"),
        Err(e) => e.to_string().replace(&dir.to_string_lossy().into_owned(), "DIR"),
    }
}

#[test]
fn a_missing_or_damaged_file_is_an_error_that_names_it() {
    let dir = Scratch::new("damaged");
    let missing = dir.0.join("nothing-here");
    assert_eq!(
        load_error(&missing),
        "the sentence encoder's `config.json` in `DIR` is missing; run `arbor models install minilm`"
    );
    write_tiny_model(&dir.0);
    let good: Vec<(String, Vec<u8>)> =
        minilm::MODEL_FILES.iter().map(|name| (name.to_string(), fs::read(dir.0.join(name)).expect("reads"))).collect();
    let restore = || {
        for (name, bytes) in &good {
            fs::write(dir.0.join(name), bytes).expect("writes");
        }
    };
    let cases: [(&str, &[u8], &str); 5] = [
        (
            "config.json",
            b"{\"hidden_size\": 8}",
            "the sentence encoder's `config.json` in `DIR` is not a BERT configuration: missing field `vocab_size` at line 1 column 18; run `arbor models install minilm`",
        ),
        (
            "tokenizer.json",
            b"{}",
            "the sentence encoder's `tokenizer.json` in `DIR` is not a tokenizer: Model missing. at line 1 column 2; run `arbor models install minilm`",
        ),
        (
            "model.safetensors",
            b"",
            "the sentence encoder's `model.safetensors` in `DIR` does not hold the model's weights: header too small; run `arbor models install minilm`",
        ),
        (
            "model.safetensors",
            &good[2].1[..good[2].1.len() / 2],
            "the sentence encoder's `model.safetensors` in `DIR` does not hold the model's weights: incomplete metadata, file not fully covered; run `arbor models install minilm`",
        ),
        (
            "model.safetensors",
            include_bytes!("../models/intent_builtin.safetensors"),
            "the sentence encoder's `model.safetensors` in `DIR` does not hold the model's weights: tensor `embeddings.word_embeddings.weight` not found; run `arbor models install minilm`",
        ),
    ];
    for (name, bytes, expected) in cases {
        fs::write(dir.0.join(name), bytes).expect("writes");
        assert_eq!(load_error(&dir.0), expected, "{name}");
        restore();
    }
    fs::remove_file(dir.0.join("tokenizer.json")).expect("removes");
    assert_eq!(
        load_error(&dir.0),
        "the sentence encoder's `tokenizer.json` in `DIR` is missing; run `arbor models install minilm`"
    );
}

/// The installed model, or `None` after saying the test is skipped.
fn installed(test: &str) -> Option<MinilmModel> {
    if skip_without_model(test, "minilm", minilm::is_installed()) {
        return None;
    }
    Some(MinilmModel::installed().unwrap_or_else(|e| panic!("{e}")))
}

#[test]
fn the_real_encoder_rates_sentences_as_sentence_transformers_does() {
    let Some(model) = installed("the_real_encoder_rates_sentences_as_sentence_transformers_does") else { return };
    // the example of the sentence-transformers README and its printed similarities
    let sentences = ["The weather is lovely today.", "It's so sunny outside!", "He drove to the stadium."];
    let e = model.encoder().encode(&sentences).expect("encodes");
    assert_eq!(e[0].len(), 384);
    let similarities = [dot(&e[0], &e[1]), dot(&e[0], &e[2]), dot(&e[1], &e[2])];
    println!("similarities {similarities:?}");
    for (got, expected) in similarities.iter().zip([0.6660, 0.1046, 0.1411]) {
        assert!((got - expected).abs() < 5e-4, "{similarities:?}");
    }
}

fn figures(model: &dyn IntentModel, examples: &[Example]) -> Evaluation {
    let texts: Vec<&str> = examples.iter().map(|e| e.text.as_str()).collect();
    Evaluation::new(examples, &model.classify(&texts).expect("classifies"))
}

/// CLINC150's subset: its training split shipped in `skills/data/clinc150/` (read as
/// `arbor train intent --extra-train` reads it: six repeated sentences, up to case and
/// punctuation, are left out), its other splits in the shared folder beside the
/// repository (not in a user's clone).
fn clinc(file: &str) -> Option<Vec<Example>> {
    if file == "train.tsv" {
        return Some(builtin_clinc_train().expect("shipped"));
    }
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../shared/datasets/clinc150-subset").join(file);
    if !path.is_file() {
        return None;
    }
    Some(read_extra_file(&path).unwrap_or_else(|e| panic!("{e}")).0)
}

/// The project's training sentences (intents and `unknown`) and validation sentences.
fn our_train_and_validation() -> (Vec<Example>, Vec<Example>) {
    (builtin_splits(&TRAINING_SPLITS).expect("shipped"), builtin_splits(&VALIDATION_SPLITS).expect("shipped"))
}

/// `skills/models/intent_minilm_head.safetensors` is what `MinilmModel::train_final` makes
/// from the project's data and CLINC150's training split. With `ARBOR_WRITE_MINILM_HEAD=1`
/// this test writes it instead of comparing.
#[test]
fn the_shipped_head_is_what_training_writes() {
    const TEST: &str = "the_shipped_head_is_what_training_writes";
    if skip_without_model(TEST, "minilm", minilm::is_installed()) {
        return;
    }
    let extra = builtin_clinc_train().expect("shipped");
    let (train, validation) = our_train_and_validation();
    let encoder = Encoder::installed().unwrap_or_else(|e| panic!("{e}"));
    let (measured, final_model) =
        MinilmModel::train_final(encoder, &train, &extra, &validation, &TRAINING, &Tuning::NONE, &quiet)
            .expect("trains");
    let evaluation = figures(&measured, &validation);
    println!(
        "validation: accuracy {:.3}, in-scope {:.3?}, unknown recall {:.3?}; unknown below {:.3}",
        evaluation.accuracy(),
        evaluation.in_scope_accuracy(),
        evaluation.unknown_recall(),
        measured.threshold()
    );
    // the figure in docs/SKILLS.md, of the head trained without the validation sentences
    assert!(evaluation.accuracy() >= 0.91, "validation accuracy {}", evaluation.accuracy());
    if let Some(clinc_validation) = clinc("val.tsv") {
        for (name, model) in [("measured", &measured), ("final", &final_model)] {
            let e = figures(model, &clinc_validation);
            println!(
                "CLINC150 validation, {name}: in-scope {:.3?}, unknown recall {:.3?}",
                e.in_scope_accuracy(),
                e.unknown_recall()
            );
        }
    }
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("models/intent_minilm_head.safetensors");
    if std::env::var_os("ARBOR_WRITE_MINILM_HEAD").is_some_and(|v| v == "1") {
        final_model.save_head(&path).expect("writes the head");
        println!("wrote {}", path.display());
        return;
    }
    let shipped = MinilmModel::installed().unwrap_or_else(|e| panic!("{e}"));
    // within rounding, as the probabilities below: the order of the sums (threads, the
    // CPU's vector width) moves the last bits (0.5452556 shipped, 0.54525554 retrained on
    // another machine)
    let (written, retrained) = (shipped.threshold(), final_model.threshold());
    assert!((written - retrained).abs() < 1e-5, "the shipped head's threshold is stale: {written} vs {retrained}");
    let texts: Vec<&str> = validation.iter().map(|e| e.text.as_str()).collect();
    let a = shipped.probabilities(&texts).expect("runs");
    let b = final_model.probabilities(&texts).expect("runs");
    for (x, y) in a.iter().flatten().zip(b.iter().flatten()) {
        assert!((x - y).abs() < 1e-4, "the shipped head is stale: rerun with ARBOR_WRITE_MINILM_HEAD=1 ({x} vs {y})");
    }
}
