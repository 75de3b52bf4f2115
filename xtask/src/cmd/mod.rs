//! The commands of `cargo xtask`, one file each (`render`, `verify`, `bench`, `stress`,
//! `methods`, the hidden `peak-rss`): their arguments, their steps and what they print and write; and what only
//! the commands share (the line check of `verify` and `stress`, the chart of `bench`).
//!
//! What these files may import: the method registry (`crate::registry`), the benchmark
//! curves (`crate::curves`), `crate::scenes`, one another, and the library crates; nothing
//! imports them but `main.rs`. This file only declares the modules: a file here names the
//! item's own file (`crate::cmd::lines::check`), never a re-export of this one.

pub mod bench;
pub mod chart;
pub mod lines;
pub mod methods;
pub mod peak_rss;
pub mod render;
pub mod stress;
pub mod verify;
