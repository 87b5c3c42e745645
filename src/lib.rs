#![doc = include_str!("../README.md")]
#![warn(missing_docs)]

#[doc(inline)]
pub use frta_fuzzy as fuzzy;
