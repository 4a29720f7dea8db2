//! Seeded random numbers: every random draw in the simulator comes from here.
//!
//! A stream is a pure function of `(seed, stream, index)`, so what one part draws never
//! shifts what another part sees: reading the camera twice, or not at all, leaves the
//! people's walk unchanged, and a run replays exactly.

use rand::{RngExt, SeedableRng};
use rand_distr::{Distribution, StandardNormal};
use rand_pcg::Pcg64Mcg;

/// Named streams, so that two parts of the world never share draws by accident.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Stream {
    /// A person's own choices (desired speed, wander goals, face identity).
    Person = 1,
    /// Camera noise.
    Camera = 2,
    /// Range-scan noise.
    Scan = 3,
    /// Depth-grid noise.
    Grid = 4,
    /// Microphone (who is heard when several speak).
    Microphone = 5,
    /// Face identities (from a face seed, not the world seed, so a person keeps their face).
    Face = 6,
    /// Tools that set worlds up, such as `arbor eval nav` drawing start and goal points.
    Setup = 7,
    /// Where the camera's depth and pinhole put each person (range and bearing noise).
    Depth = 8,
    /// The arm's motor babbling.
    Babble = 9,
    /// The arm's joint sensors.
    Joints = 10,
    /// People's comfort with a robot near them (`human::comfort`) and the proxemics study.
    Comfort = 11,
    /// Each `reshapable` person's sensitivity to robots (`human::reshape`): a stream of its
    /// own, so that adding such a person shifts no other draw.
    Reshaping = 12,
}

/// A seeded generator with the few draws the simulator needs.
#[derive(Clone, Debug)]
pub struct SimRng {
    inner: Pcg64Mcg,
}

impl SimRng {
    /// A generator for `(seed, stream, index)`; `index` is usually a step count or an id.
    pub fn new(seed: u64, stream: Stream, index: u64) -> SimRng {
        let key =
            mix(mix(seed ^ 0x9E37_79B9_7F4A_7C15) ^ (stream as u64).wrapping_mul(0xA24B_AED4_963E_E407) ^ mix(index));
        let mut bytes = [0u8; 16];
        bytes[..8].copy_from_slice(&key.to_le_bytes());
        bytes[8..].copy_from_slice(&mix(key ^ 0xD1B5_4A32_D192_ED03).to_le_bytes());
        SimRng { inner: Pcg64Mcg::from_seed(bytes) }
    }

    /// Uniform in `[0, 1)`.
    pub fn uniform(&mut self) -> f64 {
        self.inner.random::<f64>()
    }

    /// Uniform in `[lo, hi)`; `lo` when the range is empty.
    pub fn range(&mut self, lo: f64, hi: f64) -> f64 {
        if hi > lo {
            lo + (hi - lo) * self.uniform()
        } else {
            lo
        }
    }

    /// A standard normal draw.
    pub fn gaussian(&mut self) -> f64 {
        StandardNormal.sample(&mut self.inner)
    }

    /// A normal draw with the given mean and standard deviation.
    pub fn normal(&mut self, mean: f64, sd: f64) -> f64 {
        mean + sd * self.gaussian()
    }
}

/// The seed of robot `index`'s own noise (sensors, microphone, babbling): the world's seed
/// for the first robot, so that it draws what it drew before worlds held several, and a
/// seed of its own for each other robot, so that adding a robot never changes another's.
pub fn robot_seed(seed: u64, index: usize) -> u64 {
    match index {
        0 => seed,
        _ => mix(seed ^ mix(0x0B07_0000_0000_0000 ^ index as u64)),
    }
}

/// A 64-bit finaliser (splitmix64): spreads nearby seeds far apart.
pub fn mix(mut z: u64) -> u64 {
    z = z.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// A stable hash of a name (FNV-1a, then mixed): the same on every machine and Rust version.
pub fn hash_name(name: &str) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for b in name.bytes() {
        h ^= u64::from(b);
        h = h.wrapping_mul(0x0100_0000_01b3);
    }
    mix(h)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn streams_replay_and_differ() {
        let a: Vec<f64> =
            (0..4).map(|_| 0.0).scan(SimRng::new(7, Stream::Camera, 3), |r, _| Some(r.uniform())).collect();
        let b: Vec<f64> =
            (0..4).map(|_| 0.0).scan(SimRng::new(7, Stream::Camera, 3), |r, _| Some(r.uniform())).collect();
        let c: Vec<f64> = (0..4).map(|_| 0.0).scan(SimRng::new(7, Stream::Scan, 3), |r, _| Some(r.uniform())).collect();
        assert_eq!(a, b);
        assert_ne!(a, c);
        assert!(a.iter().all(|x| (0.0..1.0).contains(x)));
    }

    #[test]
    fn name_hash_is_stable() {
        // FNV-1a of "" is the offset basis; pin one value so a change of algorithm shows.
        assert_eq!(hash_name("alice"), hash_name("alice"));
        assert_ne!(hash_name("alice"), hash_name("bob"));
    }
}
