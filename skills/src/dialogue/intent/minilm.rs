//! The sentence-encoder intent backend: all-MiniLM-L6-v2 (a 6-layer BERT, 384-dimensional
//! sentence embeddings) and a small trained [`Classifier`], the head, over its embeddings.
//!
//! The head reads a sentence's embedding followed by the built-in backend's hashed n-grams
//! ([`features`]): on our validation files that linear model beat the embedding alone
//! (accuracy 0.87 against 0.79 with the shipped settings; 0.87 against 0.81 at the median
//! of a 32-setting sweep), the n-grams catching the words the frozen encoder blurs ("hey robot, what time is it" is close to a greeting for it). Like
//! the built-in model it has seven classes, the intents and `unknown`.
//!
//! The encoder's three files (`config.json`, `tokenizer.json`, `model.safetensors`, 87 MiB)
//! are not in the repository: `arbor models install minilm` puts them in [`install_dir`].
//! The head is small (31,000 weights) and ships in the binary, from
//! `skills/models/intent_minilm_head.safetensors`, made by [`MinilmModel::train_final`]
//! and [`MinilmModel::save_head`] from the project's sentences and CLINC150's training
//! split (`skills/tests/intent_minilm.rs` remakes it and checks that it is current).
//!
//! An embedding is what sentence-transformers computes for this model: the token vectors of
//! the last layer, averaged over the sentence's tokens (padding left out), scaled to length 1.

use std::path::{Path, PathBuf};
use std::sync::Arc;

use candle_core::{DType, Device, Tensor};
use candle_nn::VarBuilder;
use tokenizers::{PaddingStrategy, Tokenizer, TruncationParams};

use super::bert::{mean_pool, Adapter, Batch, Bert, BertConfig};

use super::builtin::{class_of, threshold_for};
use super::classifier::{Classifier, Training};
use super::features::{features, BUCKETS};
use super::tuning::{tune, Tuning};
use super::{quiet, Backend, IntentError, IntentModel, Progress, Stages, Step, TO_MEASURE, TO_SHIP};
use crate::dialogue::intent_data::{Example, INTENTS};

/// The files of an installed encoder, all in one folder.
pub const MODEL_FILES: [&str; 3] = ["config.json", "tokenizer.json", "model.safetensors"];

/// What the user runs to get the encoder.
pub const INSTALL_COMMAND: &str = "arbor models install minilm";

/// Longer sentences are cut to this many tokens (the model was trained on 128).
pub const MAX_TOKENS: usize = 128;

/// Sentences encoded in one forward pass.
const BATCH: usize = 64;

/// The shipped head, compiled in.
const SHIPPED_HEAD: &[u8] = include_bytes!("../../../models/intent_minilm_head.safetensors");

/// How the head is trained, chosen on the validation files (ours and CLINC150's;
/// `docs/SKILLS.md` has the sweep): a linear head, a fifth of its inputs dropped in each
/// step. A hidden layer of 64 was no better by more than a sentence in a hundred.
pub const TRAINING: Training =
    Training { hidden: 0, steps: 300, learning_rate: 0.01, weight_decay: 0.1, input_dropout: 0.2, seed: 1 };

/// How `arbor train intent --backend minilm --tune` fine-tunes the encoder before the head
/// is trained, chosen on the validation files (`docs/SKILLS.md`). The shipped head is not
/// fine-tuned: over three seeds this was no better on validation, trading `unknown` recall
/// for in-scope accuracy.
pub const TUNING: Tuning =
    Tuning { rank: 8, alpha: 16.0, layers: 2, epochs: 3, batch: 32, learning_rate: 1e-3, seed: 1 };

/// The folder that holds every model `arbor models install` fetches: `$ARBOR_MODELS` when it
/// is set, else `$XDG_CACHE_HOME/arbor/models`, else `$HOME/.cache/arbor/models` (and
/// `.arbor/models` in the current folder when even `HOME` is unset).
pub fn models_dir() -> PathBuf {
    let var = |name: &str| std::env::var_os(name).filter(|v| !v.is_empty()).map(PathBuf::from);
    if let Some(dir) = var("ARBOR_MODELS") {
        return dir;
    }
    if let Some(cache) = var("XDG_CACHE_HOME") {
        return cache.join("arbor").join("models");
    }
    match var("HOME") {
        Some(home) => home.join(".cache").join("arbor").join("models"),
        None => PathBuf::from(".arbor").join("models"),
    }
}

/// Where the encoder lives: `minilm` in [`models_dir`].
pub fn install_dir() -> PathBuf {
    models_dir().join("minilm")
}

/// Whether [`install_dir`] holds the encoder's three files (it may still be damaged: only
/// [`Encoder::load`] tells).
pub fn is_installed() -> bool {
    let dir = install_dir();
    MODEL_FILES.iter().all(|name| dir.join(name).is_file())
}

/// A sentence encoder: a BERT model and its tokenizer.
pub struct Encoder {
    bert: Bert,
    tokenizer: Tokenizer,
    dimensions: usize,
    device: Device,
}

impl Encoder {
    /// Loads the encoder in `dir`. A missing or damaged file is an error that names it and
    /// says to run `arbor models install minilm`.
    pub fn load(dir: &Path) -> Result<Encoder, IntentError> {
        Encoder::load_files(dir).map_err(|fault| {
            IntentError::new(format!(
                "the sentence encoder's `{}` in `{}` {}; run `{INSTALL_COMMAND}`",
                fault.file,
                dir.to_string_lossy().replace('\\', "/"),
                fault.problem
            ))
        })
    }

    /// [`load`](Self::load), with the fault as data: which file, and what is wrong with it.
    #[allow(clippy::wildcard_enum_match_arm, reason = "`io::ErrorKind` is std's and non-exhaustive")]
    pub fn load_files(dir: &Path) -> Result<Encoder, FileFault> {
        let fault = |file: &'static str, problem: String| FileFault { file, problem };
        let read = |file: &'static str| -> Result<Vec<u8>, FileFault> {
            std::fs::read(dir.join(file)).map_err(|e| {
                let problem = match e.kind() {
                    std::io::ErrorKind::NotFound => "is missing".to_string(),
                    _ => format!("cannot be read: {}", plain(&e.to_string())),
                };
                fault(file, problem)
            })
        };
        let config: BertConfig = serde_json::from_slice(&read("config.json")?)
            .map_err(|e| fault("config.json", format!("is not a BERT configuration: {e}")))?;
        let mut tokenizer = Tokenizer::from_bytes(read("tokenizer.json")?)
            .map_err(|e| fault("tokenizer.json", format!("is not a tokenizer: {}", first_line(&e.to_string()))))?;
        // the file pads every sentence to 128 tokens; a batch needs only its longest
        let mut padding = tokenizer.get_padding().cloned().unwrap_or_default();
        padding.strategy = PaddingStrategy::BatchLongest;
        tokenizer.with_padding(Some(padding));
        let limit = MAX_TOKENS.min(config.max_position_embeddings);
        let truncation = TruncationParams { max_length: limit, ..TruncationParams::default() };
        tokenizer
            .with_truncation(Some(truncation))
            .map_err(|e| fault("tokenizer.json", format!("cannot truncate: {}", first_line(&e.to_string()))))?;
        let device = Device::Cpu;
        let weights = read("model.safetensors")?;
        let not_weights = |e: candle_core::Error| {
            fault("model.safetensors", format!("does not hold the model's weights: {}", IntentError::from(e)))
        };
        let vb = VarBuilder::from_slice_safetensors(&weights, DType::F32, &device).map_err(not_weights)?;
        let bert = Bert::load(vb, &config).map_err(not_weights)?;
        let encoder = Encoder { bert, tokenizer, dimensions: config.hidden_size, device };
        // the weights' names and shapes fit the configuration; one sentence shows they run
        encoder.encode(&["hello"]).map_err(|e| fault("model.safetensors", format!("does not run: {e}")))?;
        Ok(encoder)
    }

    /// The installed encoder, from [`install_dir`].
    pub fn installed() -> Result<Encoder, IntentError> {
        Encoder::load(&install_dir())
    }

    /// The length of an embedding (384 for all-MiniLM-L6-v2).
    pub fn dimensions(&self) -> usize {
        self.dimensions
    }

    /// The embedding of each text, in order: unit vectors, [`Encoder::dimensions`] long.
    pub fn encode(&self, texts: &[&str]) -> Result<Vec<Vec<f32>>, IntentError> {
        self.encode_with(texts, None)
    }

    /// [`encode`](Self::encode) through the encoder fine-tuned by `adapter`.
    pub fn encode_with(&self, texts: &[&str], adapter: Option<&Adapter>) -> Result<Vec<Vec<f32>>, IntentError> {
        let mut embeddings = Vec::with_capacity(texts.len());
        for batch in texts.chunks(BATCH) {
            let batch = self.tokenise(batch)?;
            let tokens = self.bert.forward(&batch, adapter)?;
            embeddings.extend(mean_pool(&tokens, &batch.mask)?.to_vec2::<f32>()?);
        }
        Ok(embeddings)
    }

    /// The embeddings of a batch tokenised elsewhere (the word vectors' one-token
    /// sentences, `[CLS] token [SEP]`), as [`encode`](Self::encode) makes them.
    pub fn encode_batch(&self, batch: &Batch) -> Result<Vec<Vec<f32>>, IntentError> {
        let tokens = self.bert.forward(batch, None)?;
        Ok(mean_pool(&tokens, &batch.mask)?.to_vec2::<f32>()?)
    }

    /// The texts as one batch of tokens, padded to the longest.
    pub fn tokenise(&self, texts: &[&str]) -> Result<Batch, IntentError> {
        let encodings = self
            .tokenizer
            .encode_batch(texts.to_vec(), true)
            .map_err(|e| IntentError::new(format!("cannot tokenise: {}", first_line(&e.to_string()))))?;
        let stack = |field: fn(&tokenizers::Encoding) -> &[u32]| -> Result<Tensor, IntentError> {
            let rows = encodings.iter().map(|e| Tensor::new(field(e), &self.device)).collect::<Result<Vec<_>, _>>()?;
            Ok(Tensor::stack(&rows, 0)?)
        };
        Ok(Batch {
            ids: stack(tokenizers::Encoding::get_ids)?,
            types: stack(tokenizers::Encoding::get_type_ids)?,
            mask: stack(tokenizers::Encoding::get_attention_mask)?,
        })
    }

    /// The tokenizer's vocabulary: words and word pieces (`##ing`), and the special tokens.
    pub fn vocabulary(&self) -> Vec<String> {
        let mut words: Vec<(String, u32)> = self.tokenizer.get_vocab(false).into_iter().collect();
        words.sort_by_key(|(_, id)| *id);
        words.into_iter().map(|(word, _)| word).collect()
    }

    /// The network itself.
    pub fn bert(&self) -> &Bert {
        &self.bert
    }
}

/// A file of the encoder that is missing or unusable.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct FileFault {
    /// One of [`MODEL_FILES`].
    pub file: &'static str,
    /// What is wrong with it, as the end of a sentence: `is missing`, `is not a tokenizer: …`.
    pub problem: String,
}

impl std::fmt::Display for FileFault {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "`{}` {}", self.file, self.problem)
    }
}

fn first_line(text: &str) -> &str {
    text.lines().next().unwrap_or(text)
}

/// An OS message without its error number, lower-case.
fn plain(text: &str) -> String {
    let text = text.split(" (os error").next().unwrap_or(text);
    let mut chars = text.chars();
    match chars.next() {
        Some(first) => first.to_lowercase().chain(chars).collect(),
        None => String::new(),
    }
}

/// The sentence-encoder backend: an [`Encoder`], the [`Adapter`] that fine-tunes it (empty
/// for none), and a head over what they read.
pub struct MinilmModel {
    encoder: Arc<Encoder>,
    adapter: Adapter,
    head: Classifier,
}

impl MinilmModel {
    /// The installed encoder with the shipped head.
    pub fn installed() -> Result<MinilmModel, IntentError> {
        MinilmModel::installed_with_head(SHIPPED_HEAD).map_err(|e| match Encoder::installed() {
            Ok(_) => IntentError::new(format!(
                "the sentence encoder's shipped intent head is damaged ({e}); run `arbor train intent --backend minilm`"
            )),
            Err(_) => e,
        })
    }

    /// The installed encoder with the head in `head` (the bytes of a file [`save_head`]
    /// wrote).
    ///
    /// [`save_head`]: MinilmModel::save_head
    pub fn installed_with_head(head: &[u8]) -> Result<MinilmModel, IntentError> {
        MinilmModel::with_head(Arc::new(Encoder::installed()?), head)
    }

    /// `encoder` with the head (and the adapter, if the file has one) in `head`.
    pub fn with_head(encoder: impl Into<Arc<Encoder>>, head: &[u8]) -> Result<MinilmModel, IntentError> {
        let tensors = candle_core::safetensors::load_buffer(head, &Device::Cpu)?;
        let adapter = Adapter::from_tensors(&tensors).map_err(IntentError::new)?;
        MinilmModel::new(encoder, adapter, Classifier::from_tensors(tensors)?)
    }

    /// An encoder, its adapter and a head trained for them.
    pub fn new(
        encoder: impl Into<Arc<Encoder>>,
        adapter: Adapter,
        head: Classifier,
    ) -> Result<MinilmModel, IntentError> {
        let encoder = encoder.into();
        let inputs = head_inputs(&encoder);
        if head.inputs() != inputs || head.classes() != INTENTS.len() + 1 {
            return Err(IntentError::new(format!(
                "the head is for {} inputs and {} classes, not {inputs} and {} (the intents and `unknown`)",
                head.inputs(),
                head.classes(),
                INTENTS.len() + 1
            )));
        }
        let size = encoder.dimensions();
        let layers = encoder.bert().layers();
        let fits = adapter.layers.iter().all(|(&layer, a)| {
            layer < layers
                && [&a.query, &a.value].iter().all(|p| {
                    p.a.dims2().is_ok_and(|(_, width)| width == size)
                        && p.b.dims2().is_ok_and(|(height, _)| height == size)
                })
        });
        if !fits {
            return Err(IntentError::new("the head's adapter does not fit this encoder"));
        }
        Ok(MinilmModel { encoder, adapter, head })
    }

    /// Trains a head on `train` (the six intents, and `unknown` as a class of its own), then
    /// chooses its `unknown` threshold on `validation` (intents and `unknown` sentences
    /// mixed). No fine-tuning.
    pub fn train(
        encoder: impl Into<Arc<Encoder>>,
        train: &[Example],
        validation: &[Example],
        training: &Training,
    ) -> Result<MinilmModel, IntentError> {
        MinilmModel::train_with_extra(encoder, train, &[], validation, training, &Tuning::NONE, &quiet)
    }

    /// Fine-tunes the encoder as `tuning` says on `train` and `extra_train` together, then
    /// trains a head over the tuned embeddings and chooses its threshold on `validation`.
    /// `extra_train` is for sentences from elsewhere (the shipped head also learnt from
    /// CLINC150's training split). Each stage's steps are reported to `progress`.
    pub fn train_with_extra(
        encoder: impl Into<Arc<Encoder>>,
        train: &[Example],
        extra_train: &[Example],
        validation: &[Example],
        training: &Training,
        tuning: &Tuning,
        progress: Progress<'_>,
    ) -> Result<MinilmModel, IntentError> {
        let encoder = encoder.into();
        let all: Vec<&Example> = train.iter().chain(extra_train).collect();
        let report = |done, total| progress(Step { stage: TO_MEASURE.tuning, done, total });
        let adapter = tune(&encoder, &all, tuning, &report)?;
        let mut head = train_head(&encoder, &adapter, &all, training, progress, &TO_MEASURE)?;
        head.threshold =
            threshold_for(validation, |texts| head.probabilities(&inputs(&encoder, &adapter, texts, &|_, _| {})?))?;
        MinilmModel::new(encoder, adapter, head)
    }

    /// The model to measure and the model to ship, as the built-in backend's
    /// `train_final`: the first is [`train_with_extra`](Self::train_with_extra)'s; the
    /// second is tuned and trained again, with the same settings, on `train`, `extra_train`
    /// and `validation` together, and keeps the first one's threshold.
    pub fn train_final(
        encoder: impl Into<Arc<Encoder>>,
        train: &[Example],
        extra_train: &[Example],
        validation: &[Example],
        training: &Training,
        tuning: &Tuning,
        progress: Progress<'_>,
    ) -> Result<(MinilmModel, MinilmModel), IntentError> {
        let encoder = encoder.into();
        let measured = MinilmModel::train_with_extra(
            Arc::clone(&encoder),
            train,
            extra_train,
            validation,
            training,
            tuning,
            progress,
        )?;
        let all: Vec<&Example> = train.iter().chain(extra_train).chain(validation).collect();
        let report = |done, total| progress(Step { stage: TO_SHIP.tuning, done, total });
        let adapter = tune(&encoder, &all, tuning, &report)?;
        let mut head = train_head(&encoder, &adapter, &all, training, progress, &TO_SHIP)?;
        head.threshold = measured.head.threshold;
        let shipped = MinilmModel::new(encoder, adapter, head)?;
        Ok((measured, shipped))
    }

    /// Writes the head and the adapter (not the encoder) to `path`, as [`Classifier::save`]
    /// does.
    pub fn save_head(&self, path: &Path) -> Result<(), IntentError> {
        self.head.save_with(path, self.adapter.tensors()?)
    }

    pub fn encoder(&self) -> &Arc<Encoder> {
        &self.encoder
    }

    pub fn head(&self) -> &Classifier {
        &self.head
    }

    /// The fine-tuning adapter (empty when the encoder runs as it ships).
    pub fn adapter(&self) -> &Adapter {
        &self.adapter
    }

    /// The embeddings this model's head reads (the tuned encoder's).
    pub fn embeddings(&self, texts: &[&str]) -> Result<Vec<Vec<f32>>, IntentError> {
        self.encoder.encode_with(texts, Some(&self.adapter))
    }
}

/// The length of the head's input for `encoder`: the embedding, then the n-grams.
pub fn head_inputs(encoder: &Encoder) -> usize {
    encoder.dimensions() + BUCKETS
}

/// Sentences encoded at once while training, so that the encoding can report its progress:
/// whole batches, so the embeddings are those of one call.
const ENCODING_CHUNK: usize = 4 * BATCH;

/// What the head reads for each text: its embedding, then its n-gram features; `progress`
/// hears of each chunk of texts encoded (done, total).
fn inputs(
    encoder: &Encoder,
    adapter: &Adapter,
    texts: &[&str],
    progress: &dyn Fn(usize, usize),
) -> Result<Vec<Vec<f32>>, IntentError> {
    let mut rows = Vec::with_capacity(texts.len());
    for chunk in texts.chunks(ENCODING_CHUNK) {
        progress(rows.len(), texts.len());
        rows.extend(encoder.encode_with(chunk, Some(adapter))?);
    }
    progress(rows.len(), texts.len());
    for (row, text) in rows.iter_mut().zip(texts) {
        row.extend(features(text));
    }
    Ok(rows)
}

/// Encodes `examples` and trains a head on them, reporting both under `stages`.
fn train_head(
    encoder: &Encoder,
    adapter: &Adapter,
    examples: &[&Example],
    training: &Training,
    progress: Progress<'_>,
    stages: &Stages,
) -> Result<Classifier, IntentError> {
    let labels = examples.iter().map(|e| class_of(&e.label)).collect::<Result<Vec<_>, _>>()?;
    let texts: Vec<&str> = examples.iter().map(|e| e.text.as_str()).collect();
    let rows = inputs(encoder, adapter, &texts, &|done, total| progress(Step { stage: stages.encoding, done, total }))?;
    let report = |done, total| progress(Step { stage: stages.training, done, total });
    Classifier::train(&rows, &labels, INTENTS.len() + 1, training, &report)
}

impl IntentModel for MinilmModel {
    fn backend(&self) -> Backend {
        Backend::Minilm
    }

    fn probabilities(&self, texts: &[&str]) -> Result<Vec<Vec<f32>>, IntentError> {
        self.head.probabilities(&inputs(&self.encoder, &self.adapter, texts, &|_, _| {})?)
    }

    fn threshold(&self) -> f32 {
        self.head.threshold
    }
}
