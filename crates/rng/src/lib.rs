#![doc = include_str!("../README.md")]
#![cfg_attr(docsrs, feature(doc_cfg))]
#![no_std]

use rand_core::Rng;

/// The splitmix64 finaliser: a bijective mix of a `u64` (Steele, Lea and Flood 2014).
///
/// Used to derive independent seeds (a run's streams from a master seed) and counter-based
/// draws (a value keyed by visit and task).
///
/// ```
/// assert_eq!(frta_rng::splitmix64(0), 0xE220_A839_7B1D_CDAF);
/// ```
#[inline]
#[must_use]
pub const fn splitmix64(mut z: u64) -> u64 {
    z = z.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// A number in `[0, 1)` from the top 53 bits of `bits`: every value is a multiple of 2^-53.
///
/// ```
/// assert_eq!(frta_rng::unit_from_bits(0), 0.0);
/// assert!(frta_rng::unit_from_bits(u64::MAX) < 1.0);
/// ```
#[inline]
#[must_use]
pub fn unit_from_bits(bits: u64) -> f64 {
    (bits >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
}

/// A uniform draw in `[0, 1)` from one `u64` of `rng` ([`unit_from_bits`]).
///
/// ```
/// use rand_chacha::{ChaCha8Rng, rand_core::SeedableRng};
/// let mut rng = ChaCha8Rng::seed_from_u64(1);
/// assert!((0.0..1.0).contains(&frta_rng::uniform01(&mut rng)));
/// ```
#[inline]
pub fn uniform01<R: Rng + ?Sized>(rng: &mut R) -> f64 {
    unit_from_bits(rng.next_u64())
}

/// An index in `0..n` from `bits` by the multiply-high method (`n = 0` gives 0).
///
/// ```
/// assert_eq!(frta_rng::index_from_bits(u64::MAX, 360), 359);
/// assert_eq!(frta_rng::index_from_bits(0, 360), 0);
/// ```
#[inline]
#[must_use]
pub fn index_from_bits(bits: u64, n: u64) -> u64 {
    ((u128::from(bits) * u128::from(n)) >> 64) as u64
}

/// A uniform index in `0..len` from one `u64` of `rng` ([`index_from_bits`]); 0 when `len` is
/// 0.
///
/// ```
/// use rand_chacha::{ChaCha8Rng, rand_core::SeedableRng};
/// let mut rng = ChaCha8Rng::seed_from_u64(1);
/// assert!(frta_rng::uniform_index(10, &mut rng) < 10);
/// ```
#[inline]
pub fn uniform_index<R: Rng + ?Sized>(len: usize, rng: &mut R) -> usize {
    index_from_bits(rng.next_u64(), len as u64) as usize
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn index_covers_the_range_evenly() {
        let mut counts = [0u32; 7];
        for k in 0..7000u64 {
            counts[index_from_bits(splitmix64(k), 7) as usize] += 1;
        }
        assert!(
            counts.iter().all(|&c| (850..1150).contains(&c)),
            "{counts:?}"
        );
    }

    #[test]
    fn unit_is_below_one_and_exact() {
        assert_eq!(unit_from_bits(1 << 11), 1.0 / (1u64 << 53) as f64);
        assert!(unit_from_bits(u64::MAX) < 1.0);
    }

    #[test]
    fn splitmix_is_a_bijection_on_a_sample() {
        let mut seen: [u64; 256] = [0; 256];
        for (k, s) in seen.iter_mut().enumerate() {
            *s = splitmix64(k as u64);
        }
        seen.sort_unstable();
        assert!(seen.windows(2).all(|w| w[0] != w[1]));
    }
}
