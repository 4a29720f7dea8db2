//! Static word vectors distilled from the sentence encoder, so that the built-in intent
//! model knows words its training sentences never used ("lavatory" near "toilet").
//!
//! How the table is made ([`distil`], `arbor train intent --distil`), after Model2Vec's
//! recipe for distilling a sentence transformer into a lookup table:
//! 1. **Per-token encoding.** Each of the encoder's word tokens and word pieces made of
//!    letters (`toilet`, `##ing`: 26,503 of all-MiniLM-L6-v2's 30,522) is encoded alone, as
//!    the sentence `[CLS] token [SEP]`, and its output averaged and scaled to length 1, as
//!    the encoder reads a sentence.
//! 2. **Dimensionality reduction.** The 384-number vectors are centred and projected on
//!    their 64 principal components (the covariance's top eigenvectors, each
//!    signed so that its largest entry is positive, so the table is the same wherever it
//!    is made), then scaled to length 1 again.
//! 3. **Weighting.** A token's weight is smooth inverse frequency (Arora et al. 2017),
//!    `a / (a + p)` with `a` = 0.001 and `p` its share of the tokens of the training
//!    sentences: "the", "is" and "me" say little about the intent and weigh little; a
//!    token the training sentences never use weighs 1.
//! 4. **Quantisation.** Each number to a byte (`round(127 x) + 128`, the vectors being
//!    unit length), each weight to a byte (`round(255 w)`): 1.9 MB for the table.
//!
//! A sentence's vector is the weighted mean of its tokens' vectors, scaled to length 1;
//! its tokens are what the encoder's tokenizer would make of it (lower case, runs of
//! letters, each split into the longest word pieces in the table, first to last), so a word
//! the table does not hold whole still counts by its pieces.

use std::collections::HashMap;
use std::path::Path;
use std::sync::{Arc, OnceLock};

use candle_core::{Device, Tensor};
use nalgebra::{DMatrix, SymmetricEigen};

use super::bert::Batch;
use super::minilm::Encoder;
use super::IntentError;
use crate::dialogue::intent_data::Example;

/// How a table is distilled: the settings `arbor train intent --distil` uses are
/// [`DISTILLATION`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Distillation {
    /// The length of a word vector.
    pub dimensions: usize,
    /// Smooth inverse frequency's `a`; `None` weighs every token 1.
    pub sif_a: Option<f64>,
    /// Whether word pieces (`##ing`) go into the table beside whole words.
    pub pieces: bool,
}

/// The shipped table's settings, chosen on the validation files (docs/SKILLS.md):
/// 64 numbers a token keep the table under 2 MB; with `a` = 0.001 a token making up a
/// thousandth of the training text weighs a half.
pub const DISTILLATION: Distillation = Distillation { dimensions: 64, sif_a: Some(1e-3), pieces: true };

/// The longest word split into pieces; BERT's tokenizer gives up beyond 100 characters too.
const LONGEST_WORD: usize = 100;

/// Tokens encoded in one forward pass.
const BATCH: usize = 256;

/// The table `arbor train intent --distil` wrote last, compiled in.
const SHIPPED: &[u8] = include_bytes!("../../../models/intent_word_vectors.safetensors");

/// A table of quantised word vectors and their weights.
#[derive(Clone, Debug, PartialEq)]
pub struct WordVectors {
    tokens: Vec<String>,
    index: HashMap<String, usize>,
    dimensions: usize,
    /// `tokens.len()` rows of `dimensions` bytes.
    vectors: Vec<u8>,
    weights: Vec<u8>,
}

impl WordVectors {
    /// The shipped table, read once.
    pub fn shipped() -> Result<Arc<WordVectors>, IntentError> {
        static TABLE: OnceLock<Result<Arc<WordVectors>, IntentError>> = OnceLock::new();
        TABLE.get_or_init(|| WordVectors::from_bytes(SHIPPED).map(Arc::new)).clone().map_err(|e| {
            IntentError::new(format!("the shipped word vectors are damaged ({e}); run `arbor train intent --distil`"))
        })
    }

    fn new(
        tokens: Vec<String>,
        dimensions: usize,
        vectors: Vec<u8>,
        weights: Vec<u8>,
    ) -> Result<WordVectors, IntentError> {
        if dimensions == 0 || vectors.len() != tokens.len() * dimensions || weights.len() != tokens.len() {
            return Err(IntentError::new(format!(
                "the word vectors do not fit together: {} tokens, {} numbers, {} weights",
                tokens.len(),
                vectors.len(),
                weights.len()
            )));
        }
        let mut index = HashMap::with_capacity(tokens.len());
        for (at, token) in tokens.iter().enumerate() {
            if token.is_empty() || index.insert(token.clone(), at).is_some() {
                return Err(IntentError::new(format!("the word vectors hold the token {token:?} twice or empty")));
            }
        }
        Ok(WordVectors { tokens, index, dimensions, vectors, weights })
    }

    /// A table from the bytes of its safetensors file.
    pub fn from_bytes(bytes: &[u8]) -> Result<WordVectors, IntentError> {
        let file = safetensors::SafeTensors::deserialize(bytes)
            .map_err(|e| IntentError::new(format!("not a safetensors file: {e}")))?;
        let bytes_of = |name: &str, rank: usize| -> Result<(Vec<u8>, Vec<usize>), IntentError> {
            let view = file.tensor(name).map_err(|_| IntentError::new(format!("no tensor `{name}`")))?;
            if view.dtype() != safetensors::Dtype::U8 || view.shape().len() != rank {
                return Err(IntentError::new(format!("the tensor `{name}` is not {rank}-dimensional bytes")));
            }
            Ok((view.data().to_vec(), view.shape().to_vec()))
        };
        let text = String::from_utf8(bytes_of("tokens", 1)?.0)
            .map_err(|_| IntentError::new("the tensor `tokens` is not UTF-8 text"))?;
        let tokens = match text.as_str() {
            "" => Vec::new(),
            text => text.split('\n').map(str::to_owned).collect(),
        };
        let (vectors, shape) = bytes_of("vectors", 2)?;
        WordVectors::new(tokens, shape[1], vectors, bytes_of("weights", 1)?.0)
    }

    /// Writes the table to `path` as safetensors, atomically.
    pub fn save(&self, path: &Path) -> Result<(), IntentError> {
        let text = self.tokens.join("\n").into_bytes();
        let cpu = &Device::Cpu;
        let tensors: HashMap<String, Tensor> = [
            ("tokens".to_owned(), Tensor::from_vec(text.clone(), text.len(), cpu)?),
            ("vectors".to_owned(), Tensor::from_vec(self.vectors.clone(), (self.tokens.len(), self.dimensions), cpu)?),
            ("weights".to_owned(), Tensor::from_vec(self.weights.clone(), self.tokens.len(), cpu)?),
        ]
        .into_iter()
        .collect();
        let bytes = safetensors::serialize(&tensors, None).map_err(candle_core::Error::from)?;
        stdx::fs::write_atomically(path, &bytes).map_err(IntentError::io)
    }

    /// How many tokens the table holds.
    pub fn len(&self) -> usize {
        self.tokens.len()
    }

    pub fn is_empty(&self) -> bool {
        self.tokens.is_empty()
    }

    /// The length of a word vector.
    pub fn dimensions(&self) -> usize {
        self.dimensions
    }

    /// The table's tokens of `text`, by index: each run of letters, lower-cased, split into
    /// the longest pieces the table holds (`##` marking a piece inside a word); a word that
    /// cannot be split so is left out, as the encoder's tokenizer makes it `[UNK]`.
    pub fn tokens_of(&self, text: &str) -> Vec<usize> {
        let lower = text.to_lowercase();
        let mut found = Vec::new();
        for word in lower.split(|c: char| !c.is_ascii_lowercase()).filter(|w| !w.is_empty() && w.len() <= LONGEST_WORD)
        {
            let mut pieces = Vec::new();
            let mut start = 0;
            while start < word.len() {
                let piece = (start + 1..=word.len()).rev().find_map(|end| {
                    let part = &word[start..end];
                    let key = if start == 0 { part.to_owned() } else { format!("##{part}") };
                    self.index.get(&key).map(|&at| (at, end))
                });
                match piece {
                    Some((at, end)) => {
                        pieces.push(at);
                        start = end;
                    }
                    None => {
                        pieces.clear();
                        break;
                    }
                }
            }
            found.extend(pieces);
        }
        found
    }

    /// The token's vector, as numbers.
    fn vector(&self, at: usize) -> impl Iterator<Item = f32> + '_ {
        let d = self.dimensions;
        self.vectors[at * d..(at + 1) * d].iter().map(|&b| (f32::from(b) - 128.0) / 127.0)
    }

    /// The vector of `text`: the weighted mean of its tokens' vectors, unit length (all
    /// zero when the table holds none of its words).
    pub fn sentence_vector(&self, text: &str) -> Vec<f32> {
        let mut sum = vec![0.0f32; self.dimensions];
        for at in self.tokens_of(text) {
            let weight = f32::from(self.weights[at]) / 255.0;
            sum.iter_mut().zip(self.vector(at)).for_each(|(s, v)| *s += weight * v);
        }
        let length = sum.iter().map(|x| x * x).sum::<f32>().sqrt();
        if length > 0.0 {
            sum.iter_mut().for_each(|x| *x /= length);
        }
        sum
    }
}

/// Whether the encoder's token `token` goes into the table: a word made of letters, or with
/// `pieces` a word piece (`##ing`) too; never `[CLS]`, `[unused3]`, digits, punctuation or
/// other scripts.
fn is_word_token(token: &str, pieces: bool) -> bool {
    let letters = match token.strip_prefix("##") {
        Some(_) if !pieces => return false,
        Some(piece) => piece,
        None => token,
    };
    !letters.is_empty() && letters.bytes().all(|b| b.is_ascii_lowercase())
}

/// The encoder's word tokens (with `pieces`, its word pieces too), each encoded alone as
/// the sentence `[CLS] token [SEP]`: the first step of [`distil`], the slow one.
pub fn encode_tokens(encoder: &Encoder, pieces: bool) -> Result<(Vec<String>, Vec<Vec<f32>>), IntentError> {
    let vocabulary = encoder.vocabulary();
    let id_of = |token: &str| {
        vocabulary
            .iter()
            .position(|t| t == token)
            .and_then(|id| u32::try_from(id).ok())
            .ok_or_else(|| IntentError::new(format!("the encoder's vocabulary has no `{token}`")))
    };
    let (cls, sep) = (id_of("[CLS]")?, id_of("[SEP]")?);
    let chosen: Vec<(u32, String)> = vocabulary
        .iter()
        .enumerate()
        .filter(|(_, token)| is_word_token(token, pieces))
        .filter_map(|(id, token)| u32::try_from(id).ok().map(|id| (id, token.clone())))
        .collect();
    let mut encoded: Vec<Vec<f32>> = Vec::with_capacity(chosen.len());
    for batch in chosen.chunks(BATCH) {
        let ids: Vec<u32> = batch.iter().flat_map(|(id, _)| [cls, *id, sep]).collect();
        let ids = Tensor::from_vec(ids, (batch.len(), 3), &Device::Cpu)?;
        let batch = Batch { types: ids.zeros_like()?, mask: ids.ones_like()?, ids };
        encoded.extend(encoder.encode_batch(&batch)?);
    }
    Ok((chosen.into_iter().map(|(_, token)| token).collect(), encoded))
}

/// Distils the table from `encoder` as `settings` say, weighting tokens by their
/// frequency in `training` (the module's documentation gives the four steps).
pub fn distil(encoder: &Encoder, training: &[Example], settings: &Distillation) -> Result<WordVectors, IntentError> {
    let (tokens, encoded) = encode_tokens(encoder, settings.pieces)?;
    reduce(tokens, &encoded, training, settings)
}

/// The last three steps of [`distil`], from the tokens' encodings.
pub fn reduce(
    tokens: Vec<String>,
    encoded: &[Vec<f32>],
    training: &[Example],
    settings: &Distillation,
) -> Result<WordVectors, IntentError> {
    let reduced = principal_components(encoded, settings.dimensions)?;
    let vectors = reduced.iter().flatten().map(|&x| (quantise(x, 127.0) + 128) as u8).collect();
    // the weights come from the table's own tokenisation of the training sentences
    let unweighted = WordVectors::new(tokens, settings.dimensions, vectors, vec![255; reduced.len()])?;
    let Some(a) = settings.sif_a else { return Ok(unweighted) };
    let mut counts = vec![0usize; unweighted.len()];
    for example in training {
        unweighted.tokens_of(&example.text).into_iter().for_each(|at| counts[at] += 1);
    }
    let total = counts.iter().sum::<usize>().max(1) as f64;
    let weights = counts.iter().map(|&count| quantise(a / (a + count as f64 / total), 255.0) as u8).collect();
    WordVectors::new(unweighted.tokens, settings.dimensions, unweighted.vectors, weights)
}

/// `x` (within ±1, or 0..1) as a whole number of `1 / scale` steps.
fn quantise(x: f64, scale: f64) -> i32 {
    (x * scale).round().clamp(-scale, scale) as i32
}

/// `rows` centred and projected on their `dimensions` principal components, each result
/// scaled to length 1.
fn principal_components(rows: &[Vec<f32>], dimensions: usize) -> Result<Vec<Vec<f64>>, IntentError> {
    let width = rows.first().map_or(0, Vec::len);
    if rows.len() < 2 || width < dimensions {
        return Err(IntentError::new(format!("{} vectors of {width} cannot give {dimensions} components", rows.len())));
    }
    let n = rows.len() as f64;
    let mut mean = vec![0.0f64; width];
    for row in rows {
        mean.iter_mut().zip(row).for_each(|(m, &x)| *m += f64::from(x) / n);
    }
    let centred = DMatrix::from_fn(rows.len(), width, |r, c| f64::from(rows[r][c]) - mean[c]);
    let covariance = centred.transpose() * &centred / n;
    let eigen = SymmetricEigen::new(covariance);
    let mut order: Vec<usize> = (0..width).collect();
    order.sort_by(|&a, &b| eigen.eigenvalues[b].total_cmp(&eigen.eigenvalues[a]));
    let components: Vec<Vec<f64>> = order[..dimensions]
        .iter()
        .map(|&c| {
            let column: Vec<f64> = eigen.eigenvectors.column(c).iter().copied().collect();
            let largest = column.iter().copied().fold(0.0f64, |a, x| if x.abs() > a.abs() { x } else { a });
            column.into_iter().map(|x| x * largest.signum()).collect()
        })
        .collect();
    Ok((0..rows.len())
        .map(|r| {
            let mut projected: Vec<f64> = components
                .iter()
                .map(|component| component.iter().enumerate().map(|(c, w)| w * centred[(r, c)]).sum())
                .collect();
            let length = projected.iter().map(|x| x * x).sum::<f64>().sqrt();
            if length > 0.0 {
                projected.iter_mut().for_each(|x| *x /= length);
            }
            projected
        })
        .collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn table() -> WordVectors {
        let tokens = ["where", "toilet", "##s", "is", "the"].map(str::to_owned).to_vec();
        let mut vectors = vec![128u8; tokens.len() * 8];
        for (at, _) in tokens.iter().enumerate() {
            vectors[at * 8 + at] = 255;
        }
        WordVectors::new(tokens, 8, vectors, vec![255, 255, 255, 10, 10]).expect("fits")
    }

    #[test]
    fn words_split_into_the_longest_pieces_the_table_holds() {
        let t = table();
        assert_eq!(t.tokens_of("Where is the toilets?!"), vec![0, 3, 4, 1, 2]);
        // a word the table cannot spell is left out, as the tokenizer's `[UNK]`
        assert_eq!(t.tokens_of("where xyz"), vec![0]);
        assert!(t.tokens_of("42 !?").is_empty());
    }

    #[test]
    fn a_sentence_vector_is_unit_length_and_weighs_frequent_tokens_less() {
        let t = table();
        let v = t.sentence_vector("is the toilet");
        assert!((v.iter().map(|x| x * x).sum::<f32>() - 1.0).abs() < 1e-5);
        assert!(v[1] > 0.9 && v[3] < 0.1, "{:?}", &v[..5]);
        assert!(t.sentence_vector("nothing known").iter().all(|&x| x == 0.0));
    }

    #[test]
    fn the_file_round_trips_and_damage_is_an_error() {
        let t = table();
        let path = std::env::temp_dir().join(format!("arbor-word-vectors-{}.safetensors", std::process::id()));
        t.save(&path).expect("writes");
        let bytes = std::fs::read(&path).expect("reads");
        assert_eq!(WordVectors::from_bytes(&bytes).expect("loads"), t);
        assert!(WordVectors::from_bytes(&bytes[..bytes.len() / 2]).is_err());
        assert!(WordVectors::from_bytes(b"not a table").is_err());
        let _ = std::fs::remove_file(&path);
    }

    #[test]
    fn principal_components_keep_the_direction_of_most_variance() {
        let rows: Vec<Vec<f32>> = (0..50).map(|i| vec![i as f32, 0.1 * (i % 3) as f32, 1.0]).collect();
        let reduced = principal_components(&rows, 1).expect("reduces");
        // one component: every row is +1 or -1 along it, the first and last apart
        assert!((reduced[0][0] + reduced[49][0]).abs() < 1e-9 && reduced[0][0].abs() > 0.99);
    }
}
