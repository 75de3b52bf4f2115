//! The method registry: every hidden-surface method ([`method::Method`], with its knob
//! variants, its benchmark curves and its cost limit) and every hidden-line method
//! ([`line_method::LineMethod`]), the one place a method is listed.
//!
//! What these files may import: the library crates and the benchmark curves
//! (`crate::curves`, which the registry assigns to the methods); never the commands
//! (`crate::cmd`). This file only declares the modules: callers name the item's own file
//! (`crate::registry::method::Method`), never a re-export of this one.

pub mod line_method;
pub mod method;
