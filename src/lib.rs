#![doc = include_str!("../README.md")]
#![warn(missing_docs)]

#[doc(inline)]
pub use frta_alloc as alloc;
#[doc(inline)]
pub use frta_fuzzy as fuzzy;
#[doc(inline)]
pub use frta_sim as sim;
#[doc(inline)]
pub use frta_threshold as threshold;
#[doc(inline)]
pub use frta_token as token;
