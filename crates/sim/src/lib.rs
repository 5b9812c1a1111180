//! Rapier multibody simulation of the Go2 (reduced coordinates), knows nothing of rewards.
#![warn(missing_docs)]
