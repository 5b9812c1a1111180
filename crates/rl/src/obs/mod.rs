//! Observations: declared layout, settings, and the builder.

pub mod build;
pub mod cfg;
pub mod goal;
pub mod layout;

pub use cfg::ObsCfg;
pub use layout::{ObsLayout, Segment};
