//! Visible-surface ray casting (Appel 1968): one ray per pixel centre, closest hit.
//!
//! [`RayCast`] traverses the view's BVH2 (in bundles of pixel rays) with the watertight f64 triangle test
//! ([`raster_core::bvh`]); [`RayCastBrute`] tests every triangle for every ray, the
//! reference. Cost: O(pixels log n) expected with the BVH (plus its O(n log n) build, done
//! once per view), O(pixels n) brute force. Rays are limited to depths in `[near, far]`
//! (the ray parameter is the view depth), which clips exactly. Ties: equal depth keeps the
//! smallest face id, so both variants give the same visible set bit for bit and the result
//! does not depend on thread count. Degenerate triangles (zero area along the ray) are never
//! hit.

use glam::DVec3;
use rayon::prelude::*;

use raster_core::visible::NO_TRIANGLE;
use raster_core::{
    BACKGROUND, Buffer, Bvh, HiddenSurface, Hit, LeafList, RayGroup, Rendered, Report,
    TraversalStats, View, VisibleSet,
};

/// Ray casting through the BVH.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct RayCast;

/// Ray casting by testing every triangle (the seed's reference loop).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct RayCastBrute;

/// Side of the square pixel blocks that [`RayCast`] traverses the BVH for, together.
pub const TILE: u32 = 16;

/// Where a band of rows writes its hits: pixel `(x, y)` of the image, `y` inside the band.
struct Band<'a> {
    y0: u32,
    width: u32,
    ids: &'a mut [u32],
    depth: &'a mut [f32],
    triangles: &'a mut [u32],
    hits: u64,
}

impl Band<'_> {
    #[inline]
    fn put(&mut self, x: u32, y: u32, hit: Option<Hit>) {
        if let Some(h) = hit {
            let p = ((y - self.y0) * self.width + x) as usize;
            self.ids[p] = h.face;
            self.depth[p] = raster_core::bands::clamp_depth(h.t);
            self.triangles[p] = h.triangle;
            self.hits += 1;
        }
    }
}

/// Runs `cast(band, y0, y1)` on bands of `rows` image rows in parallel (each band writes
/// only its own pixels, so the result does not depend on the thread count); returns the
/// visible set, the number of hits and the sum of what `cast` returned.
fn cast_bands(
    view: &View<'_>,
    rows: u32,
    cast: impl Fn(&mut Band<'_>, u32, u32) -> TraversalStats + Sync,
) -> (VisibleSet, u64, TraversalStats) {
    let (w, h) = (view.width(), view.height());
    // Zeroed (lazily mapped) buffers, each band filled with the background in parallel
    // before its rays are cast (three serial full-size fills cost more than they should).
    let n_px = w as usize * h as usize;
    let mut ids = Buffer::from_vec(w, h, vec![0u32; n_px]).expect("size");
    let mut depth = Buffer::from_vec(w, h, vec![0f32; n_px]).expect("size");
    let mut triangles = Buffer::from_vec(w, h, vec![0u32; n_px]).expect("size");
    let band = (rows * w) as usize;
    let (hits, extra) = ids
        .as_mut_slice()
        .par_chunks_mut(band)
        .zip(depth.as_mut_slice().par_chunks_mut(band))
        .zip(triangles.as_mut_slice().par_chunks_mut(band))
        .enumerate()
        .map(|(b, ((ids, depth), triangles))| {
            ids.fill(BACKGROUND);
            depth.fill(f32::INFINITY);
            triangles.fill(NO_TRIANGLE);
            let y0 = b as u32 * rows;
            let y1 = (y0 + rows).min(h) - 1;
            let mut band = Band {
                y0,
                width: w,
                ids,
                depth,
                triangles,
                hits: 0,
            };
            let extra = cast(&mut band, y0, y1);
            (band.hits, extra)
        })
        .reduce(
            || (0, TraversalStats::default()),
            |mut a, b| {
                a.0 += b.0;
                a.1 += b.1;
                a
            },
        );
    (
        VisibleSet::from_parts(ids, depth)
            .and_then(|v| v.with_triangles(triangles))
            .expect("same size"),
        hits,
        extra,
    )
}

fn cast_per_pixel(
    view: &View<'_>,
    hit: impl Fn(DVec3, DVec3, f64, f64) -> Option<Hit> + Sync,
) -> (VisibleSet, u64) {
    let (near, far) = (view.camera().near(), view.camera().far());
    let (visible, hits, _) = cast_bands(view, 1, |band, y, _| {
        for x in 0..view.width() {
            let (o, d) = view.pixel_ray(x, y);
            band.put(x, y, hit(o, d, near, far));
        }
        TraversalStats::default()
    });
    (visible, hits)
}

/// Casts the pixel rays in bundles: one BVH traversal per [`TILE`] x [`TILE`] block with
/// its frustum, then the block's leaf list narrowed for each 8 x 8 and 4 x 4 sub-block, so
/// each ray tests only the leaves its own small frustum can reach.
fn cast_tiles(view: &View<'_>, bvh: &Bvh) -> (VisibleSet, u64, TraversalStats) {
    let w = view.width();
    let primary = Some(bvh.primary_bounds(view.camera().is_perspective()));
    let (near, far) = (view.camera().near(), view.camera().far());
    cast_bands(view, TILE, |band, y0, y1| {
        let mut stats = TraversalStats::default();
        let [mut big, mut mid, mut small] = [LeafList::new(), LeafList::new(), LeafList::new()];
        let mut rays = Vec::with_capacity(16);
        let mut out = vec![None; 16];
        for x0 in (0..w).step_by(TILE as usize) {
            let x1 = (x0 + TILE).min(w) - 1;
            bvh.leaves_in(&view.tile_frustum(x0, y0, x1, y1), near, far, &mut big);
            if big.is_empty() {
                continue;
            }
            for my in (y0..=y1).step_by(8) {
                for mx in (x0..=x1).step_by(8) {
                    let (mex, mey) = ((mx + 7).min(x1), (my + 7).min(y1));
                    big.filter(&view.tile_frustum(mx, my, mex, mey), &mut mid);
                    if mid.is_empty() {
                        continue;
                    }
                    for sy in (my..=mey).step_by(4) {
                        for sx in (mx..=mex).step_by(4) {
                            let (sex, sey) = ((sx + 3).min(mex), (sy + 3).min(mey));
                            mid.filter(&view.tile_frustum(sx, sy, sex, sey), &mut small);
                            if small.is_empty() {
                                continue;
                            }
                            rays.clear();
                            for y in sy..=sey {
                                for x in sx..=sex {
                                    rays.push(view.pixel_ray(x, y));
                                }
                            }
                            let cols = (sex - sx + 1) as usize;
                            stats += bvh
                                .closest_hits_in(&small, &rays, cols, near, far, primary, &mut out);
                            for (i, &hit) in out[..rays.len()].iter().enumerate() {
                                let (x, y) = (sx + (i % cols) as u32, sy + (i / cols) as u32);
                                band.put(x, y, hit);
                            }
                        }
                    }
                }
            }
        }
        stats
    })
}

/// Casts the pixel rays of dense views (see [`RayCast::render_with`]) in 8 x 8 bundles of
/// four 4 x 4 groups, traversed near to far with occlusion ([`Bvh::closest_hits_ordered`]).
fn cast_ordered(view: &View<'_>, bvh: &Bvh) -> (VisibleSet, u64, TraversalStats) {
    const B: u32 = 8;
    const G: u32 = 4;
    let w = view.width();
    let primary = bvh.primary_bounds(view.camera().is_perspective());
    let (near, far) = (view.camera().near(), view.camera().far());
    cast_bands(view, B, |band, y0, y1| {
        let mut stats = TraversalStats::default();
        let mut rays = Vec::with_capacity((B * B) as usize);
        let mut pixels = Vec::with_capacity((B * B) as usize);
        let mut groups = Vec::with_capacity(4);
        let mut out = vec![None; (B * B) as usize];
        for x0 in (0..w).step_by(B as usize) {
            let x1 = (x0 + B).min(w) - 1;
            rays.clear();
            pixels.clear();
            groups.clear();
            for gy in (y0..=y1).step_by(G as usize) {
                for gx in (x0..=x1).step_by(G as usize) {
                    let (ex, ey) = ((gx + G - 1).min(x1), (gy + G - 1).min(y1));
                    let start = rays.len();
                    for y in gy..=ey {
                        for x in gx..=ex {
                            rays.push(view.pixel_ray(x, y));
                            pixels.push((x, y));
                        }
                    }
                    groups.push(RayGroup {
                        frustum: view.tile_frustum(gx, gy, ex, ey),
                        rays: start..rays.len(),
                        cols: (ex - gx + 1) as usize,
                    });
                }
            }
            stats += bvh.closest_hits_ordered(
                &groups,
                &rays,
                near,
                far,
                &mut out[..rays.len()],
                Some(primary),
            );
            for (&(x, y), &hit) in pixels.iter().zip(&out) {
                band.put(x, y, hit);
            }
        }
        stats
    })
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
    /// another [`raster_core::BuildPreset`]): the result is the same for every BVH. Views
    /// with more than 0.1 triangle per pixel are cast in near-to-far bundles with occlusion,
    /// others with per-block leaf lists. Inside a leaf, each triangle's projected rectangle
    /// ([`raster_core::PrimaryBounds`]) picks the rays of a 4 x 4 group it can reach before
    /// any full test. Counters ([`TraversalStats`]): `nodes` visited, `nodes_outside` and
    /// `nodes_occluded` skipped by the frusta and by the hits so far, `leaves`, `rect_tests`
    /// and `triangle_tests`.
    #[must_use]
    pub fn render_with(view: &View<'_>, bvh: &Bvh) -> Rendered {
        // Bundles traversed near to far with occlusion win where triangles are dense on the
        // screen; collected leaf lists win on sparse views (measured on the bunny and dragon).
        let dense = view.scene().triangles().len() as f64
            > 0.1 * f64::from(view.width()) * f64::from(view.height());
        let (visible, hits, stats) = if dense {
            cast_ordered(view, bvh)
        } else {
            cast_tiles(view, bvh)
        };
        let mut report = report(view, hits);
        report.add("bvh_nodes", bvh.node_count() as u64);
        report.add("nodes", stats.nodes);
        report.add("nodes_outside", stats.outside);
        report.add("nodes_occluded", stats.occluded);
        report.add("leaves", stats.leaves);
        report.add("rect_tests", stats.rect_tests);
        report.add("triangle_tests", stats.triangle_tests);
        Rendered { visible, report }
    }
}

impl HiddenSurface for RayCastBrute {
    fn name(&self) -> &'static str {
        "raycast-brute"
    }

    fn render(&self, view: &View<'_>) -> Rendered {
        let (visible, hits) = cast_per_pixel(view, |o, d, tmin, tmax| {
            view.closest_hit_brute(o, d, tmin, tmax)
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
