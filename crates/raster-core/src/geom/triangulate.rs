//! Triangulation of planar (and nearly planar) polygons, keeping the face id of every triangle.
//!
//! Rule shared with the independent reference (../shared/peers): a polygon is fanned from its
//! first vertex, as tobj does, wherever that fan is a valid triangulation (every fan triangle
//! faces along the polygon's Newell normal, zero-area ones allowed: all convex polygons,
//! non-planar quads included, and every polygon star-shaped from v0); otherwise it is
//! ear-clipped (Meisters 1975, O(n^3) worst case, fine for OBJ polygons) in the plane of its
//! dominant normal axis, in f64. Ties and degenerate input: a polygon whose Newell normal is
//! zero (all vertices collinear or coincident) is fanned, giving zero-area triangles that the
//! methods skip and report; if ear clipping finds no ear (self-intersecting input) the rest
//! is fanned, so every polygon always yields `n - 2` triangles.

use glam::{DVec2, DVec3, Vec3};

/// How a polygon was triangulated.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TriangulationKind {
    /// Fan from vertex 0.
    Fan,
    /// Ear clipping (the fan was not valid).
    EarClip,
}

/// Newell's normal of a polygon (not normalised; zero for degenerate polygons).
#[must_use]
pub fn newell_normal(p: &[DVec3]) -> DVec3 {
    let mut n = DVec3::ZERO;
    for i in 0..p.len() {
        let a = p[i];
        let b = p[(i + 1) % p.len()];
        n.x += (a.y - b.y) * (a.z + b.z);
        n.y += (a.z - b.z) * (a.x + b.x);
        n.z += (a.x - b.x) * (a.y + b.y);
    }
    n
}

/// Triangulates polygon `poly`, calling `emit(i, j, k)` with vertex positions in the polygon
/// for each of its `n - 2` triangles, in order.
pub fn triangulate_polygon(
    poly: &[Vec3],
    mut emit: impl FnMut(usize, usize, usize),
) -> TriangulationKind {
    let n = poly.len();
    if n == 3 {
        emit(0, 1, 2);
        return TriangulationKind::Fan;
    }
    let p: Vec<DVec3> = poly.iter().map(|v| v.as_dvec3()).collect();
    let nrm = newell_normal(&p);
    let fan_ok = nrm == DVec3::ZERO
        || (1..n - 1).all(|i| (p[i] - p[0]).cross(p[i + 1] - p[0]).dot(nrm) >= 0.0);
    if fan_ok {
        for i in 1..n - 1 {
            emit(0, i, i + 1);
        }
        return TriangulationKind::Fan;
    }
    // Project onto the plane of the dominant axis, counter-clockwise.
    let a = nrm.abs();
    let axis = if a.x >= a.y && a.x >= a.z {
        0
    } else if a.y >= a.z {
        1
    } else {
        2
    };
    let (u, v) = match axis {
        0 => (1, 2),
        1 => (2, 0),
        _ => (0, 1),
    };
    let flip = nrm[axis] < 0.0;
    let q: Vec<DVec2> = p
        .iter()
        .map(|x| {
            if flip {
                DVec2::new(x[v], x[u])
            } else {
                DVec2::new(x[u], x[v])
            }
        })
        .collect();
    ear_clip(&q, &mut emit);
    TriangulationKind::EarClip
}

fn cross(o: DVec2, a: DVec2, b: DVec2) -> f64 {
    (a.x - o.x) * (b.y - o.y) - (a.y - o.y) * (b.x - o.x)
}

/// Ear clipping of a counter-clockwise simple polygon in 2D.
fn ear_clip(q: &[DVec2], emit: &mut impl FnMut(usize, usize, usize)) {
    let mut idx: Vec<usize> = (0..q.len()).collect();
    while idx.len() > 3 {
        let m = idx.len();
        let ear = (0..m).find(|&t| {
            let (i0, i1, i2) = (idx[(t + m - 1) % m], idx[t], idx[(t + 1) % m]);
            let (a, b, c) = (q[i0], q[i1], q[i2]);
            if cross(a, b, c) <= 0.0 {
                return false; // reflex or degenerate corner
            }
            idx.iter().all(|&j| {
                j == i0
                    || j == i1
                    || j == i2
                    || !(cross(a, b, q[j]) >= 0.0
                        && cross(b, c, q[j]) >= 0.0
                        && cross(c, a, q[j]) >= 0.0)
            })
        });
        match ear {
            Some(t) => {
                emit(idx[(t + m - 1) % m], idx[t], idx[(t + 1) % m]);
                idx.remove(t);
            }
            None => break,
        }
    }
    for t in 1..idx.len().saturating_sub(1) {
        emit(idx[0], idx[t], idx[t + 1]);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn area2(poly: &[Vec3], tris: &[(usize, usize, usize)]) -> f64 {
        tris.iter()
            .map(|&(a, b, c)| {
                let (a, b, c) = (poly[a].as_dvec3(), poly[b].as_dvec3(), poly[c].as_dvec3());
                (b - a).cross(c - a).z
            })
            .sum()
    }

    fn check(poly: &[Vec3], kind: TriangulationKind, twice_area: f64) {
        let mut tris = Vec::new();
        let k = triangulate_polygon(poly, |a, b, c| tris.push((a, b, c)));
        assert_eq!(k, kind);
        assert_eq!(tris.len(), poly.len() - 2);
        assert!((area2(poly, &tris) - twice_area).abs() < 1e-9);
        // Every triangle faces like the polygon.
        for &(a, b, c) in &tris {
            let (a, b, c) = (poly[a], poly[b], poly[c]);
            assert!((b - a).cross(c - a).z >= 0.0);
        }
    }

    #[test]
    fn convex_and_concave_polygons() {
        let sq = [
            Vec3::new(0.0, 0.0, 0.0),
            Vec3::new(1.0, 0.0, 0.0),
            Vec3::new(1.0, 1.0, 0.0),
            Vec3::new(0.0, 1.0, 0.0),
        ];
        check(&sq, TriangulationKind::Fan, 2.0);
        // A concave "arrow" whose fan from v0 leaves the polygon.
        let notch = [
            Vec3::new(0.0, 0.0, 0.0),
            Vec3::new(2.0, 0.0, 0.0),
            Vec3::new(2.0, 2.0, 0.0),
            Vec3::new(1.0, 0.5, 0.0),
            Vec3::new(0.0, 2.0, 0.0),
        ];
        // Area: square 4 minus the notch (2,2)-(1,0.5)-(0,2) of area 1.5.
        check(&notch, TriangulationKind::EarClip, 5.0);
    }

    #[test]
    fn degenerate_polygon_is_fanned() {
        let line = [
            Vec3::new(0.0, 0.0, 0.0),
            Vec3::new(1.0, 0.0, 0.0),
            Vec3::new(2.0, 0.0, 0.0),
            Vec3::new(3.0, 0.0, 0.0),
        ];
        check(&line, TriangulationKind::Fan, 0.0);
    }
}
