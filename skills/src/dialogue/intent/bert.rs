//! The BERT encoder that all-MiniLM-L6-v2 is, written with candle's differentiable
//! operations, and low-rank adapters (LoRA) that fine-tune it.
//!
//! candle-transformers has a BERT, but its layer norm and softmax are candle-nn's fused
//! kernels, which have no backward pass: nothing below them can learn. Here both are
//! written out of elementary operations, so gradients reach every layer. The frozen weights
//! stay as the model ships them; what learns is an [`Adapter`]: for each adapted layer, two
//! thin matrices `A` (rank × 384) and `B` (384 × rank) beside the query and the value
//! projections, adding `B·A·x` to what they compute (Hu et al. 2021, "LoRA"). `B` starts at
//! zero, so an untrained adapter changes nothing, and a rank-8 adapter on all six layers is
//! 74,000 numbers against the encoder's 22 million.
//!
//! The weights are read by the names of Hugging Face's `BertModel` (`embeddings.…`,
//! `encoder.layer.N.…`), with or without a `bert.` prefix.

use std::collections::HashMap;

use candle_core::{DType, Device, Tensor, Var, D};
use candle_nn::VarBuilder;
use serde::Deserialize;

/// What `config.json` says about the network (the fields this encoder reads).
#[derive(Clone, Debug, Deserialize)]
pub struct BertConfig {
    pub vocab_size: usize,
    pub hidden_size: usize,
    pub num_hidden_layers: usize,
    pub num_attention_heads: usize,
    pub intermediate_size: usize,
    pub max_position_embeddings: usize,
    #[serde(default = "two")]
    pub type_vocab_size: usize,
    #[serde(default = "bert_eps")]
    pub layer_norm_eps: f64,
    #[serde(default = "gelu")]
    pub hidden_act: String,
}

fn two() -> usize {
    2
}

fn bert_eps() -> f64 {
    1e-12
}

fn gelu() -> String {
    "gelu".to_string()
}

/// A weight matrix and its bias: `x·Wᵀ + b`.
struct Dense {
    weight_t: Tensor,
    bias: Tensor,
}

impl Dense {
    fn load(vb: &VarBuilder, inputs: usize, outputs: usize) -> candle_core::Result<Dense> {
        let weight = vb.get((outputs, inputs), "weight")?;
        // transposed once here, not at every call
        Ok(Dense { weight_t: weight.t()?.contiguous()?, bias: vb.get(outputs, "bias")? })
    }

    /// `x` is (rows, inputs).
    fn forward(&self, x: &Tensor) -> candle_core::Result<Tensor> {
        x.matmul(&self.weight_t)?.broadcast_add(&self.bias)
    }
}

struct Norm {
    gamma: Tensor,
    beta: Tensor,
    eps: f64,
}

impl Norm {
    fn load(vb: &VarBuilder, size: usize, eps: f64) -> candle_core::Result<Norm> {
        // old checkpoints call the two gamma and beta
        let get = |new: &str, old: &str| vb.get(size, new).or_else(|_| vb.get(size, old));
        Ok(Norm { gamma: get("weight", "gamma")?, beta: get("bias", "beta")?, eps })
    }

    /// Layer norm over the last dimension, out of differentiable operations.
    fn forward(&self, x: &Tensor) -> candle_core::Result<Tensor> {
        let mean = x.mean_keepdim(D::Minus1)?;
        let centred = x.broadcast_sub(&mean)?;
        let variance = centred.sqr()?.mean_keepdim(D::Minus1)?;
        let scale = (variance + self.eps)?.sqrt()?;
        centred.broadcast_div(&scale)?.broadcast_mul(&self.gamma)?.broadcast_add(&self.beta)
    }
}

struct Layer {
    query: Dense,
    key: Dense,
    value: Dense,
    attention_out: Dense,
    attention_norm: Norm,
    intermediate: Dense,
    output: Dense,
    output_norm: Norm,
}

/// One adapted projection: `x ↦ (x·Aᵀ)·Bᵀ · scale`.
#[derive(Clone, Debug)]
pub struct LowRank {
    pub a: Tensor,
    pub b: Tensor,
    pub scale: f64,
}

impl LowRank {
    fn forward(&self, x: &Tensor) -> candle_core::Result<Tensor> {
        x.matmul(&self.a.t()?)?.matmul(&self.b.t()?)? * self.scale
    }
}

/// The adapters of one layer.
#[derive(Clone, Debug)]
pub struct LayerAdapter {
    pub query: LowRank,
    pub value: LowRank,
}

/// Low-rank adapters for some of an encoder's layers (by index from the input; a layer
/// without one runs as the model ships).
#[derive(Clone, Debug, Default)]
pub struct Adapter {
    pub layers: HashMap<usize, LayerAdapter>,
}

/// The tensors' names in a weights file: `adapter.3.query.a`, `adapter.3.value.b`, … and
/// `adapter.scale`.
const PREFIX: &str = "adapter.";

impl Adapter {
    /// Fresh trainable adapters of `rank` for the layers in `layers`, each projection
    /// `size` wide: `A` uniform in ±1/√size from `uniform`, `B` zero. LoRA's scale is
    /// `alpha / rank`.
    pub fn fresh(
        layers: impl IntoIterator<Item = usize>,
        size: usize,
        rank: usize,
        alpha: f64,
        mut uniform: impl FnMut(f32, f32) -> f32,
    ) -> candle_core::Result<(Adapter, Vec<Var>)> {
        let device = Device::Cpu;
        let bound = 1.0 / (size as f32).sqrt();
        let mut vars = Vec::new();
        let mut low_rank = |vars: &mut Vec<Var>| -> candle_core::Result<LowRank> {
            let a: Vec<f32> = (0..rank * size).map(|_| uniform(-bound, bound)).collect();
            let a = Var::from_tensor(&Tensor::from_vec(a, (rank, size), &device)?)?;
            let b = Var::zeros((size, rank), DType::F32, &device)?;
            let pair = LowRank { a: a.as_tensor().clone(), b: b.as_tensor().clone(), scale: alpha / rank as f64 };
            vars.extend([a, b]);
            Ok(pair)
        };
        let mut adapter = Adapter::default();
        for layer in layers {
            let query = low_rank(&mut vars)?;
            let value = low_rank(&mut vars)?;
            adapter.layers.insert(layer, LayerAdapter { query, value });
        }
        Ok((adapter, vars))
    }

    /// The adapter's tensors under their file names (empty for no adapter).
    pub fn tensors(&self) -> candle_core::Result<HashMap<String, Tensor>> {
        let mut tensors = HashMap::new();
        let mut scale = None;
        for (layer, adapter) in &self.layers {
            for (name, part) in [("query", &adapter.query), ("value", &adapter.value)] {
                tensors.insert(format!("{PREFIX}{layer}.{name}.a"), part.a.detach());
                tensors.insert(format!("{PREFIX}{layer}.{name}.b"), part.b.detach());
                scale = Some(part.scale);
            }
        }
        if let Some(scale) = scale {
            tensors.insert(format!("{PREFIX}scale"), Tensor::new(&[scale as f32], &Device::Cpu)?);
        }
        Ok(tensors)
    }

    /// The adapter among `tensors` (a weights file's); none there is an empty adapter.
    pub fn from_tensors(tensors: &HashMap<String, Tensor>) -> Result<Adapter, String> {
        let mut adapter = Adapter::default();
        let scale = match tensors.get(&format!("{PREFIX}scale")) {
            Some(scale) => scale.flatten_all().and_then(|s| s.to_vec1::<f32>()).map_err(|e| e.to_string())?,
            None => return Ok(adapter),
        };
        let scale = f64::from(*scale.first().ok_or("the adapter's scale is empty")?);
        let mut layers: Vec<usize> =
            tensors.keys().filter_map(|name| name.strip_prefix(PREFIX)?.split('.').next()?.parse().ok()).collect();
        layers.sort_unstable();
        layers.dedup();
        for layer in layers {
            let get = |name: &str| {
                tensors
                    .get(&format!("{PREFIX}{layer}.{name}"))
                    .cloned()
                    .ok_or(format!("the adapter has no `{name}` for layer {layer}"))
            };
            let pair = |part: &str| -> Result<LowRank, String> {
                let a = get(&format!("{part}.a"))?;
                let b = get(&format!("{part}.b"))?;
                let fits = matches!((a.dims2(), b.dims2()), (Ok((rank, _)), Ok((_, r))) if rank == r);
                if !fits {
                    return Err(format!("the adapter's {part} matrices of layer {layer} do not fit together"));
                }
                Ok(LowRank { a, b, scale })
            };
            adapter.layers.insert(layer, LayerAdapter { query: pair("query")?, value: pair("value")? });
        }
        Ok(adapter)
    }

    /// The same adapter, its tensors no longer tracked for gradients.
    pub fn detached(&self) -> Adapter {
        let part = |p: &LowRank| LowRank { a: p.a.detach(), b: p.b.detach(), scale: p.scale };
        let layers = self
            .layers
            .iter()
            .map(|(&i, l)| (i, LayerAdapter { query: part(&l.query), value: part(&l.value) }))
            .collect();
        Adapter { layers }
    }

    pub fn is_empty(&self) -> bool {
        self.layers.is_empty()
    }

    /// How many numbers it holds.
    pub fn size(&self) -> usize {
        self.layers.values().flat_map(|l| [&l.query, &l.value]).map(|p| p.a.elem_count() + p.b.elem_count()).sum()
    }
}

/// The encoder: embeddings and transformer layers; [`Bert::forward`] gives the last layer's
/// token vectors.
pub struct Bert {
    word: Tensor,
    position: Tensor,
    token_type: Tensor,
    embedding_norm: Norm,
    layers: Vec<Layer>,
    heads: usize,
    hidden: usize,
}

/// Token ids, token types and the attention mask (1 for a token, 0 for padding), each
/// (sentences, tokens), as u32.
pub struct Batch {
    pub ids: Tensor,
    pub types: Tensor,
    pub mask: Tensor,
}

impl Bert {
    /// Reads the weights that `config` describes from `vb`.
    pub fn load(vb: VarBuilder, config: &BertConfig) -> candle_core::Result<Bert> {
        if config.hidden_act != "gelu" {
            candle_core::bail!("activation `{}` is not supported (only gelu)", config.hidden_act);
        }
        if config.num_attention_heads == 0 || !config.hidden_size.is_multiple_of(config.num_attention_heads) {
            candle_core::bail!(
                "{} attention heads do not divide {} dimensions",
                config.num_attention_heads,
                config.hidden_size
            );
        }
        // sentence-transformers' files have no prefix, BertForX checkpoints `bert.`
        let prefixed = !vb.contains_tensor("embeddings.word_embeddings.weight")
            && vb.contains_tensor("bert.embeddings.word_embeddings.weight");
        let vb = if prefixed { vb.pp("bert") } else { vb };
        let h = config.hidden_size;
        let eps = config.layer_norm_eps;
        let embeddings = vb.pp("embeddings");
        let word = embeddings.get((config.vocab_size, h), "word_embeddings.weight")?;
        let mut layers = Vec::with_capacity(config.num_hidden_layers);
        for index in 0..config.num_hidden_layers {
            let vb = vb.pp(format!("encoder.layer.{index}"));
            let attention = vb.pp("attention");
            layers.push(Layer {
                query: Dense::load(&attention.pp("self.query"), h, h)?,
                key: Dense::load(&attention.pp("self.key"), h, h)?,
                value: Dense::load(&attention.pp("self.value"), h, h)?,
                attention_out: Dense::load(&attention.pp("output.dense"), h, h)?,
                attention_norm: Norm::load(&attention.pp("output.LayerNorm"), h, eps)?,
                intermediate: Dense::load(&vb.pp("intermediate.dense"), h, config.intermediate_size)?,
                output: Dense::load(&vb.pp("output.dense"), config.intermediate_size, h)?,
                output_norm: Norm::load(&vb.pp("output.LayerNorm"), h, eps)?,
            });
        }
        Ok(Bert {
            word,
            position: embeddings.get((config.max_position_embeddings, h), "position_embeddings.weight")?,
            token_type: embeddings.get((config.type_vocab_size, h), "token_type_embeddings.weight")?,
            embedding_norm: Norm::load(&embeddings.pp("LayerNorm"), h, eps)?,
            layers,
            heads: config.num_attention_heads,
            hidden: h,
        })
    }

    pub fn layers(&self) -> usize {
        self.layers.len()
    }

    pub fn hidden(&self) -> usize {
        self.hidden
    }

    /// The embedding layer's output, (sentences, tokens, hidden).
    pub fn embed(&self, batch: &Batch) -> candle_core::Result<Tensor> {
        let (sentences, tokens) = batch.ids.dims2()?;
        let flat = |t: &Tensor, table: &Tensor| table.index_select(&t.flatten_all()?, 0);
        let positions = Tensor::arange(0u32, tokens as u32, batch.ids.device())?;
        let words = flat(&batch.ids, &self.word)?.reshape((sentences, tokens, self.hidden))?;
        let types = flat(&batch.types, &self.token_type)?.reshape((sentences, tokens, self.hidden))?;
        let positions = self.position.index_select(&positions, 0)?;
        self.embedding_norm.forward(&(words + types)?.broadcast_add(&positions)?)
    }

    /// What padding adds to the attention scores: 0 for a token, a large negative number
    /// for padding, (sentences, 1, 1, tokens).
    pub fn attention_bias(batch: &Batch) -> candle_core::Result<Tensor> {
        let mask = batch.mask.to_dtype(DType::F32)?;
        ((mask - 1.0)? * 10_000.0)?.unsqueeze(1)?.unsqueeze(1)
    }

    /// Runs layers `from..to` on `states` (sentences, tokens, hidden), with `adapter`'s
    /// adapters where it has them.
    pub fn run_layers(
        &self,
        states: &Tensor,
        bias: &Tensor,
        from: usize,
        to: usize,
        adapter: Option<&Adapter>,
    ) -> candle_core::Result<Tensor> {
        let mut states = states.clone();
        for index in from..to.min(self.layers.len()) {
            let adapted = adapter.and_then(|a| a.layers.get(&index));
            states = self.layer(index, &states, bias, adapted)?;
        }
        Ok(states)
    }

    fn layer(
        &self,
        index: usize,
        states: &Tensor,
        bias: &Tensor,
        adapter: Option<&LayerAdapter>,
    ) -> candle_core::Result<Tensor> {
        let layer = &self.layers[index];
        let (sentences, tokens, hidden) = states.dims3()?;
        let head_size = hidden / self.heads;
        let rows = states.reshape((sentences * tokens, hidden))?;
        let mut query = layer.query.forward(&rows)?;
        let mut value = layer.value.forward(&rows)?;
        if let Some(adapter) = adapter {
            query = (query + adapter.query.forward(&rows)?)?;
            value = (value + adapter.value.forward(&rows)?)?;
        }
        let key = layer.key.forward(&rows)?;
        // (sentences, heads, tokens, head size)
        let split = |t: Tensor| t.reshape((sentences, tokens, self.heads, head_size))?.transpose(1, 2)?.contiguous();
        let (query, key, value) = (split(query)?, split(key)?, split(value)?);
        let scores = (query.matmul(&key.t()?.contiguous()?)? / (head_size as f64).sqrt())?.broadcast_add(bias)?;
        let weights = candle_nn::ops::softmax(&scores, D::Minus1)?;
        let context = weights.matmul(&value)?.transpose(1, 2)?.contiguous()?.reshape((sentences * tokens, hidden))?;
        let attended = layer.attention_norm.forward(&(layer.attention_out.forward(&context)? + &rows)?)?;
        let inner = layer.intermediate.forward(&attended)?.gelu_erf()?;
        let out = layer.output_norm.forward(&(layer.output.forward(&inner)? + &attended)?)?;
        out.reshape((sentences, tokens, hidden))
    }

    /// The last layer's token vectors, (sentences, tokens, hidden).
    pub fn forward(&self, batch: &Batch, adapter: Option<&Adapter>) -> candle_core::Result<Tensor> {
        let bias = Bert::attention_bias(batch)?;
        self.run_layers(&self.embed(batch)?, &bias, 0, self.layers.len(), adapter)
    }
}

/// The mean of each sentence's token vectors (padding left out), scaled to length 1:
/// sentence-transformers' pooling for MiniLM. `states` is (sentences, tokens, hidden).
pub fn mean_pool(states: &Tensor, mask: &Tensor) -> candle_core::Result<Tensor> {
    let mask = mask.to_dtype(DType::F32)?.unsqueeze(2)?;
    // a sentence has at least its [CLS] and [SEP] tokens, so no count is zero
    let mean = states.broadcast_mul(&mask)?.sum(1)?.broadcast_div(&mask.sum(1)?)?;
    let length = mean.sqr()?.sum_keepdim(1)?.sqrt()?.clamp(1e-12, f64::MAX)?;
    mean.broadcast_div(&length)
}

#[cfg(test)]
mod tests {
    use super::*;
    use candle_nn::VarMap;

    fn tiny() -> (VarMap, Bert) {
        let config: BertConfig = serde_json::from_str(
            r#"{"vocab_size": 20, "hidden_size": 8, "num_hidden_layers": 2, "num_attention_heads": 2,
                "intermediate_size": 16, "max_position_embeddings": 16}"#,
        )
        .expect("a configuration");
        let varmap = VarMap::new();
        let vb = || VarBuilder::from_varmap(&varmap, DType::F32, &Device::Cpu);
        // loading creates the weights, at zero; they get the same arbitrary numbers in every
        // run, and a second load reads them (the first copied its matrices transposed)
        Bert::load(vb(), &config).expect("builds");
        let mut vars: Vec<(String, Var)> =
            varmap.data().lock().expect("the map").iter().map(|(k, v)| (k.clone(), v.clone())).collect();
        vars.sort_by(|a, b| a.0.cmp(&b.0));
        for (n, (_, var)) in vars.iter().enumerate() {
            let count = var.elem_count();
            let values: Vec<f32> = (0..count).map(|i| ((i * 7 + n * 13) as f32 * 0.61).sin() * 0.5).collect();
            var.set(&Tensor::from_vec(values, var.shape(), &Device::Cpu).expect("values")).expect("sets");
        }
        (varmap.clone(), Bert::load(vb(), &config).expect("builds"))
    }

    fn batch() -> Batch {
        let device = Device::Cpu;
        Batch {
            ids: Tensor::new(&[[2u32, 5, 7, 3], [2, 9, 3, 0]], &device).expect("ids"),
            types: Tensor::zeros((2, 4), DType::U32, &device).expect("types"),
            mask: Tensor::new(&[[1u32, 1, 1, 1], [1, 1, 1, 0]], &device).expect("mask"),
        }
    }

    #[test]
    fn the_written_out_layer_norm_is_candle_nns() {
        let x = Tensor::new(&[[1.0f32, -2.0, 0.5, 4.0], [0.1, 0.2, 0.3, 0.4]], &Device::Cpu).expect("x");
        let gamma = Tensor::new(&[1.0f32, 2.0, 0.5, -1.0], &Device::Cpu).expect("gamma");
        let beta = Tensor::new(&[0.0f32, 0.1, -0.2, 0.3], &Device::Cpu).expect("beta");
        let ours = Norm { gamma: gamma.clone(), beta: beta.clone(), eps: 1e-12 }.forward(&x).expect("runs");
        let fused = candle_nn::ops::layer_norm(&x, &gamma, &beta, 1e-12).expect("runs");
        let difference = (ours - fused).expect("same shape").abs().expect("abs").max_all().expect("max");
        assert!(difference.to_scalar::<f32>().expect("a number") < 1e-5);
    }

    #[test]
    fn padding_does_not_change_a_sentence_and_a_fresh_adapter_changes_nothing() {
        let (_varmap, bert) = tiny();
        let padded = mean_pool(&bert.forward(&batch(), None).expect("runs"), &batch().mask).expect("pools");
        let alone = Batch {
            ids: Tensor::new(&[[2u32, 9, 3]], &Device::Cpu).expect("ids"),
            types: Tensor::zeros((1, 3), DType::U32, &Device::Cpu).expect("types"),
            mask: Tensor::new(&[[1u32, 1, 1]], &Device::Cpu).expect("mask"),
        };
        let single = mean_pool(&bert.forward(&alone, None).expect("runs"), &alone.mask).expect("pools");
        let a = padded.get(1).expect("row").to_vec1::<f32>().expect("numbers");
        let b = single.get(0).expect("row").to_vec1::<f32>().expect("numbers");
        assert!(a.iter().zip(&b).all(|(x, y)| (x - y).abs() < 1e-4), "{a:?} {b:?}");

        let mut seed = 0.0f32;
        let (adapter, _vars) = Adapter::fresh([0, 1], 8, 2, 4.0, |low, high| {
            seed = (seed + 0.37) % 1.0;
            low + (high - low) * seed
        })
        .expect("adapter");
        let adapted = mean_pool(&bert.forward(&batch(), Some(&adapter)).expect("runs"), &batch().mask).expect("pools");
        let gap = (adapted - &padded).expect("same shape").abs().expect("abs").max_all().expect("max");
        assert!(gap.to_scalar::<f32>().expect("a number") < 1e-6);
    }

    #[test]
    fn gradients_reach_the_adapter_of_the_lowest_layer() {
        let (_varmap, bert) = tiny();
        let mut seed = 0.0f32;
        let (adapter, vars) = Adapter::fresh([0], 8, 2, 4.0, |low, high| {
            seed = (seed + 0.37) % 1.0;
            low + (high - low) * seed
        })
        .expect("adapter");
        let pooled = mean_pool(&bert.forward(&batch(), Some(&adapter)).expect("runs"), &batch().mask).expect("pools");
        let loss = pooled.get(0).expect("row").get(0).expect("number");
        let grads = loss.backward().expect("differentiable");
        // B is zero, so A's gradient is zero too; B's is not
        let b_grad = grads.get(vars[1].as_tensor()).expect("B has a gradient");
        assert!(b_grad.abs().and_then(|g| g.sum_all()).and_then(|s| s.to_scalar::<f32>()).expect("a number") > 0.0);
        // the round trip through a file's tensors keeps every layer and the scale
        let back = Adapter::from_tensors(&adapter.tensors().expect("tensors")).expect("reads back");
        assert_eq!(back.size(), adapter.size());
        assert_eq!(back.layers[&0].query.scale, 2.0);
    }
}
