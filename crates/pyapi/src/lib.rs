//! Thin pyo3 skin over `stairdog-rl`.
