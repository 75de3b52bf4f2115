//! Procedural and adversarial scenes, embedded test models and oracles for the realism
//! crates; used by tests, benches and xtask.
//!
//! Every generator is seeded (ChaCha8, reproducible across platforms and versions) and
//! returns a [`raster_core::Shot`]: a scene with its camera and image size.
//!
//! ```
//! let shot = realism_testkit::scenes::cornell_box(64, 48);
//! assert_eq!(shot.scene.face_count(), 16);
//! let suite = realism_testkit::scenes::suite(32, 32);
//! assert!(suite.iter().any(|c| c.name == "concave-face"));
//! ```

pub mod csg_oracle;
pub mod embedded;
pub mod meshes;
pub mod scenes;
pub mod stress;

pub use scenes::Case;

/// The shared vocabulary this crate's API speaks (scenes, cameras, views, visible sets),
/// re-exported so that depending on this crate alone is enough.
pub use raster_core;

/// The README's example, compiled and run as a doc test.
#[cfg(doctest)]
#[doc = include_str!("../README.md")]
pub struct ReadmeDoctests;
