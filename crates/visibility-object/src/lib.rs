//! Object-space visibility, for exact vector line drawings (CAD views, plotter art, technical
//! illustration) and the one surface method the seed's visibility tests make exact:
//!
//! - [`facing`]: the plane test and the angle test, and [`ConvexBackface`], a hidden-surface
//!   method exact for one closed convex object;
//! - [`Roberts`] (1963): every edge against every convex volume, hidden intervals computed
//!   exactly, with a bounding-volume prefilter;
//! - [`Appel`] (1967): quantitative invisibility propagated along the edges of general
//!   polyhedral scenes, with the lines where faces interpenetrate.
//!
//! The line methods are [`raster_core::HiddenLine`]s: their output is
//! [`raster_core::VisibleLines`], pieces of every drawn line in pixel coordinates with their
//! edge and faces, visible or hidden (`cargo xtask render --lines roberts|appel -o F.svg`).
//! This crate never depends on the other two visibility crates, so that agreement between
//! them means something (ARCHITECTURE.md).

pub mod appel;
pub mod facing;
pub mod lines;
pub mod roberts;

pub use appel::Appel;
pub use facing::{
    ConvexBackface, Facing, angle_test, plane_test, view_direction_facing, view_direction_test,
};
pub use roberts::Roberts;

/// The shared vocabulary this crate's API speaks (scenes, cameras, views, visible sets),
/// re-exported so that depending on this crate alone is enough.
pub use raster_core;

/// The README's example, compiled and run as a doc test.
#[cfg(doctest)]
#[doc = include_str!("../README.md")]
pub struct ReadmeDoctests;
