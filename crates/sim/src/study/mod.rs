//! The studies beyond the paper's own experiment, as library calls: how the paper's verdict
//! rests on each reconstruction choice ([`sensitivity`]), and the random worlds the scaling
//! and sensitivity studies run on ([`worlds`]).
//!
//! The examples (`sensitivity`, `scale`) are command lines over these calls; a notebook, a
//! cluster job or another crate can call them the same way.

pub mod scaling;
pub mod sensitivity;
pub mod worlds;
