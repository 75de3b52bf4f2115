//! Form factors `F_ij` (the fraction of the light leaving patch `i` that reaches patch
//! `j`), three ways:
//!
//! - [`point_to_polygon`]: the exact, unoccluded form factor from a differential area to a
//!   polygon (Lambert's contour integral, as in Baum, Rushmeier and Winget 1989), after
//!   clipping the polygon to the hemisphere above the point; [`FormFactors::Analytic`]
//!   evaluates it at stratified points of each source patch (the reference: exact but blind
//!   to occlusion);
//! - [`FormFactors::RayCast`]: area-to-differential-area sampling with visibility by any-hit
//!   rays on a BVH of the patches (Wallace, Elmquist and Haines 1989), `samples` points on
//!   each source patch;
//! - [`FormFactors::Hemicube`]: Cohen and Greenberg (1985): five z-buffer images of the
//!   patches from each patch's centroid (visibility-image's z-buffer, face ids = patches),
//!   each pixel weighted by its delta form factor.
//!
//! Cost: O(n^2 s) for n patches and s samples (analytic, ray casting with a BVH query per
//! pair and sample); the hemicube O(n (n + r^2)) for resolution r. Degenerate input: pairs
//! facing away from each other, and zero-area patches, get 0.

use glam::DVec3;
use raster_core::{Bvh, Camera, Framebuffer as _, HiddenSurface, Projection, Scene};
use rayon::prelude::*;

use crate::mesh::Mesh;

/// How form factors are computed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum FormFactors {
    /// Five z-buffers of `resolution` x `resolution` per patch.
    Hemicube {
        /// Pixels on a side of the hemicube's top face.
        resolution: u32,
    },
    /// `samples` stratified points on each source patch, each with the point-to-polygon
    /// form factor to the target scaled by the fraction of `samples` target points an
    /// any-hit ray reaches.
    RayCast {
        /// Points per source patch.
        samples: u32,
    },
    /// The exact unoccluded point-to-polygon form factor at `samples` stratified points
    /// of each source patch.
    Analytic {
        /// Points per source patch.
        samples: u32,
    },
}

impl FormFactors {
    /// Stable name.
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            FormFactors::Hemicube { .. } => "hemicube",
            FormFactors::RayCast { .. } => "raycast",
            FormFactors::Analytic { .. } => "analytic",
        }
    }
}

/// A dense form-factor matrix: row `i` holds `F_ij` for every `j`.
#[derive(Debug, Clone, PartialEq)]
pub struct Matrix {
    n: usize,
    f: Vec<f32>,
}

impl Matrix {
    /// Patches.
    #[must_use]
    pub fn len(&self) -> usize {
        self.n
    }
    /// True when there are none.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.n == 0
    }
    /// `F_ij`.
    #[must_use]
    #[inline]
    pub fn get(&self, i: usize, j: usize) -> f32 {
        self.f[i * self.n + j]
    }
    /// Row `i`.
    #[must_use]
    pub fn row(&self, i: usize) -> &[f32] {
        &self.f[i * self.n..(i + 1) * self.n]
    }
    /// Reciprocity: the relative violation `|A_i F_ij - A_j F_ji| / max(A_i F_ij, A_j
    /// F_ji)`, weighted by `max(A_i F_ij, A_j F_ji)` over the pairs where either exceeds 1e-4
    /// of the smaller area, and its largest value; and the mean and largest `|1 - sum_j
    /// F_ij|` (row sums: 0 for closed scenes).
    #[must_use]
    pub fn check(&self, mesh: &Mesh) -> Checks {
        let mut recip = 0.0f64;
        let (mut weighted, mut weight) = (0.0f64, 0.0f64);
        let (mut sum_dev, mut max_dev) = (0.0f64, 0.0f64);
        for i in 0..self.n {
            let ai = mesh.patches[i].area;
            let row: f64 = self.row(i).iter().map(|&x| f64::from(x)).sum();
            let dev = (1.0 - row).abs();
            sum_dev += dev;
            max_dev = max_dev.max(dev);
            for j in (i + 1)..self.n {
                let aj = mesh.patches[j].area;
                let (x, y) = (
                    ai * f64::from(self.get(i, j)),
                    aj * f64::from(self.get(j, i)),
                );
                let m = x.max(y);
                if m > 1e-4 * ai.min(aj) {
                    recip = recip.max((x - y).abs() / m);
                    weighted += (x - y).abs();
                    weight += m;
                }
            }
        }
        Checks {
            reciprocity: if weight > 0.0 { weighted / weight } else { 0.0 },
            reciprocity_max: recip,
            row_sum_mean_deviation: if self.n == 0 {
                0.0
            } else {
                sum_dev / self.n as f64
            },
            row_sum_max_deviation: max_dev,
        }
    }
}

/// Reciprocity and row sums of a matrix ([`Matrix::check`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Checks {
    /// Relative violation of `A_i F_ij = A_j F_ji`, weighted by the pairs' exchange.
    pub reciprocity: f64,
    /// Its largest value over single pairs.
    pub reciprocity_max: f64,
    /// Mean `|1 - sum_j F_ij|`.
    pub row_sum_mean_deviation: f64,
    /// Largest `|1 - sum_j F_ij|`.
    pub row_sum_max_deviation: f64,
}

/// The exact unoccluded form factor from a differential area at `x` with unit normal `n`
/// to the polygon `poly` (any winding; only its part above `x`'s tangent plane counts, and
/// only where it shows its front, `front`, to `x`; pass None to count both sides).
#[must_use]
pub fn point_to_polygon(x: DVec3, n: DVec3, poly: &[DVec3], front: Option<DVec3>) -> f64 {
    if let Some(nf) = front {
        let c: DVec3 = poly.iter().copied().sum::<DVec3>() / poly.len() as f64;
        if nf.dot(x - c) <= 0.0 {
            return 0.0;
        }
    }
    // Clip to the half-space above the tangent plane (Sutherland-Hodgman, one plane).
    let d = |p: DVec3| n.dot(p - x);
    let mut clipped: Vec<DVec3> = Vec::with_capacity(poly.len() + 2);
    for k in 0..poly.len() {
        let (a, b) = (poly[k], poly[(k + 1) % poly.len()]);
        let (da, db) = (d(a), d(b));
        if da > 0.0 {
            clipped.push(a);
        }
        if (da > 0.0) != (db > 0.0) {
            let t = da / (da - db);
            clipped.push(a + (b - a) * t);
        }
    }
    if clipped.len() < 3 {
        return 0.0;
    }
    let mut sum = 0.0;
    for k in 0..clipped.len() {
        let a = (clipped[k] - x).normalize();
        let b = (clipped[(k + 1) % clipped.len()] - x).normalize();
        let c = a.cross(b);
        let s = c.length();
        if s == 0.0 {
            continue;
        }
        let angle = s.atan2(a.dot(b));
        sum += angle * n.dot(c / s);
    }
    (sum / (2.0 * std::f64::consts::PI)).abs()
}

/// `n` stratified points of triangle `t` with equal weight: the centroids of the `k^2`
/// sub-triangles of its regular subdivision for the largest `k` with `k^2 <= n` (the
/// centroid for `n = 1`).
#[must_use]
pub fn triangle_points(t: [DVec3; 3], n: u32) -> Vec<DVec3> {
    let k = (f64::from(n.max(1)).sqrt().floor() as u32).max(1);
    let mut out = Vec::with_capacity((k * k) as usize);
    let kf = f64::from(k);
    let at = |i: f64, j: f64| t[0] + (t[1] - t[0]) * (i / kf) + (t[2] - t[0]) * (j / kf);
    for j in 0..k {
        for i in 0..(k - j) {
            let (fi, fj) = (f64::from(i), f64::from(j));
            // Upward sub-triangle.
            out.push((at(fi, fj) + at(fi + 1.0, fj) + at(fi, fj + 1.0)) / 3.0);
            if i + j + 1 < k {
                // Downward sub-triangle.
                out.push((at(fi + 1.0, fj) + at(fi + 1.0, fj + 1.0) + at(fi, fj + 1.0)) / 3.0);
            }
        }
    }
    out
}

/// The form-factor matrix of `mesh` by `method`; `scene` is the mesh's own scene (one face
/// per patch, [`crate::display::patch_scene`]) for the hemicube.
#[must_use]
pub fn matrix(mesh: &Mesh, patch_scene: &Scene, method: FormFactors) -> Matrix {
    let n = mesh.patches.len();
    let rows: Vec<Vec<f32>> = match method {
        FormFactors::Analytic { samples } => (0..n)
            .into_par_iter()
            .map(|i| analytic_row(mesh, i, samples))
            .collect(),
        FormFactors::RayCast { samples } => {
            let bvh = mesh.patch_bvh();
            (0..n)
                .into_par_iter()
                .map(|i| raycast_row(mesh, &bvh, i, samples))
                .collect()
        }
        FormFactors::Hemicube { resolution } => (0..n)
            .into_par_iter()
            .map(|i| hemicube_row(mesh, patch_scene, i, resolution.max(2)))
            .collect(),
    };
    Matrix {
        n,
        f: rows.into_iter().flatten().collect(),
    }
}

fn analytic_row(mesh: &Mesh, i: usize, samples: u32) -> Vec<f32> {
    let p = &mesh.patches[i];
    let pts = triangle_points(mesh.corners(i), samples);
    let mut row = vec![0.0f32; mesh.patches.len()];
    for (j, q) in mesh.patches.iter().enumerate() {
        if j == i {
            continue;
        }
        let poly = mesh.corners(j);
        let f: f64 = pts
            .iter()
            .map(|&x| point_to_polygon(x, p.normal, &poly, Some(q.normal)))
            .sum::<f64>()
            / pts.len() as f64;
        row[j] = f as f32;
    }
    row
}

fn raycast_row(mesh: &Mesh, bvh: &Bvh, i: usize, samples: u32) -> Vec<f32> {
    let p = &mesh.patches[i];
    let pts = triangle_points(mesh.corners(i), samples);
    let mut row = vec![0.0f32; mesh.patches.len()];
    for (j, q) in mesh.patches.iter().enumerate() {
        // Entirely behind each other's planes: nothing passes.
        let behind = |a: &crate::mesh::Patch, pts: [DVec3; 3]| {
            pts.iter().all(|&c| a.normal.dot(c - a.centroid) <= 0.0)
        };
        if j == i || behind(p, mesh.corners(j)) || behind(q, mesh.corners(i)) {
            continue;
        }
        let poly = mesh.corners(j);
        let targets = triangle_points(poly, samples);
        let mut f = 0.0f64;
        for &x in &pts {
            let unoccluded = point_to_polygon(x, p.normal, &poly, Some(q.normal));
            if unoccluded == 0.0 {
                continue;
            }
            // The visible fraction of the target, by one any-hit ray per target point,
            // between the two points moved off their patches.
            let mut seen = 0u32;
            for &y in &targets {
                let scale = x.abs().max(y.abs()).max_element();
                let (o, e) = (
                    x + p.normal * (scale * 1e-12),
                    y + q.normal * (scale * 1e-12),
                );
                if !bvh.occluded(o, e - o, 1e-9, 1.0 - 1e-9, None) {
                    seen += 1;
                }
            }
            f += unoccluded * f64::from(seen) / targets.len() as f64;
        }
        row[j] = (f / pts.len() as f64) as f32;
    }
    row
}

fn hemicube_row(mesh: &Mesh, scene: &Scene, i: usize, r: u32) -> Vec<f32> {
    let p = &mesh.patches[i];
    let mut row = vec![0.0f32; mesh.patches.len()];
    let (u, v) = p.normal.any_orthonormal_pair();
    let size = mesh
        .positions
        .iter()
        .fold(0.0f64, |m, q| m.max((*q - p.centroid).length()));
    if size == 0.0 {
        return row;
    }
    let eye = p.centroid + p.normal * (size * 1e-7);
    let (near, far) = (size * 1e-6, size * 4.0);
    // Top face, then the four sides (their upper halves).
    let faces: [(DVec3, DVec3, bool); 5] = [
        (p.normal, u, false),
        (u, p.normal, true),
        (-u, p.normal, true),
        (v, p.normal, true),
        (-v, p.normal, true),
    ];
    let da = (2.0 / f64::from(r)).powi(2);
    let pi = std::f64::consts::PI;
    for (look, up, side) in faces {
        let Ok(camera) = Camera::new(
            eye,
            eye + look,
            up,
            Projection::Perspective { fovy_deg: 90.0 },
            near,
            far,
        ) else {
            continue;
        };
        let Ok(view) = raster_core::View::new(scene, &camera, r, r) else {
            continue;
        };
        let vis = visibility_image::ZBuffer::default().render(&view).visible;
        let ids = vis.ids();
        let rows = if side { r / 2 } else { r };
        for py in 0..rows {
            let y = 1.0 - 2.0 * (f64::from(py) + 0.5) / f64::from(r);
            for px in 0..r {
                let id = ids.get(px, py);
                if id == raster_core::BACKGROUND || id as usize == i {
                    continue;
                }
                // Light leaves a patch from its front only.
                let q = &mesh.patches[id as usize];
                if q.normal.dot(eye - q.centroid) <= 0.0 {
                    continue;
                }
                let x = 2.0 * (f64::from(px) + 0.5) / f64::from(r) - 1.0;
                let w = if side {
                    y / (pi * (x * x + y * y + 1.0).powi(2))
                } else {
                    1.0 / (pi * (x * x + y * y + 1.0).powi(2))
                };
                row[id as usize] += (w * da) as f32;
            }
        }
    }
    row
}
