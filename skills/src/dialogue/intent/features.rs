//! The built-in backend's view of a sentence: a bag of hashed n-grams.
//!
//! A sentence is [`normalise`]d, then counted as its words, its word pairs and the
//! character 3- to 5-grams of each word (with `<` and `>` marking the word's ends, as
//! fastText does). Character n-grams are what lets 25 sentences per intent cover the
//! misspellings a speech recogniser makes ("tolet", "remeber"): most of a misspelt
//! word's n-grams are the right word's. Each n-gram is hashed (FNV-1a) into one of
//! [`BUCKETS`] counts, and the vector is scaled to unit length so that long and short
//! sentences weigh the same.

use crate::dialogue::intent_data::normalise;

/// The length of a feature vector. 4096 buckets hold the ~3,000 distinct n-grams of the
/// training sentences with few collisions, at 0.5 MB of first-layer weights.
pub const BUCKETS: usize = 4096;

/// The shortest and the longest character n-gram counted.
const CHAR_GRAMS: std::ops::RangeInclusive<usize> = 3..=5;

/// The feature vector of `text`: [`BUCKETS`] numbers, unit length (all zero for a
/// sentence with no letters or digits).
pub fn features(text: &str) -> Vec<f32> {
    let mut counts = vec![0.0f32; BUCKETS];
    let normalised = normalise(text);
    let words: Vec<&str> = normalised.split(' ').filter(|w| !w.is_empty()).collect();
    let mut add = |kind: u8, parts: &[&str]| {
        counts[bucket(kind, parts)] += 1.0;
    };
    for word in &words {
        add(b'w', &[word]);
        let marked: Vec<char> = std::iter::once('<').chain(word.chars()).chain(std::iter::once('>')).collect();
        for n in CHAR_GRAMS {
            for gram in marked.windows(n) {
                let gram: String = gram.iter().collect();
                add(b'c', &[&gram]);
            }
        }
    }
    for pair in words.windows(2) {
        add(b'b', pair);
    }
    let norm = counts.iter().map(|c| c * c).sum::<f32>().sqrt();
    if norm > 0.0 {
        counts.iter_mut().for_each(|c| *c /= norm);
    }
    counts
}

/// FNV-1a over the kind and the parts (separated, so `ab`+`c` differs from `a`+`bc`).
fn bucket(kind: u8, parts: &[&str]) -> usize {
    const OFFSET: u64 = 0xcbf2_9ce4_8422_2325;
    const PRIME: u64 = 0x0000_0100_0000_01b3;
    let mut hash = OFFSET;
    let mut eat = |byte: u8| {
        hash ^= u64::from(byte);
        hash = hash.wrapping_mul(PRIME);
    };
    eat(kind);
    for part in parts {
        eat(0x1f);
        part.bytes().for_each(&mut eat);
    }
    // BUCKETS is a power of two, so the low bits are a fair remainder
    (hash % BUCKETS as u64) as usize
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_sentence_is_a_unit_vector_and_punctuation_does_not_count() {
        let a = features("Where are the toilets?");
        let b = features("where are the toilets");
        assert_eq!(a, b);
        let norm: f32 = a.iter().map(|x| x * x).sum::<f32>().sqrt();
        assert!((norm - 1.0).abs() < 1e-5);
        assert!(features("?!").iter().all(|&x| x == 0.0));
    }

    #[test]
    fn a_misspelling_keeps_most_of_a_word() {
        let cosine = |a: &[f32], b: &[f32]| a.iter().zip(b).map(|(x, y)| x * y).sum::<f32>();
        let right = features("toilet");
        let near = features("tolet");
        let other = features("ticket");
        assert!(cosine(&right, &near) > 0.25, "{}", cosine(&right, &near));
        assert!(cosine(&right, &near) > 2.0 * cosine(&right, &other));
    }
}
