//! The stair-climbing decision process on top of `stairdog-sim` and `stairdog-terrain`.
#![warn(missing_docs)]
