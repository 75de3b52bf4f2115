//! What both hidden-line methods share: the lines of a view (the drawn edges of the welded
//! mesh, and the lines where faces interpenetrate) in view space, and the step from the
//! visibility along a line (its hidden parameter intervals) to the visible and hidden
//! [`LineSegment`]s of the drawing, in pixel coordinates.
//!
//! A line is a 3D segment `a + t (b - a)`, `t` in `[0, 1]`; its pieces are cut at parameter
//! values and projected, the end points of a mesh edge from the vertex positions themselves,
//! so pieces and edges meeting at a point meet bit for bit and join into polylines. Parts
//! beyond a finite far plane are not drawn (they are background in the image).

use glam::DVec3;
use rayon::prelude::*;

use raster_core::traits::{crossing_segment, intersecting_pairs};
use raster_core::{BACKGROUND, EdgeSelection, LineKind, LineSegment, View};

/// A line to draw, in view space.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Line {
    /// Start.
    pub a: DVec3,
    /// End.
    pub b: DVec3,
    /// Mesh vertices at the ends (`u32::MAX` for the ends of an intersection line).
    pub ends: [u32; 2],
    /// Edge index ([`raster_core::Scene::edges`]), or `u32::MAX` for an intersection line.
    pub edge: u32,
    /// The faces it borders (or crosses between).
    pub faces: [u32; 2],
    /// Edge or intersection line.
    pub kind: LineKind,
}

impl Line {
    /// The point at parameter `t` (exactly `a` and `b` at 0 and 1).
    #[must_use]
    #[inline]
    pub fn at(&self, t: f64) -> DVec3 {
        if t <= 0.0 {
            self.a
        } else if t >= 1.0 {
            self.b
        } else {
            self.a + (self.b - self.a) * t
        }
    }
}

/// The edges of the welded mesh that `selection` draws in `view`, in edge order.
#[must_use]
pub fn edge_lines(view: &View<'_>, selection: &EdgeSelection) -> Vec<Line> {
    let edges = view.scene().edges();
    // Every edge but those between coplanar neighbours and those of zero-area faces only is
    // drawn with `All` (what `EdgeSelection::drawn` says, without classifying every edge in
    // the view).
    let drawn = match selection {
        EdgeSelection::All => Vec::new(),
        EdgeSelection::Feature { .. } => selection.drawn(view),
    };
    let is_drawn = |e: u32| match selection {
        EdgeSelection::All => !edges.get(e).coplanar && !edges.get(e).degenerate,
        EdgeSelection::Feature { .. } => drawn[e as usize],
    };
    let vp = view.view_positions();
    (0..edges.len() as u32)
        .filter(|&e| is_drawn(e))
        .map(|e| {
            let [i, j] = edges.get(e).vertices;
            let f = edges.faces(e);
            Line {
                a: vp[i as usize],
                b: vp[j as usize],
                ends: [i, j],
                edge: e,
                faces: [
                    f.first().map_or(BACKGROUND, |x| x.face),
                    f.get(1).map_or(BACKGROUND, |x| x.face),
                ],
                kind: LineKind::Edge,
            }
        })
        .collect()
}

/// The lines where faces of `view`'s scene cross one another: one per crossing pair of
/// triangles of different faces ([`intersecting_pairs`], [`crossing_segment`]), in view
/// space, in pair order.
#[must_use]
pub fn intersection_lines(view: &View<'_>) -> Vec<Line> {
    // The scene keeps the number of crossing pairs (the same search): none, no lines.
    if view.scene().intersections().none() {
        return Vec::new();
    }
    let tf = view.scene().triangle_faces();
    intersecting_pairs(view.scene())
        .par_iter()
        .filter_map(|&(i, j)| {
            let (a, b) = crossing_segment(view.triangle(i), view.triangle(j))?;
            Some(Line {
                a,
                b,
                ends: [u32::MAX; 2],
                edge: u32::MAX,
                faces: [tf[i as usize], tf[j as usize]],
                kind: LineKind::Intersection,
            })
        })
        .collect()
}

/// The pieces of `line` as drawn: `hidden` holds its hidden parameter intervals (any order,
/// overlapping or not); what is left of `[0, 1]` is visible. Pieces beyond a finite far plane
/// are dropped; pieces of zero length are dropped.
#[must_use]
pub fn pieces(view: &View<'_>, line: &Line, hidden: &mut [(f64, f64)]) -> Vec<LineSegment> {
    let mut out = Vec::new();
    pieces_into(view, line, hidden, &mut out);
    out
}

/// [`pieces`], appended to `out` (`hidden` is left sorted and merged in its prefix).
pub fn pieces_into(
    view: &View<'_>,
    line: &Line,
    hidden: &mut [(f64, f64)],
    out: &mut Vec<LineSegment>,
) {
    hidden.sort_by(|x, y| x.0.total_cmp(&y.0));
    // Merge in place: the first `m` entries are the clamped, disjoint hidden intervals.
    let mut m = 0usize;
    for k in 0..hidden.len() {
        let (lo, hi) = (hidden[k].0.max(0.0), hidden[k].1.min(1.0));
        if hi <= lo {
            continue;
        }
        if m > 0 && lo <= hidden[m - 1].1 {
            hidden[m - 1].1 = hidden[m - 1].1.max(hi);
        } else {
            hidden[m] = (lo, hi);
            m += 1;
        }
    }
    let merged = &hidden[..m];
    // Cut points with the visibility after each: 0 (visible), then each interval's ends
    // (hidden from its start, visible from its end), then 1.
    let cut = |k: usize| -> (f64, bool) {
        if k == 0 {
            (0.0, true)
        } else if k > 2 * m {
            (1.0, true)
        } else {
            let (lo, hi) = merged[(k - 1) / 2];
            if k % 2 == 1 { (lo, false) } else { (hi, true) }
        }
    };
    let far = view.camera().far();
    let depth = |t: f64| -line.at(t).z;
    let first = out.len();
    for k in 0..=2 * m {
        let ((t0, vis), (t1, _)) = (cut(k), cut(k + 1));
        if t1 <= t0 {
            continue;
        }
        // Keep what is within the far plane.
        let (mut s0, mut s1) = (t0, t1);
        if far.is_finite() {
            let (d0, d1) = (depth(t0), depth(t1));
            if d0 > far && d1 > far {
                continue;
            }
            if d0 > far || d1 > far {
                let tf = t0 + (t1 - t0) * (far - d0) / (d1 - d0);
                if d0 > far {
                    s0 = tf;
                } else {
                    s1 = tf;
                }
            }
        }
        let (qa, qb) = (line.at(s0), line.at(s1));
        let (pa, pb) = (view.project(qa), view.project(qb));
        if pa == pb {
            continue;
        }
        // Neighbouring pieces of one visibility are one piece.
        if out.len() > first
            && let Some(last) = out.last_mut()
            && last.visible == vis
            && last.b == pa
        {
            last.b = pb;
            last.depth[1] = -qb.z;
            continue;
        }
        out.push(LineSegment {
            a: pa,
            b: pb,
            depth: [-qa.z, -qb.z],
            edge: line.edge,
            faces: line.faces,
            kind: line.kind,
            visible: vis,
        });
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hidden_intervals_cut_a_line_into_alternating_pieces() {
        let shot = testkit::scenes::cornell_box(64, 64);
        let view = shot.view().unwrap();
        let lines = edge_lines(&view, &EdgeSelection::All);
        let l = lines[0];
        let mut hidden = vec![(0.6, 0.8), (0.2, 0.3), (0.25, 0.4)];
        let p = pieces(&view, &l, &mut hidden);
        let vis: Vec<bool> = p.iter().map(|s| s.visible).collect();
        assert_eq!(vis, [true, false, true, false, true]);
        assert_eq!(p[0].a, view.project(l.a));
        assert_eq!(p[4].b, view.project(l.b));
        for w in p.windows(2) {
            assert_eq!(w[0].b, w[1].a);
        }
    }
}
