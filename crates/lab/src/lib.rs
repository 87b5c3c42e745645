#![doc = include_str!("../README.md")]
#![cfg_attr(docsrs, feature(doc_cfg))]
#![warn(missing_docs)]

pub mod chart;
pub mod firebird;
#[cfg(feature = "mcap")]
#[cfg_attr(docsrs, doc(cfg(feature = "mcap")))]
pub mod mcap_export;
pub mod paper;
pub mod study;
pub mod trace;
pub mod viewer;
