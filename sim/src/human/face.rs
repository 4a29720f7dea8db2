//! Face identities: a seeded 128-d unit vector per person, and the cosine that compares them.
//!
//! An identity stands for what a face-recognition network would return for a perfect picture
//! of the person's face. The camera adds noise to it; a skill compares what it sees with a
//! face database by cosine similarity.

use crate::rng::{SimRng, Stream};
use crate::state::{FaceIdentity, FACE_DIM};
use std::sync::Arc;

/// The identity of the face seeded by `face_seed`: gaussian components, normalised.
///
/// Gaussian components make the direction uniform on the sphere, so two seeds give nearly
/// orthogonal faces (cosine about ±1/√128). The draws and the sum are in f64 and rounded to
/// f32 once at the end, so the result does not depend on how a machine rounds f32 sums.
pub fn face_identity(face_seed: u64) -> FaceIdentity {
    let mut rng = SimRng::new(face_seed, Stream::Face, 0);
    let mut raw = [0f64; FACE_DIM];
    for x in raw.iter_mut() {
        *x = rng.gaussian();
    }
    let norm = raw.iter().map(|x| x * x).sum::<f64>().sqrt();
    // A 128-d gaussian vector of zero length has probability zero; guard anyway so the
    // function is total: fall back to the first axis.
    let mut unit = [0f32; FACE_DIM];
    if norm > 0.0 {
        for (u, x) in unit.iter_mut().zip(raw.iter()) {
            *u = (x / norm) as f32;
        }
    } else {
        unit[0] = 1.0;
    }
    Arc::new(unit)
}

/// Cosine similarity of two vectors: 1 = same direction, 0 = orthogonal.
///
/// Accumulates in f64 so that comparing two 128-d f32 vectors loses nothing visible. Returns
/// 0 when either vector is zero, and compares only the common prefix if the lengths differ.
pub fn cosine(a: &[f32], b: &[f32]) -> f32 {
    let mut dot = 0f64;
    let mut aa = 0f64;
    let mut bb = 0f64;
    for (&x, &y) in a.iter().zip(b.iter()) {
        let (x, y) = (f64::from(x), f64::from(y));
        dot += x * y;
        aa += x * x;
        bb += y * y;
    }
    if aa <= 0.0 || bb <= 0.0 {
        return 0.0;
    }
    (dot / (aa.sqrt() * bb.sqrt())) as f32
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn identities_are_unit_and_replay() {
        for seed in [0, 1, 42, u64::MAX] {
            let a = face_identity(seed);
            let b = face_identity(seed);
            assert_eq!(a, b);
            let norm = a.iter().map(|x| f64::from(*x).powi(2)).sum::<f64>().sqrt();
            assert!((norm - 1.0).abs() < 1e-6, "norm {norm}");
            assert!((cosine(&a[..], &b[..]) - 1.0).abs() < 1e-6);
        }
    }

    #[test]
    fn distinct_seeds_are_nearly_orthogonal() {
        let faces: Vec<FaceIdentity> = (0..60).map(face_identity).collect();
        let mut sum = 0.0;
        let mut count = 0;
        for (i, a) in faces.iter().enumerate() {
            for b in &faces[i + 1..] {
                let c = cosine(&a[..], &b[..]);
                // 1/√128 ≈ 0.088 is one standard deviation; 1770 pairs stay well inside 0.45.
                assert!(c.abs() < 0.45, "cosine {c}");
                sum += f64::from(c.abs());
                count += 1;
            }
        }
        let mean = sum / f64::from(count);
        // The mean |cosine| of random unit vectors in 128-d is √(2/π)/√128 ≈ 0.07.
        assert!(mean < 0.1, "mean |cosine| {mean}");
    }

    #[test]
    fn identity_is_pinned() {
        // A change of generator, stream or normalisation would give every person a new face
        // and invalidate stored face databases: pin the first components of one seed.
        let f = face_identity(1);
        let bits: Vec<u32> = f[..4].iter().map(|x| x.to_bits()).collect();
        assert_eq!(bits, PINNED, "now {:?}", &f[..4]);
    }

    /// The first components of `face_identity(1)`, as f32 bits.
    const PINNED: [u32; 4] = [3_181_439_173, 3_174_890_056, 3_167_574_991, 3_184_904_591];

    #[test]
    fn cosine_edges() {
        assert_eq!(cosine(&[0.0, 0.0], &[1.0, 0.0]), 0.0);
        assert!((cosine(&[1.0, 0.0], &[0.0, 2.0])).abs() < 1e-7);
        assert!((cosine(&[1.0, 1.0], &[-2.0, -2.0]) + 1.0).abs() < 1e-6);
    }
}
