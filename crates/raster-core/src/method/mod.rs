//! What a method is and how it is checked: the [`HiddenSurface`] contract with its domains
//! and requirements, the [`VisibleSet`] and its tie-aware comparison, the hidden-line
//! contract and the line check, and the band driver that rasterizing methods share.
//!
//! May import: every layer below ([`crate::numeric`], [`crate::geom`], [`crate::raster`],
//! [`crate::ray`], [`crate::scene`], [`crate::view`]). `visible` imports nothing of the
//! layer, `contract` and `bands` import `visible`, `lines` imports `contract` and
//! `visible`; files import one another directly, never through these re-exports.

pub(crate) mod bands;
pub(crate) mod contract;
pub(crate) mod lines;
pub(crate) mod visible;

pub use bands::{
    BAND, BandOut, Bins, Streamed, clamp_depth, render_bands, render_bands_of, render_face_bands,
    render_face_bands_of, stream_bands,
};
pub use contract::{Domain, DomainError, HiddenSurface, Rendered, Report, Requirement};
pub use lines::{
    EdgeSelection, HiddenLine, LINE_CHECK_MAX_PIXELS, LineCheck, LineKind, LineSegment,
    MIN_FACE_PX, RenderedLines, VisibleLines, check_lines, line_check_size, median_face_px,
};
pub use visible::{
    Comparison, DEPTH_TOLERANCE, EDGE_TOLERANCE_PX, NO_TRIANGLE, TieKind, VisibleSet,
    classify_difference, clip_tie, depth_tie, edge_distance, edge_tie, face_depth,
};
