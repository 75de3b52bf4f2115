//! A light's own O-buffer, sampled exactly where it is needed: for each of a set of points
//! (shading points), every surface the light ray through it crosses between the point and
//! the light ([`LightOBuffer`]), each face once, sorted by distance from the light. It is
//! the irregular (alias-free) shadow map of Aila and Laine (2004) and Johnson, Mark and Burns
//! (2005) with a list per sample instead of a depth: the points are projected into the
//! light's buffer (a cube map of six faces for a point light, an orthographic grid across
//! the light's direction for a directional one), binned per light-space cell, each triangle
//! is rasterized conservatively into the cells it may cover and tested against the points
//! binned there with the watertight test the BVH uses ([`WatertightRay`], on the same ray:
//! [`LightSource::shadow_ray`]), so a point's list holds exactly the faces a shadow ray
//! through the BVH meets, and a regular-grid shadow map's aliasing never arises.
//!
//! Conservative rasterization: for a point light, the triangle (relative to the light) is
//! clipped to each cube face's pyramid widened by 1e-6, projected, and its bounding box
//! widened by 1e-6 (face units, the face spanning 2: far beyond the rounding of the
//! projection, which within the pyramid is well conditioned); a clipped vertex within 1e-9
//! of the light's distance scale, or any non-finite coordinate, covers the whole face. For a
//! directional light the triangle's projection across the direction is boxed and widened by
//! 1e-7 of the coordinates' magnitude. Points and boxes map to cells by the same monotone
//! rounding, so a point inside a widened box lies in one of its cells. Grids have about
//! 4 cells per point (2 x the square root of the points a side, at most 2048) over the
//! points' own box per face.
//!
//! Cost: O(points + covered cells + tests) per light, where tests is the sum over points of
//! the triangles whose boxes cover its cell (the depth complexity seen from the light);
//! in parallel over cells, the same lists for any thread count. A list may stop at the first
//! face `stop` says blocks completely (an opaque face: the light's product is 0 whatever
//! else is on the ray; counted as `skipped` tests). Ties: a ray through an edge shared by two
//! triangles of one face meets the face once; through an edge of two faces it meets both
//! where the watertight test says so, exactly as the BVH's shadow rays. Degenerate input: a
//! point at the light itself (or non-finite) gets an empty list; a triangle of zero area as
//! seen along the ray is never hit.

use glam::{DVec2, DVec3};
use rayon::prelude::*;

use crate::ray::watertight::WatertightRay;

/// A light as its shadow rays see it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum LightSource {
    /// A point light at this position.
    Point(DVec3),
    /// A directional light: the unit vector toward it.
    Directional(DVec3),
}

impl LightSource {
    /// The shadow ray from `origin` toward the light: its direction and the end of its `t`
    /// range (from 0): `(position - origin, 1)` for a point light, `(to_light, inf)` for a
    /// directional one. Ray casting and the light's O-buffer use this same ray.
    #[must_use]
    #[inline]
    pub fn shadow_ray(&self, origin: DVec3) -> (DVec3, f64) {
        match *self {
            LightSource::Point(p) => (p - origin, 1.0),
            LightSource::Directional(l) => (l, f64::INFINITY),
        }
    }
}

/// One surface on a point's light ray.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LightEntry {
    /// Face id.
    pub face: u32,
    /// Ray parameter of the hit along [`LightSource::shadow_ray`] (larger is nearer the
    /// light); where two triangles of the face are hit, the one nearer the light.
    pub t: f64,
}

/// Counters of one light's O-buffer.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct LightBufferStats {
    /// Points binned.
    pub points: u64,
    /// Cells holding points.
    pub cells: u64,
    /// (cell, triangle) pairs from the conservative rasterization.
    pub pairs: u64,
    /// Ray-triangle tests.
    pub tests: u64,
    /// Entries in the lists (faces, each once per list).
    pub entries: u64,
    /// Tests skipped because the point's list had reached a face that blocks completely.
    pub skipped: u64,
}

/// Every surface along the light ray of each point, nearest the light first.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct LightOBuffer {
    offsets: Vec<u32>,
    entries: Vec<LightEntry>,
    stats: LightBufferStats,
}

/// Pyramid widening of the cube-map clip, and the box margin in face units.
const CUBE_SLACK: f64 = 1e-6;
/// A clipped vertex this close to the light (relative to the triangle's distance) covers
/// the whole face.
const NEAR_LIGHT: f64 = 1e-9;
/// The directional box margin, relative to the coordinates' magnitude.
const ORTHO_SLACK: f64 = 1e-7;
/// Cells per point of a grid: finer than the points, so a cell's box meets fewer triangles.
const CELLS_PER_POINT: f64 = 4.0;
/// Most cells a side of one grid.
const MAX_GRID: usize = 2048;

/// The lists of one cell's points (point index, list), its tests and skipped tests.
type CellLists = (Vec<(u32, Vec<LightEntry>)>, u64, u64);

/// One grid of the light's buffer: a cube face or the orthographic grid.
#[derive(Debug, Clone, Copy)]
struct Grid {
    lo: DVec2,
    hi: DVec2,
    n: usize,
    inv: DVec2,
    base: usize,
}

impl Grid {
    fn cell_1d(&self, x: f64, axis: usize) -> usize {
        let c = ((x - self.lo[axis]) * self.inv[axis]).floor();
        if c.is_nan() || c < 0.0 {
            0
        } else {
            (c as usize).min(self.n - 1)
        }
    }
}

impl LightOBuffer {
    /// Builds the lists of the light rays through `origins` (each ray
    /// [`LightSource::shadow_ray`] from its origin) over the triangles `triangles` with face
    /// ids `faces`. `stop(face)` true ends a list at that face (it blocks completely).
    ///
    /// # Panics
    /// When `faces` is not as long as `triangles`.
    #[must_use]
    pub fn build(
        light: LightSource,
        origins: &[DVec3],
        triangles: &[[DVec3; 3]],
        faces: &[u32],
        stop: impl Fn(u32) -> bool + Sync,
    ) -> Self {
        assert_eq!(triangles.len(), faces.len(), "one face id per triangle");
        let n = origins.len();
        // Projection of every point: (grid, coordinates).
        let proj: Vec<Option<(usize, DVec2)>> = origins
            .par_iter()
            .map(|&o| project_point(light, o))
            .collect();
        let grids_n = match light {
            LightSource::Point(_) => 6,
            LightSource::Directional(_) => 1,
        };
        // Per grid: the points' box and count.
        let mut boxes = vec![
            (
                DVec2::splat(f64::INFINITY),
                DVec2::splat(f64::NEG_INFINITY),
                0usize
            );
            grids_n
        ];
        for (g, c) in proj.iter().flatten() {
            let b = &mut boxes[*g];
            b.0 = b.0.min(*c);
            b.1 = b.1.max(*c);
            b.2 += 1;
        }
        let mut grids = Vec::with_capacity(grids_n);
        let mut base = 0usize;
        for &(lo, hi, count) in &boxes {
            let side = if count == 0 {
                0
            } else {
                ((CELLS_PER_POINT * count as f64).sqrt().ceil() as usize).clamp(1, MAX_GRID)
            };
            let ext = hi - lo;
            let inv = DVec2::new(
                if ext.x > 0.0 {
                    side as f64 / ext.x
                } else {
                    0.0
                },
                if ext.y > 0.0 {
                    side as f64 / ext.y
                } else {
                    0.0
                },
            );
            grids.push(Grid {
                lo,
                hi,
                n: side.max(1),
                inv,
                base,
            });
            base += side * side;
        }
        let cells = base;
        // Points binned per cell (counting sort, in point order within a cell).
        let cell_of: Vec<u32> = proj
            .iter()
            .map(|p| match p {
                Some((g, c)) => {
                    let gr = &grids[*g];
                    (gr.base + gr.cell_1d(c.y, 1) * gr.n + gr.cell_1d(c.x, 0)) as u32
                }
                None => u32::MAX,
            })
            .collect();
        let mut start = vec![0u32; cells + 1];
        for &c in &cell_of {
            if c != u32::MAX {
                start[c as usize + 1] += 1;
            }
        }
        for i in 0..cells {
            start[i + 1] += start[i];
        }
        let mut fill = start.clone();
        let mut binned = vec![0u32; start[cells] as usize];
        for (p, &c) in cell_of.iter().enumerate() {
            if c != u32::MAX {
                binned[fill[c as usize] as usize] = p as u32;
                fill[c as usize] += 1;
            }
        }
        // Conservative rasterization: (cell, triangle) pairs for cells that hold points.
        let occupied = |c: usize| start[c + 1] > start[c];
        let mut pairs: Vec<(u32, u32)> = triangles
            .par_iter()
            .enumerate()
            .flat_map_iter(|(t, v)| {
                let mut out = Vec::new();
                for (g, grid) in grids.iter().enumerate() {
                    if boxes[g].2 == 0 {
                        continue;
                    }
                    let Some((lo, hi)) = footprint(light, g, v, grid) else {
                        continue;
                    };
                    if hi.x < grid.lo.x || hi.y < grid.lo.y || lo.x > grid.hi.x || lo.y > grid.hi.y
                    {
                        continue;
                    }
                    let (x0, x1) = (grid.cell_1d(lo.x, 0), grid.cell_1d(hi.x, 0));
                    let (y0, y1) = (grid.cell_1d(lo.y, 1), grid.cell_1d(hi.y, 1));
                    for y in y0..=y1 {
                        for x in x0..=x1 {
                            let c = grid.base + y * grid.n + x;
                            if occupied(c) {
                                out.push((c as u32, t as u32));
                            }
                        }
                    }
                }
                out
            })
            .collect();
        pairs.par_sort_unstable();
        // Cells in order, each with its run of triangles.
        let mut runs: Vec<(u32, std::ops::Range<usize>)> = Vec::new();
        let mut i = 0;
        while i < pairs.len() {
            let c = pairs[i].0;
            let mut j = i;
            while j < pairs.len() && pairs[j].0 == c {
                j += 1;
            }
            runs.push((c, i..j));
            i = j;
        }
        let per_cell: Vec<CellLists> = runs
            .par_iter()
            .map(|(c, range)| {
                let tris = &pairs[range.clone()];
                let (mut tests, mut skipped) = (0u64, 0u64);
                let pts = &binned[start[*c as usize] as usize..start[*c as usize + 1] as usize];
                let lists = pts
                    .iter()
                    .map(|&p| {
                        let o = origins[p as usize];
                        let (dir, tmax) = light.shadow_ray(o);
                        let wr = WatertightRay::new(o, dir);
                        let mut list: Vec<LightEntry> = Vec::new();
                        for (k, &(_, t)) in tris.iter().enumerate() {
                            let v = &triangles[t as usize];
                            tests += 1;
                            if let Some(h) = wr.intersect(v[0], v[1], v[2], 0.0, tmax) {
                                let face = faces[t as usize];
                                list.push(LightEntry { face, t: h.t });
                                if stop(face) {
                                    skipped += (tris.len() - k - 1) as u64;
                                    break;
                                }
                            }
                        }
                        // Each face once (nearest the light), then nearest the light first.
                        list.sort_unstable_by(|a, b| a.face.cmp(&b.face).then(b.t.total_cmp(&a.t)));
                        list.dedup_by_key(|e| e.face);
                        list.sort_unstable_by(|a, b| b.t.total_cmp(&a.t).then(a.face.cmp(&b.face)));
                        (p, list)
                    })
                    .collect();
                (lists, tests, skipped)
            })
            .collect();
        let mut stats = LightBufferStats {
            points: binned.len() as u64,
            cells: (0..cells).filter(|&c| occupied(c)).count() as u64,
            pairs: pairs.len() as u64,
            ..LightBufferStats::default()
        };
        let mut lists: Vec<Vec<LightEntry>> = vec![Vec::new(); n];
        for (cell_lists, tests, skipped) in per_cell {
            stats.tests += tests;
            stats.skipped += skipped;
            for (p, l) in cell_lists {
                lists[p as usize] = l;
            }
        }
        let mut offsets = Vec::with_capacity(n + 1);
        offsets.push(0u32);
        let mut entries = Vec::new();
        for l in lists {
            entries.extend(l);
            offsets.push(entries.len() as u32);
        }
        stats.entries = entries.len() as u64;
        Self {
            offsets,
            entries,
            stats,
        }
    }

    /// The surfaces on point `i`'s light ray, nearest the light first, each face once
    /// (ending at the first face that blocks completely, if the build was told to stop).
    #[must_use]
    pub fn list(&self, i: usize) -> &[LightEntry] {
        &self.entries[self.offsets[i] as usize..self.offsets[i + 1] as usize]
    }

    /// The light reaching point `i`: the product of `transmit(face)` over its list, in
    /// increasing face id order (the order of [`crate::Bvh::transmittance`], so the two agree
    /// bit for bit); 1 for an empty list.
    #[must_use]
    pub fn transmittance(&self, i: usize, transmit: impl Fn(u32) -> f32) -> f32 {
        match self.list(i) {
            // Most lists (lit points, points behind one blocker) need no sorting.
            [] => 1.0,
            [e] => transmit(e.face),
            list => {
                let mut f: Vec<u32> = list.iter().map(|e| e.face).collect();
                f.sort_unstable();
                f.iter().map(|&x| transmit(x)).product()
            }
        }
    }

    /// The counters.
    #[must_use]
    pub fn stats(&self) -> LightBufferStats {
        self.stats
    }

    /// Number of points.
    #[must_use]
    pub fn len(&self) -> usize {
        self.offsets.len().saturating_sub(1)
    }

    /// True when built over no points.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

/// The cube face `(k, sign)` as grid index `2 k + (sign < 0)`, and the face coordinates
/// `(a, b, m)` of `q` (relative to the light): `m` along the face's axis, `a`, `b` the next
/// two axes cyclically.
#[inline]
fn face_coords(g: usize, q: DVec3) -> (f64, f64, f64) {
    let k = g / 2;
    let s = if g.is_multiple_of(2) { 1.0 } else { -1.0 };
    (q[(k + 1) % 3], q[(k + 2) % 3], s * q[k])
}

/// The grid and coordinates of a point in the light's buffer; None at the light itself or
/// for non-finite input.
fn project_point(light: LightSource, o: DVec3) -> Option<(usize, DVec2)> {
    if !o.is_finite() {
        return None;
    }
    match light {
        LightSource::Point(p) => {
            let q = o - p;
            let a = q.abs();
            let k = if a.x >= a.y && a.x >= a.z {
                0
            } else if a.y >= a.z {
                1
            } else {
                2
            };
            if a[k] == 0.0 || !a[k].is_finite() {
                return None;
            }
            let g = 2 * k + usize::from(q[k] < 0.0);
            let (u, v, m) = face_coords(g, q);
            Some((g, DVec2::new(u / m, v / m)))
        }
        LightSource::Directional(l) => {
            let (e1, e2) = l.any_orthonormal_pair();
            Some((0, DVec2::new(e1.dot(o), e2.dot(o))))
        }
    }
}

/// The conservative box of triangle `v` in grid `g` of the light's buffer, or None where it cannot cover any of the grid's rays.
fn footprint(light: LightSource, g: usize, v: &[DVec3; 3], grid: &Grid) -> Option<(DVec2, DVec2)> {
    let whole = Some((grid.lo, grid.hi));
    if !v.iter().all(|p| p.is_finite()) {
        return whole;
    }
    match light {
        LightSource::Point(p) => {
            let q = v.map(|x| x - p);
            let scale = q.iter().map(|x| x.abs().max_element()).fold(0.0, f64::max);
            let mut poly: Vec<DVec3> = q
                .iter()
                .map(|&x| {
                    let (a, b, m) = face_coords(g, x);
                    DVec3::new(a, b, m)
                })
                .collect();
            let w = 1.0 + CUBE_SLACK;
            let planes = [
                |c: DVec3, w: f64| w * c.z - c.x,
                |c: DVec3, w: f64| w * c.z + c.x,
                |c: DVec3, w: f64| w * c.z - c.y,
                |c: DVec3, w: f64| w * c.z + c.y,
            ];
            // All three corners outside one plane: the triangle misses the face's pyramid;
            // all inside every plane: nothing to clip.
            let mut inside = true;
            for plane in planes {
                let h = poly.iter().map(|&c| plane(c, w));
                if h.clone().all(|x| x < 0.0) {
                    return None;
                }
                inside &= h.into_iter().all(|x| x >= 0.0);
            }
            if !inside {
                for plane in planes {
                    poly = clip(&poly, |c| plane(c, w));
                    if poly.is_empty() {
                        return None;
                    }
                }
            }
            let mut lo = DVec2::splat(f64::INFINITY);
            let mut hi = DVec2::splat(f64::NEG_INFINITY);
            for c in &poly {
                // Not beyond the margin (or NaN): the whole face.
                if c.z.partial_cmp(&(NEAR_LIGHT * scale)) != Some(std::cmp::Ordering::Greater) {
                    return whole;
                }
                let uv = DVec2::new(c.x / c.z, c.y / c.z);
                lo = lo.min(uv);
                hi = hi.max(uv);
            }
            Some((lo - CUBE_SLACK, hi + CUBE_SLACK))
        }
        LightSource::Directional(l) => {
            let (e1, e2) = l.any_orthonormal_pair();
            let c = v.map(|x| DVec2::new(e1.dot(x), e2.dot(x)));
            let lo = c[0].min(c[1]).min(c[2]);
            let hi = c[0].max(c[1]).max(c[2]);
            let mag = lo
                .abs()
                .max(hi.abs())
                .max(grid.lo.abs())
                .max(grid.hi.abs())
                .max_element()
                .max(v.iter().map(|x| x.abs().max_element()).fold(0.0, f64::max));
            let m = ORTHO_SLACK * mag;
            Some((lo - m, hi + m))
        }
    }
}

/// Sutherland-Hodgman: the part of polygon `poly` where `h >= 0`.
fn clip(poly: &[DVec3], h: impl Fn(DVec3) -> f64) -> Vec<DVec3> {
    let mut out = Vec::with_capacity(poly.len() + 1);
    for i in 0..poly.len() {
        let (a, b) = (poly[i], poly[(i + 1) % poly.len()]);
        let (ha, hb) = (h(a), h(b));
        if ha >= 0.0 {
            out.push(a);
        }
        if (ha >= 0.0) != (hb >= 0.0) {
            let t = ha / (ha - hb);
            out.push(a + (b - a) * t);
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A seeded generator of uniform numbers in [0, 1).
    fn rng(mut seed: u64) -> impl FnMut() -> f64 {
        move || {
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (seed >> 11) as f64 / (1u64 << 53) as f64
        }
    }

    /// Every face a brute-force loop over all triangles finds on the shadow ray.
    fn brute(light: LightSource, o: DVec3, tris: &[[DVec3; 3]], faces: &[u32]) -> Vec<u32> {
        let (dir, tmax) = light.shadow_ray(o);
        let wr = WatertightRay::new(o, dir);
        let mut f: Vec<u32> = tris
            .iter()
            .zip(faces)
            .filter(|(v, _)| wr.intersect(v[0], v[1], v[2], 0.0, tmax).is_some())
            .map(|(_, &f)| f)
            .collect();
        f.sort_unstable();
        f.dedup();
        f
    }

    #[test]
    fn lists_equal_brute_force_for_point_and_directional_lights() {
        let mut r = rng(11);
        // Random triangles in a box, points on and around them, lights inside and outside.
        let tris: Vec<[DVec3; 3]> = (0..300)
            .map(|_| {
                let c = DVec3::new(r(), r(), r()) * 10.0 - 5.0;
                [0, 1, 2].map(|_| c + (DVec3::new(r(), r(), r()) - 0.5) * 3.0)
            })
            .collect();
        let faces: Vec<u32> = (0..tris.len() as u32).map(|t| t / 2).collect();
        let points: Vec<DVec3> = (0..3000)
            .map(|_| DVec3::new(r(), r(), r()) * 12.0 - 6.0)
            .collect();
        let mut entries = 0;
        for light in [
            LightSource::Point(DVec3::new(0.3, 0.2, -0.1)),
            LightSource::Point(DVec3::new(0.0, 40.0, 0.0)),
            LightSource::Directional(DVec3::new(0.3, 1.0, -0.2).normalize()),
            LightSource::Directional(DVec3::Y),
        ] {
            let ob = LightOBuffer::build(light, &points, &tris, &faces, |_| false);
            for (i, &o) in points.iter().enumerate() {
                let mut got: Vec<u32> = ob.list(i).iter().map(|e| e.face).collect();
                // Nearest the light first.
                assert!(ob.list(i).windows(2).all(|w| w[0].t >= w[1].t));
                got.sort_unstable();
                assert_eq!(got, brute(light, o, &tris, &faces), "{light:?} point {i}");
                entries += got.len();
            }
        }
        assert!(entries > 1000, "too few surfaces on the rays: {entries}");
    }

    #[test]
    fn rays_along_cube_face_boundaries_and_through_shared_edges_agree_with_brute_force() {
        // A grid of quads (two triangles per face) below a point light, points sampled on
        // the diagonals between cube faces and on the quads' shared edges.
        let mut tris = Vec::new();
        let mut faces = Vec::new();
        for i in -4..4 {
            for j in -4..4 {
                let (x, z) = (f64::from(i), f64::from(j));
                let p = [
                    DVec3::new(x, 1.0, z),
                    DVec3::new(x + 1.0, 1.0, z),
                    DVec3::new(x + 1.0, 1.0, z + 1.0),
                    DVec3::new(x, 1.0, z + 1.0),
                ];
                let f = faces.len() as u32 / 2;
                tris.push([p[0], p[1], p[2]]);
                tris.push([p[0], p[2], p[3]]);
                faces.extend([f, f]);
            }
        }
        let light = LightSource::Point(DVec3::new(0.0, 3.0, 0.0));
        let mut points = Vec::new();
        for k in 0..400 {
            let s = f64::from(k) / 400.0 * 8.0 - 4.0;
            // On the plane y = 0: the diagonal |x| = |y - 3| is a cube-face boundary.
            points.push(DVec3::new(3.0 * (s / 4.0), 0.0, s));
            points.push(DVec3::new(s, 0.0, 3.0));
            points.push(DVec3::new(s.round(), -1.0, s));
        }
        let ob = LightOBuffer::build(light, &points, &tris, &faces, |_| false);
        for (i, &o) in points.iter().enumerate() {
            let mut got: Vec<u32> = ob.list(i).iter().map(|e| e.face).collect();
            got.sort_unstable();
            let want = brute(light, o, &tris, &faces);
            assert!(
                !want.is_empty(),
                "point {i} sees the light: the test is void"
            );
            assert_eq!(got, want, "point {i}");
        }
        // Directional lights, straight down and slanted: rays through the shared edges
        // x = k of the quads (the points placed below the edges along the light).
        for l in [DVec3::Y, DVec3::new(0.3, 1.0, 0.2).normalize()] {
            let light = LightSource::Directional(l);
            let points: Vec<DVec3> = (0..800)
                .map(|k| {
                    let s = f64::from(k) / 800.0 * 6.8 - 3.4;
                    DVec3::new(s.round(), 1.0, s) - l * 2.0
                })
                .collect();
            let ob = LightOBuffer::build(light, &points, &tris, &faces, |_| false);
            for (i, &o) in points.iter().enumerate() {
                let mut got: Vec<u32> = ob.list(i).iter().map(|e| e.face).collect();
                got.sort_unstable();
                let want = brute(light, o, &tris, &faces);
                assert!(
                    !want.is_empty(),
                    "{l}: point {i} sees the light: the test is void"
                );
                assert_eq!(got, want, "{l}: point {i}");
            }
        }
    }

    #[test]
    fn stopping_at_a_blocker_keeps_the_product() {
        let mut r = rng(5);
        let tris: Vec<[DVec3; 3]> = (0..200)
            .map(|_| {
                let c = DVec3::new(r(), r(), r()) * 10.0 - 5.0;
                [0, 1, 2].map(|_| c + (DVec3::new(r(), r(), r()) - 0.5) * 4.0)
            })
            .collect();
        let faces: Vec<u32> = (0..tris.len() as u32).collect();
        let transmit = |f: u32| {
            if f.is_multiple_of(3) {
                0.0
            } else {
                0.5 + (f % 7) as f32 / 20.0
            }
        };
        let points: Vec<DVec3> = (0..2000)
            .map(|_| DVec3::new(r(), r(), r()) * 12.0 - 6.0)
            .collect();
        let light = LightSource::Point(DVec3::new(0.0, 30.0, 1.0));
        let full = LightOBuffer::build(light, &points, &tris, &faces, |_| false);
        let cut = LightOBuffer::build(light, &points, &tris, &faces, |f| transmit(f) == 0.0);
        assert!(cut.stats().skipped > 0);
        assert_eq!(full.stats().skipped, 0);
        let mut partial = 0;
        for i in 0..points.len() {
            let (a, b) = (
                full.transmittance(i, transmit),
                cut.transmittance(i, transmit),
            );
            assert_eq!(a.to_bits(), b.to_bits(), "point {i}");
            partial += usize::from(a > 0.0 && a < 1.0);
        }
        assert!(partial > 50, "too few partly shadowed points: {partial}");
    }
}
