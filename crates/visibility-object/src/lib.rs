//! Object-space visibility: Roberts' edge-volume method (1963), Appel's quantitative
//! invisibility (1967) for hidden lines, and the convex back-face method.
//!
//! The methods arrive in later issues; each will be a plain struct implementing
//! `raster_core::HiddenSurface` (or `HiddenLine`), registered in `cargo xtask verify`,
//! `bench` and `stress`. This crate never depends on the other two visibility crates, so
//! that agreement between them means something (ARCHITECTURE.md).
