//! List-priority (painter's) visibility: depth sort (Newell, Newell and Sancha 1972), BSP
//! trees (Fuchs, Kedem and Naylor 1980), octrees, Schumacker's clusters (1969), painted
//! back-to-front or front-to-back with a mask buffer.
//!
//! The methods arrive in later issues; each will be a plain struct implementing
//! `raster_core::HiddenSurface` with a declared domain (for example "no intersecting faces"),
//! registered in `cargo xtask verify`, `bench` and `stress`. This crate never depends on the
//! other two visibility crates (ARCHITECTURE.md).
