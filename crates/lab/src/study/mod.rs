//! The studies beyond the paper's own experiment, as library calls: how the paper's verdict
//! rests on each reconstruction choice ([`sensitivity`]), how the run time grows with the
//! team and the tasks ([`scaling`]), the random worlds they run on ([`worlds`]), and
//! experiments and studies split into shards for a cluster ([`shards`], [`rows`]).
//!
//! The examples (`sensitivity`, `scale`, `merge`, the `--shard` of every experiment) are
//! command lines over these calls; a notebook, a cluster job or another crate can call them the
//! same way.

pub mod comparison;
pub mod optimum;
pub mod robustness;
pub mod rows;
pub mod scaling;
pub mod sensitivity;
pub mod shards;
pub mod worlds;
