#![doc = include_str!("../README.md")]
#![warn(missing_docs)]
#![cfg_attr(docsrs, feature(doc_cfg))]

/// The project's documents, readable here as on docs.rs (the files are in `docs/`).
#[allow(
    rustdoc::broken_intra_doc_links,
    rustdoc::invalid_html_tags,
    rustdoc::bare_urls
)]
pub mod docs {
    #[doc = include_str!("../docs/reproduction.md")]
    pub mod reproduction {}
    #[doc = include_str!("../docs/scenario-format.md")]
    pub mod scenario_format {}
    #[doc = include_str!("../docs/benchmarks.md")]
    pub mod benchmarks {}
    #[doc = include_str!("../docs/design.md")]
    pub mod design {}
    #[doc = include_str!("../docs/cluster.md")]
    pub mod cluster {}
    #[doc = include_str!("../docs/sensitivity.md")]
    pub mod sensitivity {}
    #[doc = include_str!("../docs/robustness.md")]
    pub mod robustness {}
    #[doc = include_str!("../docs/viewer.md")]
    pub mod viewer {}
    #[doc = include_str!("../docs/python.md")]
    pub mod python {}
    #[doc = include_str!("../docs/learning.md")]
    pub mod learning {}
    #[doc = include_str!("../docs/comparison.md")]
    pub mod comparison {}
}

#[doc(inline)]
pub use frta_alloc as alloc;
#[doc(inline)]
pub use frta_fuzzy as fuzzy;
#[doc(inline)]
pub use frta_lab as lab;
#[doc(inline)]
pub use frta_sim as sim;
#[doc(inline)]
pub use frta_threshold as threshold;
#[doc(inline)]
pub use frta_token as token;
