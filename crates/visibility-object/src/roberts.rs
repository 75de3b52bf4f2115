//! Roberts' hidden-line method (Roberts 1963, "Machine perception of three-dimensional
//! solids"): for scenes of convex volumes, every edge is tested against every volume, and
//! the part of the edge that the volume hides is computed exactly as an interval of the
//! edge's parameter.
//!
//! An edge whose two faces both face away from the eye is hidden by its own volume (Roberts'
//! first step, the plane test). Every other edge is tested against the other volumes. A point
//! `p` of the edge is hidden by a convex volume V when the segment from `p` to the eye passes
//! through V's interior; the points of the triangle (edge, eye) inside V form a convex polygon
//! (the triangle clipped by V's face planes, Sutherland and Hodgman), and the hidden points are
//! its projection from the eye onto the edge: an interval, from the polygon's vertices'
//! barycentric coordinates. In an orthographic view the triangle is the strip swept from the
//! edge towards the eye. A bounding-volume prefilter rejects most pairs before that (the
//! seed's criterion: disjoint bounds, no hiding): the volume entirely behind the edge (depth
//! intervals), disjoint image rectangles, disjoint 8-DOPs in the image, and the volume's
//! bounding sphere away from the triangle; counters say how many pairs each rejected.
//!
//! Domain: closed, convex objects that do not intersect, beyond the near plane (a clear
//! [`raster_core::DomainError`] outside it). Cost: O(e v) pairs for e edges and v volumes,
//! each O(f) clipping planes when not rejected. Ties and degenerate input: a volume that only
//! touches the triangle (a clipped polygon of no area) hides nothing; edges seen end-on have
//! no length in the image and are dropped.

use glam::{DVec2, DVec3};
use rayon::prelude::*;

use raster_core::{
    Domain, Dop8, EdgeSelection, HiddenLine, Interval, Plane, Rect, RenderedLines, Report,
    Requirement, Side, Sphere, View, VisibleLines,
};

use crate::lines::{Line, edge_lines, pieces};

/// Roberts' hidden lines.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Roberts {
    /// Which edges to draw.
    pub edges: EdgeSelection,
}

/// A convex volume of the scene with its bounds in the view.
struct Volume {
    planes: Vec<Plane>,
    depth: Interval,
    rect: Rect,
    dop: Dop8,
    sphere: Sphere,
    zmax: f64,
}

raster_core::counters! {
    /// Counters of one render.
    #[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
    struct Counts {
        edges: u64,
        back_edges: u64,
        pairs: u64,
        rejected: [u64; 4],
        exact: u64,
        hiding: u64,
    }
}

/// Sutherland–Hodgman: keeps the part of `poly` where `plane.distance <= 0`.
fn clip_inside(poly: &mut Vec<DVec3>, plane: &Plane, tmp: &mut Vec<DVec3>) {
    tmp.clear();
    let n = poly.len();
    for i in 0..n {
        let (p, q) = (poly[i], poly[(i + 1) % n]);
        let (dp, dq) = (plane.distance(p), plane.distance(q));
        if dp <= 0.0 {
            tmp.push(p);
        }
        if (dp < 0.0 && dq > 0.0) || (dp > 0.0 && dq < 0.0) {
            tmp.push(p + (q - p) * (dp / (dp - dq)));
        }
    }
    std::mem::swap(poly, tmp);
}

/// Distance from `c` to triangle `t` (Ericson 2005, closest point on a triangle).
fn distance_to_triangle(c: DVec3, t: [DVec3; 3]) -> f64 {
    let [a, b, d] = t;
    let (ab, ad, ac) = (b - a, d - a, c - a);
    let (d1, d2) = (ab.dot(ac), ad.dot(ac));
    let closest = if d1 <= 0.0 && d2 <= 0.0 {
        a
    } else {
        let bc = c - b;
        let (d3, d4) = (ab.dot(bc), ad.dot(bc));
        if d3 >= 0.0 && d4 <= d3 {
            b
        } else {
            let vc = d1 * d4 - d3 * d2;
            if vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0 {
                a + ab * (d1 / (d1 - d3))
            } else {
                let dc = c - d;
                let (d5, d6) = (ab.dot(dc), ad.dot(dc));
                if d6 >= 0.0 && d5 <= d6 {
                    d
                } else {
                    let vb = d5 * d2 - d1 * d6;
                    if vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0 {
                        a + ad * (d2 / (d2 - d6))
                    } else {
                        let va = d3 * d6 - d5 * d4;
                        if va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0 {
                            b + (d - b) * ((d4 - d3) / ((d4 - d3) + (d5 - d6)))
                        } else {
                            let den = 1.0 / (va + vb + vc);
                            a + ab * (vb * den) + ad * (vc * den)
                        }
                    }
                }
            }
        }
    };
    (c - closest).length()
}

impl Roberts {
    fn volumes(view: &View<'_>) -> Vec<Volume> {
        let scene = view.scene();
        let vp = view.view_positions();
        scene
            .objects()
            .par_iter()
            .map(|o| {
                let faces = o.first_face..o.first_face + o.face_count;
                let planes: Vec<Plane> = faces
                    .clone()
                    .filter_map(|f| view.face_polygon(f).plane())
                    .collect();
                let mut verts: Vec<u32> = faces
                    .flat_map(|f| scene.face_vertices(f).iter().copied())
                    .collect();
                verts.sort_unstable();
                verts.dedup();
                let pts: Vec<DVec3> = verts.iter().map(|&v| vp[v as usize]).collect();
                let proj: Vec<DVec2> = pts.iter().map(|&p| view.project(p)).collect();
                Volume {
                    planes,
                    depth: Interval::of(pts.iter().map(|p| -p.z)),
                    rect: Rect::of(proj.iter().copied()),
                    dop: Dop8::of(proj.iter().copied()),
                    sphere: Sphere::of(&pts).unwrap_or(Sphere {
                        centre: DVec3::ZERO,
                        radius: f64::INFINITY,
                    }),
                    zmax: pts.iter().map(|p| p.z).fold(f64::NEG_INFINITY, f64::max),
                }
            })
            .collect()
    }

    /// The interval of `line` hidden by `vol`, if any.
    fn hidden_by(view: &View<'_>, line: &Line, vol: &Volume) -> Option<(f64, f64)> {
        let (a, b) = (line.a, line.b);
        let perspective = view.camera().is_perspective();
        let mut poly: Vec<DVec3> = if perspective {
            vec![a, b, DVec3::ZERO]
        } else {
            let reach = (vol.zmax - a.z.min(b.z)).max(0.0) * 2.0 + 1.0;
            let d = DVec3::Z * reach;
            vec![a, b, b + d, a + d]
        };
        let full = raster_core::Polygon {
            face: 0,
            split: false,
            points: poly.clone(),
        }
        .area();
        let mut tmp = Vec::with_capacity(8);
        for pl in &vol.planes {
            clip_inside(&mut poly, pl, &mut tmp);
            if poly.len() < 3 {
                return None;
            }
        }
        let area = raster_core::Polygon {
            face: 0,
            split: false,
            points: poly.clone(),
        }
        .area();
        if area.partial_cmp(&(1e-12 * full)) != Some(std::cmp::Ordering::Greater) {
            return None;
        }
        let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
        let u = b - a;
        for &x in &poly {
            let t = if perspective {
                let (v, w) = (-a, x - a);
                let (d00, d01, d11) = (u.dot(u), u.dot(v), v.dot(v));
                let (d20, d21) = (w.dot(u), w.dot(v));
                let den = d00 * d11 - d01 * d01;
                let beta = (d11 * d20 - d01 * d21) / den;
                let gamma = (d00 * d21 - d01 * d20) / den;
                beta / (1.0 - gamma)
            } else {
                let u2 = u.truncate();
                (x - a).truncate().dot(u2) / u2.length_squared()
            };
            lo = lo.min(t);
            hi = hi.max(t);
        }
        (lo < hi).then_some((lo, hi))
    }
}

impl HiddenLine for Roberts {
    fn name(&self) -> &'static str {
        "roberts"
    }

    fn domain(&self) -> Domain {
        Domain(&[
            Requirement::ClosedOrientedObjects,
            Requirement::ConvexObjects,
            Requirement::NoIntersectingFaces,
            Requirement::BeyondNearPlane,
        ])
    }

    fn render(&self, view: &View<'_>) -> RenderedLines {
        let scene = view.scene();
        let facing = view.facing();
        let lines = edge_lines(view, &self.edges);
        let vols = Roberts::volumes(view);
        let faces = scene.faces();
        let perspective = view.camera().is_perspective();
        let per_line: Vec<(Vec<raster_core::LineSegment>, Counts)> = lines
            .par_iter()
            .map(|line| {
                let mut c = Counts {
                    edges: 1,
                    ..Counts::default()
                };
                let own = faces[line.faces[0] as usize].object;
                let back =
                    |f: u32| f == raster_core::BACKGROUND || facing[f as usize] == Side::Back;
                if back(line.faces[0]) && back(line.faces[1]) {
                    c.back_edges += 1;
                    return (pieces(view, line, &mut [(0.0, 1.0)]), c);
                }
                let (pa, pb) = (view.project(line.a), view.project(line.b));
                let depth = Interval::of([-line.a.z, -line.b.z]);
                let rect = Rect::of([pa, pb]);
                let dop = Dop8::of([pa, pb]);
                let tri = if perspective {
                    [line.a, line.b, DVec3::ZERO]
                } else {
                    [line.a, line.b, line.b]
                };
                let mut hidden = Vec::new();
                for (o, vol) in vols.iter().enumerate() {
                    if o as u32 == own {
                        continue;
                    }
                    c.pairs += 1;
                    if vol.depth.lo >= depth.hi {
                        c.rejected[0] += 1;
                        continue;
                    }
                    if !vol.rect.overlaps(&rect) {
                        c.rejected[1] += 1;
                        continue;
                    }
                    if !vol.dop.overlaps(&dop) {
                        c.rejected[2] += 1;
                        continue;
                    }
                    if perspective
                        && distance_to_triangle(vol.sphere.centre, tri)
                            > vol.sphere.radius * (1.0 + 1e-12)
                    {
                        c.rejected[3] += 1;
                        continue;
                    }
                    c.exact += 1;
                    if let Some(h) = Roberts::hidden_by(view, line, vol) {
                        c.hiding += 1;
                        hidden.push(h);
                    }
                }
                (pieces(view, line, &mut hidden), c)
            })
            .collect();
        let mut out = VisibleLines::new(view.width(), view.height());
        let mut c = Counts::default();
        for (segs, k) in per_line {
            out.segments.extend(segs);
            c += k;
        }
        let mut report = Report::default();
        report.add("edges", c.edges);
        report.add("back_edges", c.back_edges);
        report.add("volumes", vols.len() as u64);
        report.add("edge_volume_pairs", c.pairs);
        report.add("rejected_by_depth_interval", c.rejected[0]);
        report.add("rejected_by_rectangle", c.rejected[1]);
        report.add("rejected_by_dop8", c.rejected[2]);
        report.add("rejected_by_sphere", c.rejected[3]);
        report.add("exact_tests", c.exact);
        report.add("hiding_pairs", c.hiding);
        RenderedLines { lines: out, report }
    }
}
