//! Per-run random streams derived from one master seed.
//!
//! Every run draws from four independent ChaCha8 streams, one per purpose, so that adding a
//! draw in one (say, a different allocator) never shifts the others. A stream's seed is
//! `splitmix64` applied to the master seed, the run index and the purpose, so a run's result
//! depends only on `(master seed, run index)`, never on thread count or scheduling.

use rand_chacha::ChaCha8Rng;
use rand_chacha::rand_core::SeedableRng;

/// What a stream is used for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[repr(u64)]
pub enum Stream {
    /// The choice of the next token holder (and base-station re-issues).
    Token = 1,
    /// The allocators' shuffles and accept draws.
    Allocation = 2,
    /// Idle robots' wander headings.
    Wander = 3,
    /// Robot failures (Eq. 8).
    Failure = 4,
}

/// The splitmix64 finaliser: a bijective 64-bit mix.
#[must_use]
pub fn splitmix64(mut z: u64) -> u64 {
    z = z.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// The seed of run `run` of an experiment with master seed `master`.
#[must_use]
pub fn run_seed(master: u64, run: u64) -> u64 {
    splitmix64(master ^ splitmix64(run.wrapping_add(0x5EED)))
}

/// The generator of `stream` for a run seeded with `run_seed`.
#[must_use]
pub fn stream(run_seed: u64, stream: Stream) -> ChaCha8Rng {
    ChaCha8Rng::seed_from_u64(splitmix64(run_seed ^ splitmix64(stream as u64)))
}
