//! The run-time-against-error curves of `cargo xtask bench`, one file per family of methods,
//! each curve a function of [`vocab::Ctx`] that measures its points (its knob settings, its
//! reference, each point timed with one warm-up and the median of repeats).
//!
//! What these files may import: [`vocab`] (the curve vocabulary, a leaf), `crate::scenes`
//! (finding scene files) and the library crates; never the commands (`crate::cmd`), nor the
//! method registry (`crate::registry`), which registers these curves per method and so
//! depends on them. A curve that measures any method takes it as a `&dyn HiddenSurface`.
//! This file only declares the modules: a file here names the item's own file
//! (`crate::curves::vocab::Curve`), never a re-export of this one.

pub mod image_space;
pub mod list;
pub mod memory;
pub mod object;
pub mod radiosity;
pub mod raytrace;
pub mod shading;
pub mod speed;
pub mod vocab;
