//! Visible-surface ray casting (Appel 1968): one ray per pixel centre, closest hit.
//!
//! [`RayCast`] traverses the view's CWBVH with the watertight f64 triangle test
//! ([`raster_core::bvh`]); [`RayCastBrute`] tests every triangle for every ray, the
//! reference. Cost: O(pixels log n) expected with the BVH (plus its O(n log n) build, done
//! once per view), O(pixels n) brute force. Rays are limited to depths in `[near, far]`
//! (the ray parameter is the view depth), which clips exactly. Ties: equal depth keeps the
//! smallest face id, so both variants give the same visible set bit for bit and the result
//! does not depend on thread count. Degenerate triangles (zero area along the ray) are never
//! hit.

use glam::DVec3;
use rayon::prelude::*;

use raster_core::{
    BACKGROUND, Buffer, HiddenSurface, Hit, Rendered, Report, View, VisibleSet, brute_closest_hit,
};

/// Ray casting through the BVH.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct RayCast;

/// Ray casting by testing every triangle (the seed's reference loop).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct RayCastBrute;

fn cast(
    view: &View<'_>,
    hit: impl Fn(DVec3, DVec3, f64, f64, Option<u32>) -> Option<Hit> + Sync,
) -> (VisibleSet, u64) {
    let (w, h) = (view.width(), view.height());
    let (near, far) = (view.camera().near(), view.camera().far());
    let mut ids = Buffer::new(w, h, BACKGROUND);
    let mut depth = Buffer::new(w, h, f32::INFINITY);
    let hits: u64 = ids
        .as_mut_slice()
        .par_chunks_mut(w as usize)
        .zip(depth.as_mut_slice().par_chunks_mut(w as usize))
        .enumerate()
        .map(|(y, (id_row, depth_row))| {
            let mut n = 0;
            // The previous pixel's triangle bounds the next ray's traversal; it changes the
            // work, never the result.
            let mut hint = None;
            for x in 0..w {
                let (o, d) = view.pixel_ray(x, y as u32);
                let found = hit(o, d, near, far, hint);
                if let Some(hh) = found {
                    id_row[x as usize] = hh.face;
                    depth_row[x as usize] = hh.t as f32;
                    n += 1;
                }
                hint = found.map(|h| h.triangle);
            }
            n
        })
        .sum();
    (VisibleSet::from_parts(ids, depth).expect("same size"), hits)
}

fn report(view: &View<'_>, hits: u64) -> Report {
    let mut r = Report::default();
    r.add("rays", u64::from(view.width()) * u64::from(view.height()));
    r.add("hits", hits);
    r
}

impl HiddenSurface for RayCast {
    fn name(&self) -> &'static str {
        "raycast"
    }

    fn render(&self, view: &View<'_>) -> Rendered {
        Self::render_with(view, view.bvh())
    }
}

impl RayCast {
    /// Casts the view's rays through a given BVH of the view (for example one built with
    /// another [`raster_core::BuildPreset`]): the result is the same for every BVH.
    #[must_use]
    pub fn render_with(view: &View<'_>, bvh: &raster_core::Bvh) -> Rendered {
        let (visible, hits) = cast(view, |o, d, tmin, tmax, hint| {
            bvh.closest_hit_with_hint(o, d, tmin, tmax, hint)
        });
        let mut report = report(view, hits);
        report.add("bvh_nodes", bvh.node_count() as u64);
        Rendered { visible, report }
    }
}

impl HiddenSurface for RayCastBrute {
    fn name(&self) -> &'static str {
        "raycast-brute"
    }

    fn render(&self, view: &View<'_>) -> Rendered {
        let (visible, hits) = cast(view, |o, d, tmin, tmax, _| {
            brute_closest_hit(view, o, d, tmin, tmax)
        });
        let mut report = report(view, hits);
        report.add(
            "triangle_tests",
            u64::from(view.width())
                * u64::from(view.height())
                * view.scene().triangles().len() as u64,
        );
        Rendered { visible, report }
    }
}
