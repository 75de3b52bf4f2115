//! Whitted ray tracing (1980): shadows, reflection, refraction and adaptive depth control,
//! on raster-core's watertight ray queries (the view's BVH, spawned-ray origins out of each
//! hit point's error bounds) and shading-local's illumination model.
//!
//! - [`tracer`]: [`Tracer`] (`I = I_local + k_r I_R + k_t I_T`, the MTL mapping, termination,
//!   supersampling) and [`RayCounts`];
//! - [`optics`]: reflection, Snell's law, Fresnel reflectance;
//! - [`sample`]: stratified sample positions seeded per pixel;
//! - [`PrimaryRays`]: the depth-0 visible set as a hidden-surface method (`raytrace` in the
//!   registry), so `verify` checks the tracer's eye rays against ray casting.
//!
//! ```
//! let shot = testkit::scenes::cornell_mirror_glass(32, 32);
//! let view = shot.view()?;
//! let tracer = raytrace::Tracer::new(&shot.scene, raytrace::TraceOptions::default())?;
//! let traced = tracer.render(&view);
//! assert!(traced.counts.reflection > 0 && traced.counts.refraction > 0);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

pub mod optics;
pub mod sample;
pub mod tracer;

pub use tracer::{
    MAX_DEPTH, MAX_SPP, Needs, RayCounts, TraceError, TraceOptions, Traced, Tracer, primary_hit,
};

/// The shared vocabulary this crate's API speaks (scenes, cameras, views, visible sets),
/// re-exported so that depending on this crate alone is enough.
pub use raster_core;

use raster_core::{Buffer, HiddenSurface, Rendered, Report, View, VisibleSet};
use rayon::prelude::*;

/// The ray tracer's eye rays as a hidden-surface method: the face of each pixel centre's
/// primary hit ([`primary_hit`], the rays [`Tracer`] traces at depth 0 with one sample),
/// with its triangle and barycentrics.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct PrimaryRays;

impl HiddenSurface for PrimaryRays {
    fn name(&self) -> &'static str {
        "raytrace"
    }

    fn render(&self, view: &View<'_>) -> Rendered {
        let (w, h) = (view.width(), view.height());
        let bvh = view.bvh();
        let hits: Vec<Option<raster_core::Hit>> = (0..w * h)
            .into_par_iter()
            .map(|i| {
                let (x, y) = (i % w, i / w);
                primary_hit(view, bvh, f64::from(x) + 0.5, f64::from(y) + 0.5)
            })
            .collect();
        let ids = hits
            .iter()
            .map(|h| h.map_or(raster_core::BACKGROUND, |h| h.face))
            .collect();
        let depth = hits
            .iter()
            .map(|h| h.map_or(f32::INFINITY, |h| raster_core::bands::clamp_depth(h.t)))
            .collect();
        let tris = hits
            .iter()
            .map(|h| h.map_or(raster_core::visible::NO_TRIANGLE, |h| h.triangle))
            .collect();
        let n = hits.iter().filter(|h| h.is_some()).count() as u64;
        let visible = VisibleSet::from_parts(
            Buffer::from_vec(w, h, ids).expect("size"),
            Buffer::from_vec(w, h, depth).expect("size"),
        )
        .and_then(|v| v.with_triangles(Buffer::from_vec(w, h, tris).expect("size")))
        .expect("same size");
        let mut report = Report::default();
        report.add("primary_rays", u64::from(w) * u64::from(h));
        report.add("hits", n);
        Rendered { visible, report }
    }
}

/// The README's example, compiled and run as a doc test.
#[cfg(doctest)]
#[doc = include_str!("../README.md")]
pub struct ReadmeDoctests;
