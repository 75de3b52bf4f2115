//! Which faces of a scene intersect: an exact triangle–triangle test (Shewchuk's `orient3d`)
//! with candidate pairs from a uniform grid, and the segment two crossing triangles share.
//!
//! Two triangles of different faces intersect when an edge of one strictly crosses the plane
//! of the other within (or on the boundary of) it, or when coplanar triangles' interiors
//! overlap; O(n) expected. Ties and degenerate input: pairs that share a welded vertex are
//! adjacent, not tested (a fold between neighbours is not reported); touching without
//! crossing is not an intersection; zero-area triangles never intersect anything.

use std::collections::HashMap;

use glam::{DVec2, DVec3, Vec3};

use crate::geom::predicates::{orient2d, orient3d};
use crate::scene::mesh::Mesh;

/// Which faces of a scene intersect each other (exact; see the module doc).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Intersections {
    /// Number of intersecting triangle pairs (of different faces).
    pub pairs: u64,
    /// The first intersecting pair found, as face ids (smallest first).
    pub example: Option<(u32, u32)>,
}

impl Intersections {
    /// True when no two faces intersect.
    #[must_use]
    pub fn none(&self) -> bool {
        self.pairs == 0
    }

    /// Finds intersecting triangle pairs of `scene` (prefer [`Scene::intersections`](crate::Scene::intersections)).
    #[must_use]
    pub fn compute(scene: &Mesh) -> Self {
        let tf = scene.triangle_faces();
        let mut example: Option<(u32, u32)> = None;
        let pairs = intersecting_pairs(scene);
        for &(i, j) in &pairs {
            let (fi, fj) = (tf[i as usize], tf[j as usize]);
            let p = (fi.min(fj), fi.max(fj));
            if example.is_none_or(|e| p < e) {
                example = Some(p);
            }
        }
        Self {
            pairs: pairs.len() as u64,
            example,
        }
    }
}

/// Every pair of scene triangles of different faces that cross ([`triangles_intersect`]:
/// not adjacent, not merely touching), as triangle indices `(i, j)` with `i < j`, sorted. A
/// uniform grid of triangle boxes finds the candidates; each pair is tested once, in the
/// cell holding the low corner of the boxes' overlap.
#[must_use]
pub fn intersecting_pairs(scene: &Mesh) -> Vec<(u32, u32)> {
    let pos = scene.positions();
    let tris = scene.triangles();
    let tf = scene.triangle_faces();
    let n = tris.len();
    let boxes: Vec<(Vec3, Vec3)> = tris
        .iter()
        .map(|t| {
            let p = t.map(|i| pos[i as usize]);
            (p[0].min(p[1]).min(p[2]), p[0].max(p[1]).max(p[2]))
        })
        .collect();
    let (lo, hi) = boxes.iter().fold(
        (Vec3::splat(f32::INFINITY), Vec3::splat(f32::NEG_INFINITY)),
        |(l, h), b| (l.min(b.0), h.max(b.1)),
    );
    let mean = boxes
        .iter()
        .map(|b| f64::from((b.1 - b.0).max_element()))
        .sum::<f64>()
        / n.max(1) as f64;
    let diag = f64::from((hi - lo).max_element()).max(1e-30);
    let mut cell = (2.0 * mean).max(diag / 256.0).max(diag * 1e-9);
    // Grow cells until insertions stay within 8 per triangle.
    let mut grid: HashMap<(i64, i64, i64), Vec<u32>>;
    let cell_of = |p: Vec3, cell: f64| {
        let q = (p.as_dvec3() - lo.as_dvec3()) / cell;
        (q.x.floor() as i64, q.y.floor() as i64, q.z.floor() as i64)
    };
    loop {
        let total: f64 = boxes
            .iter()
            .map(|b| {
                let (a, c) = (cell_of(b.0, cell), cell_of(b.1, cell));
                ((c.0 - a.0 + 1) * (c.1 - a.1 + 1) * (c.2 - a.2 + 1)) as f64
            })
            .sum();
        if total <= 8.0 * n as f64 + 64.0 || cell >= diag {
            break;
        }
        cell *= 2.0;
    }
    grid = HashMap::new();
    for (i, b) in boxes.iter().enumerate() {
        let (a, c) = (cell_of(b.0, cell), cell_of(b.1, cell));
        for x in a.0..=c.0 {
            for y in a.1..=c.1 {
                for z in a.2..=c.2 {
                    grid.entry((x, y, z)).or_default().push(i as u32);
                }
            }
        }
    }
    let mut pairs = Vec::new();
    let mut keys: Vec<_> = grid.keys().copied().collect();
    keys.sort_unstable();
    for key in keys {
        let list = &grid[&key];
        for (k, &i) in list.iter().enumerate() {
            for &j in &list[k + 1..] {
                let (i, j) = (i as usize, j as usize);
                if tf[i] == tf[j] {
                    continue;
                }
                let (bi, bj) = (boxes[i], boxes[j]);
                let olo = bi.0.max(bj.0);
                let ohi = bi.1.min(bj.1);
                if olo.cmpgt(ohi).any() || cell_of(olo, cell) != key {
                    continue; // no overlap, or this pair belongs to another cell
                }
                if tris[i].iter().any(|v| tris[j].contains(v)) {
                    continue; // adjacent
                }
                let a = tris[i].map(|v| pos[v as usize]);
                let b = tris[j].map(|v| pos[v as usize]);
                if triangles_intersect(a, b) {
                    pairs.push((i.min(j) as u32, i.max(j) as u32));
                }
            }
        }
    }
    pairs.sort_unstable();
    pairs
}

/// The segment where triangles `a` and `b` cross (their planes' line, inside both), or None
/// when they do not cross along a segment (apart, touching at a point, or coplanar). Sides
/// are exact (`orient3d`); the end points are computed in f64 from the crossing edges.
#[must_use]
pub fn crossing_segment(a: [DVec3; 3], b: [DVec3; 3]) -> Option<(DVec3, DVec3)> {
    let sides = |t: &[DVec3; 3], p: DVec3| orient3d(t[0], t[1], t[2], p);
    let da = a.map(|p| sides(&b, p));
    let db = b.map(|p| sides(&a, p));
    // Where triangle `t`, with vertex distances `d` from the other's plane, meets that plane.
    let cut = |t: &[DVec3; 3], d: &[f64; 3]| -> Option<(DVec3, DVec3)> {
        let mut pts = Vec::with_capacity(3);
        for i in 0..3 {
            let j = (i + 1) % 3;
            if d[i] == 0.0 {
                pts.push(t[i]);
            }
            if (d[i] > 0.0 && d[j] < 0.0) || (d[i] < 0.0 && d[j] > 0.0) {
                let s = d[i] / (d[i] - d[j]);
                pts.push(t[i] + (t[j] - t[i]) * s);
            }
        }
        (pts.len() >= 2).then(|| (pts[0], pts[pts.len() - 1]))
    };
    if da.iter().all(|&d| d == 0.0) {
        return None;
    }
    let (a0, a1) = cut(&a, &da)?;
    let (b0, b1) = cut(&b, &db)?;
    // Both lie on the planes' common line: overlap them along its direction.
    let dir = (a[1] - a[0])
        .cross(a[2] - a[0])
        .cross((b[1] - b[0]).cross(b[2] - b[0]));
    if dir == DVec3::ZERO {
        return None;
    }
    let key = |p: DVec3| p.dot(dir);
    let (a0, a1) = if key(a0) <= key(a1) {
        (a0, a1)
    } else {
        (a1, a0)
    };
    let (b0, b1) = if key(b0) <= key(b1) {
        (b0, b1)
    } else {
        (b1, b0)
    };
    let lo = if key(a0) >= key(b0) { a0 } else { b0 };
    let hi = if key(a1) <= key(b1) { a1 } else { b1 };
    (key(lo) < key(hi)).then_some((lo, hi))
}

fn c3(p: Vec3) -> DVec3 {
    p.as_dvec3()
}

fn sign(x: f64) -> i8 {
    if x > 0.0 {
        1
    } else if x < 0.0 {
        -1
    } else {
        0
    }
}

/// Exact test: does triangle `a` intersect triangle `b` (crossing, not just touching)?
#[must_use]
pub fn triangles_intersect(a: [Vec3; 3], b: [Vec3; 3]) -> bool {
    let side = |t: &[Vec3; 3], p: Vec3| sign(orient3d(c3(t[0]), c3(t[1]), c3(t[2]), c3(p)));
    let sb = b.map(|p| side(&a, p));
    let sa = a.map(|p| side(&b, p));
    if sb.iter().all(|&s| s == 0) {
        return coplanar_overlap(a, b);
    }
    if sb.iter().all(|&s| s > 0) || sb.iter().all(|&s| s < 0) {
        return false;
    }
    if sa.iter().all(|&s| s > 0) || sa.iter().all(|&s| s < 0) {
        return false;
    }
    edge_pierces(&a, &b, &sb) || edge_pierces(&b, &a, &sa)
}

/// Does an edge of `b` (whose vertices lie on sides `sb` of `a`'s plane) strictly cross
/// the plane of `a` inside `a` (boundary included)?
fn edge_pierces(a: &[Vec3; 3], b: &[Vec3; 3], sb: &[i8; 3]) -> bool {
    (0..3).any(|i| {
        let j = (i + 1) % 3;
        if sb[i] * sb[j] >= 0 {
            return false;
        }
        let (p, q) = (c3(b[i]), c3(b[j]));
        let o = [
            sign(orient3d(p, q, c3(a[0]), c3(a[1]))),
            sign(orient3d(p, q, c3(a[1]), c3(a[2]))),
            sign(orient3d(p, q, c3(a[2]), c3(a[0]))),
        ];
        o.iter().all(|&s| s >= 0) || o.iter().all(|&s| s <= 0)
    })
}

fn coplanar_overlap(a: [Vec3; 3], b: [Vec3; 3]) -> bool {
    let n = (a[1] - a[0]).cross(a[2] - a[0]).abs();
    let (u, v) = if n.x >= n.y && n.x >= n.z {
        (1, 2)
    } else if n.y >= n.z {
        (2, 0)
    } else {
        (0, 1)
    };
    let c = |p: Vec3| DVec2::new(f64::from(p[u]), f64::from(p[v]));
    let o = |p: Vec3, q: Vec3, r: Vec3| sign(orient2d(c(p), c(q), c(r)));
    let strictly_inside = |t: &[Vec3; 3], p: Vec3| {
        let s = [o(t[0], t[1], p), o(t[1], t[2], p), o(t[2], t[0], p)];
        s.iter().all(|&x| x > 0) || s.iter().all(|&x| x < 0)
    };
    if o(a[0], a[1], a[2]) == 0 || o(b[0], b[1], b[2]) == 0 {
        return false;
    }
    for i in 0..3 {
        for j in 0..3 {
            let (p, q) = (a[i], a[(i + 1) % 3]);
            let (r, s) = (b[j], b[(j + 1) % 3]);
            if o(p, q, r) * o(p, q, s) < 0 && o(r, s, p) * o(r, s, q) < 0 {
                return true;
            }
        }
    }
    b.iter().any(|&p| strictly_inside(&a, p))
        || a.iter().any(|&p| strictly_inside(&b, p))
        || strictly_inside(&a, (b[0] + b[1] + b[2]) / 3.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn t(a: [f32; 3], b: [f32; 3], c: [f32; 3]) -> [Vec3; 3] {
        [Vec3::from(a), Vec3::from(b), Vec3::from(c)]
    }

    #[test]
    fn crossing_touching_and_apart() {
        let base = t([0.0, 0.0, 0.0], [2.0, 0.0, 0.0], [0.0, 2.0, 0.0]);
        let through = t([0.5, 0.5, -1.0], [0.5, 0.5, 1.0], [1.5, 1.5, 1.0]);
        let above = t([0.5, 0.5, 0.5], [0.5, 0.5, 1.0], [1.5, 1.5, 1.0]);
        let touching = t([0.5, 0.5, 0.0], [0.5, 0.6, 1.0], [0.6, 0.5, 1.0]);
        let coplanar = t([0.2, 0.2, 0.0], [3.0, 0.2, 0.0], [0.2, 3.0, 0.0]);
        let coplanar_apart = t([5.0, 5.0, 0.0], [6.0, 5.0, 0.0], [5.0, 6.0, 0.0]);
        assert!(triangles_intersect(base, through));
        assert!(triangles_intersect(through, base));
        assert!(!triangles_intersect(base, above));
        assert!(!triangles_intersect(base, touching));
        assert!(triangles_intersect(base, coplanar));
        assert!(!triangles_intersect(base, coplanar_apart));
    }
}
