//! The probabilistic accept draw.

use rand_core::Rng;

/// A uniform draw in `[0, 1)` from the top 53 bits of one `u64` (defined once, in
/// `frta-rng`): every value is a multiple of 2^-53, the same on every platform for the same
/// generator state.
///
/// ```
/// use rand_chacha::{ChaCha8Rng, rand_core::SeedableRng};
/// let mut rng = ChaCha8Rng::seed_from_u64(1);
/// let u = frta_threshold::uniform01(&mut rng);
/// assert!((0.0..1.0).contains(&u));
/// ```
pub use frta_rng::uniform01;

/// Accepts with probability `tendency`: draws one `u ∈ [0, 1)` from `rng` and returns
/// `u < tendency`.
///
/// Exactly one `u64` is consumed per call, whatever the tendency, so the stream of draws does
/// not depend on the values involved. A tendency of 1 or more always accepts, 0 or less (or
/// NaN) never does.
///
/// ```
/// use rand_chacha::{ChaCha8Rng, rand_core::SeedableRng};
/// let mut rng = ChaCha8Rng::seed_from_u64(42);
/// let accepted = (0..10_000).filter(|_| frta_threshold::accept(0.3, &mut rng)).count();
/// assert!((2_800..3_200).contains(&accepted));
/// ```
#[inline]
pub fn accept<R: Rng + ?Sized>(tendency: f64, rng: &mut R) -> bool {
    uniform01(rng) < tendency
}
