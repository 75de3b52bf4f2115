//! Image-space hidden-surface methods: the z-buffer (and its scanline form, one band of
//! rows at a time), the scanline algorithm and visible-surface ray casting.
//!
//! Each method is a plain struct implementing [`raster_core::HiddenSurface`]; all compute
//! the visible set of CONVENTIONS.md, in parallel with rayon and bitwise identical for any
//! number of threads.
//!
//! ```
//! use raster_core::HiddenSurface;
//! use visibility_image::{RayCast, ZBuffer};
//!
//! let shot = testkit::scenes::cornell_box(64, 64);
//! let view = shot.view()?;
//! let z = ZBuffer::default().render(&view);
//! let r = RayCast::default().render(&view);
//! let cmp = z.visible.compare(&r.visible, &view);
//! assert_eq!(cmp.mismatches, 0);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

pub mod obuffer;
pub mod raycast;
pub mod saved_background;
pub mod scanline;
pub mod scanline_zbuffer;
pub mod section;
pub mod warnock;
pub mod weiler_atherton;
pub mod zbuffer;

pub use obuffer::{OBuffer, OBufferCsg, OBufferLists, RayCastCsg};
pub use raycast::{RayCast, RayCastBrute};
pub use saved_background::SavedBackground;
pub use scanline::Scanline;
pub use scanline_zbuffer::ScanlineZBuffer;
pub use section::OBufferSection;
pub use warnock::Warnock;
pub use weiler_atherton::WeilerAtherton;
pub use zbuffer::{DepthStorage, ZBuffer};

/// The shared vocabulary this crate's API speaks (scenes, cameras, views, visible sets),
/// re-exported so that depending on this crate alone is enough.
pub use raster_core;

/// The README's example, compiled and run as a doc test.
#[cfg(doctest)]
#[doc = include_str!("../README.md")]
pub struct ReadmeDoctests;
