//! Fine-tuning the sentence encoder for the intents, as the original system fine-tuned its
//! BERT: low-rank adapters ([`Adapter`]) on the top layers learn, with a linear layer over
//! the sentence embedding, to tell the seven classes apart; the encoder's own weights stay
//! frozen. The head that ships is then trained afresh, as before, over the tuned
//! embeddings (see [`super::minilm`]).
//!
//! The layers below the first adapted one do not change, so their output is computed once
//! per batch; the batches are fixed (sentences sorted by length, so that a batch pads
//! little) and visited in a seeded random order each epoch, so a tuning is repeatable.

use candle_core::{DType, Device, Tensor, Var};
use candle_nn::{AdamW, Optimizer, ParamsAdamW};

use super::bert::{mean_pool, Adapter, Bert};
use super::builtin::class_of;
use super::classifier::SeededRng;
use super::minilm::Encoder;
use super::IntentError;
use crate::dialogue::intent_data::{Example, INTENTS};

/// How to fine-tune.
#[derive(Clone, Debug, PartialEq)]
pub struct Tuning {
    /// The adapters' rank; 0 for no tuning.
    pub rank: usize,
    /// LoRA's alpha: an adapter's output is scaled by `alpha / rank`.
    pub alpha: f64,
    /// How many of the top layers get adapters.
    pub layers: usize,
    pub epochs: usize,
    /// Sentences a step.
    pub batch: usize,
    pub learning_rate: f64,
    pub seed: u64,
}

impl Tuning {
    /// No fine-tuning: the encoder as it ships.
    pub const NONE: Tuning =
        Tuning { rank: 0, alpha: 0.0, layers: 0, epochs: 0, batch: 1, learning_rate: 0.0, seed: 0 };
}

/// The tuning head multiplies the unit-length embedding by this before its linear layer,
/// so that its logits can grow large enough for confident answers in a few hundred steps.
const EMBEDDING_SCALE: f64 = 10.0;

/// One fixed batch: the frozen layers' output, what padding adds to attention scores, the
/// mask and the classes.
struct Prepared {
    states: Tensor,
    bias: Tensor,
    mask: Tensor,
    targets: Tensor,
}

/// Learns an adapter for `encoder` from `examples` (the six intents and `unknown`), telling
/// `progress` of each batch done (done, total over all epochs).
pub fn tune(
    encoder: &Encoder,
    examples: &[&Example],
    tuning: &Tuning,
    progress: &dyn Fn(usize, usize),
) -> Result<Adapter, IntentError> {
    if tuning.rank == 0 || tuning.layers == 0 || tuning.epochs == 0 || examples.is_empty() {
        return Ok(Adapter::default());
    }
    let bert = encoder.bert();
    let first = bert.layers().saturating_sub(tuning.layers);
    let classes: Vec<u32> =
        examples.iter().map(|e| class_of(&e.label).map(|c| c as u32)).collect::<Result<Vec<_>, _>>()?;
    let texts: Vec<&str> = examples.iter().map(|e| e.text.as_str()).collect();
    // each sentence's token count: its mask's ones, all tokenised at once
    let lengths = encoder.tokenise(&texts)?.mask.sum(1)?.to_vec1::<u32>()?;
    let mut order: Vec<usize> = (0..texts.len()).collect();
    order.sort_by_key(|&i| (lengths[i], i));
    let prepared = order
        .chunks(tuning.batch.max(1))
        .map(|chunk| prepare(encoder, bert, first, chunk, &texts, &classes))
        .collect::<Result<Vec<_>, IntentError>>()?;

    let mut rng = SeededRng::new(tuning.seed);
    let (adapter, mut vars) =
        Adapter::fresh(first..bert.layers(), bert.hidden(), tuning.rank, tuning.alpha, |low, high| {
            rng.uniform(low, high)
        })?;
    let weight = Var::zeros((INTENTS.len() + 1, bert.hidden()), DType::F32, &Device::Cpu)?;
    let bias = Var::zeros(INTENTS.len() + 1, DType::F32, &Device::Cpu)?;
    vars.extend([weight.clone(), bias.clone()]);
    let params = ParamsAdamW { lr: tuning.learning_rate, weight_decay: 0.01, ..ParamsAdamW::default() };
    let mut optimiser = AdamW::new(vars, params)?;
    let mut visit: Vec<usize> = (0..prepared.len()).collect();
    let (total, mut done) = (tuning.epochs * prepared.len(), 0);
    for _ in 0..tuning.epochs {
        // Fisher–Yates with the seeded generator
        for i in (1..visit.len()).rev() {
            let j = ((rng.unit() * (i + 1) as f32) as usize).min(i);
            visit.swap(i, j);
        }
        for &b in &visit {
            let batch = &prepared[b];
            let states = bert.run_layers(&batch.states, &batch.bias, first, bert.layers(), Some(&adapter))?;
            let pooled = (mean_pool(&states, &batch.mask)? * EMBEDDING_SCALE)?;
            let logits = pooled.matmul(&weight.as_tensor().t()?)?.broadcast_add(bias.as_tensor())?;
            let loss = candle_nn::loss::cross_entropy(&logits, &batch.targets)?;
            optimiser.backward_step(&loss)?;
            done += 1;
            progress(done, total);
        }
    }
    Ok(adapter.detached())
}

fn prepare(
    encoder: &Encoder,
    bert: &Bert,
    first: usize,
    chunk: &[usize],
    texts: &[&str],
    classes: &[u32],
) -> Result<Prepared, IntentError> {
    let batch = encoder.tokenise(&chunk.iter().map(|&i| texts[i]).collect::<Vec<_>>())?;
    let bias = Bert::attention_bias(&batch)?;
    let states = bert.run_layers(&bert.embed(&batch)?, &bias, 0, first, None)?.detach();
    let targets = Tensor::from_vec(chunk.iter().map(|&i| classes[i]).collect::<Vec<_>>(), chunk.len(), &Device::Cpu)?;
    Ok(Prepared { states, bias, mask: batch.mask, targets })
}
