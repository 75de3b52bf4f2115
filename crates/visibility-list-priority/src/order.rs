//! What every ordering shares: the viewpoint an order is computed for ([`Eye`]), fragments
//! of source polygons with the rounding scale of their split points, the error-bounded plane
//! side used by every ordering, per-view back-face culling of whole sources, and the step
//! from a world-space order to the screen polygons the painter fills.
//!
//! Plane sides: a vertex is on a plane when its distance lies within the distance's error
//! bound plus the rounding of split points (`SLACK_ULPS` units of roundoff of the fragment's
//! coordinate scale) plus its source's own thickness (zero but for rounding in world space,
//! where faces are kept whole only when exactly planar; up to 1e-7 of the depth in view
//! space, [`View::polygons`]); outside that band the floating-point sign is exact. So a piece
//! never spans the plane that cut it, a polygon never spans its own plane, and what the band
//! calls "on" is far inside the depth tie band (1e-5 of the depth).

use glam::DVec3;
use rayon::prelude::*;

use raster_core::raster::snap_point;
use raster_core::{ClipScratch, FillRule, Plane, Polygon, RasterPolygon, Side, View};

/// Units of roundoff (of a fragment's coordinate scale) that a split point may be off its
/// splitting plane: the crossing point `a + (b - a) t` rounds three times per coordinate,
/// and the distance evaluation adds its own bound.
pub const SLACK_ULPS: f64 = 8.0;

/// The viewpoint an order is computed for, in the space of the polygons.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Eye {
    /// A perspective eye at this point.
    Point(DVec3),
    /// An orthographic eye at infinity in this direction (pointing towards the eye).
    Direction(DVec3),
}

impl Eye {
    /// The eye of `view` in world space.
    #[must_use]
    pub fn world(view: &View<'_>) -> Eye {
        let cam = view.camera();
        if cam.is_perspective() {
            Eye::Point(cam.eye())
        } else {
            Eye::Direction(cam.dir_to_world(DVec3::Z))
        }
    }

    /// The eye of `view` in view space (the origin, or +z at infinity).
    #[must_use]
    pub fn view_space(view: &View<'_>) -> Eye {
        if view.camera().is_perspective() {
            Eye::Point(DVec3::ZERO)
        } else {
            Eye::Direction(DVec3::Z)
        }
    }

    /// The side of `plane` the eye is on: exact for a point eye; for an eye at infinity the
    /// sign of the normal along its direction (wrong only for planes edge-on to within
    /// rounding, whose sides no ray of the view crosses but at a grazing angle).
    #[must_use]
    pub fn side(&self, plane: &Plane) -> Side {
        match *self {
            Eye::Point(p) => plane.side(p),
            Eye::Direction(d) => Side::of(plane.normal.dot(d)),
        }
    }
}

/// A polygon to be ordered: a source polygon or a piece of one.
#[derive(Debug, Clone, PartialEq)]
pub struct PolygonPiece {
    /// The polygon (its face id is the source's).
    pub poly: Polygon,
    /// Index of the source polygon (its plane, its facing).
    pub source: u32,
    /// Coordinate scale of the source: split points are off their plane by a few ulps of it.
    pub scale: f64,
    /// The source's distance from its own plane ([`Plane::thickness`]: rounding for planar
    /// polygons, the non-planarity a view allows for the rest), part of the slack.
    pub thickness: f64,
}

/// The former name of [`PolygonPiece`] (the workspace had three unrelated `Fragment`s).
#[deprecated(since = "0.2.0", note = "renamed `PolygonPiece`")]
pub type Fragment = PolygonPiece;

impl PolygonPiece {
    /// The slack of [`Plane::side_within`] for this fragment's vertices.
    #[must_use]
    #[inline]
    pub fn slack(&self) -> f64 {
        SLACK_ULPS * f64::EPSILON * self.scale + self.thickness
    }

    /// Where the fragment lies against `plane`: every vertex within the slack band is on it.
    #[must_use]
    pub fn classify(&self, plane: &Plane) -> Class {
        classify(&self.poly.points, plane, self.slack())
    }

    /// [`PolygonPiece::classify`] with a filter: `bound` is at least the distance error of every
    /// vertex ([`Plane::distance_error_bound`] over a box holding them), so a distance beyond
    /// it and the slack decides at once; the same result, faster.
    #[must_use]
    #[inline]
    pub fn classify_filtered(&self, plane: &Plane, bound: f64) -> Class {
        let slack = self.slack();
        let e = bound + slack;
        Class::of_sides(self.poly.points.iter().map(|&p| {
            let d = plane.distance(p);
            if d > e {
                Side::Front
            } else if d < -e {
                Side::Back
            } else {
                plane.side_within(p, slack)
            }
        }))
    }

    /// Splits a fragment that [`PolygonPiece::classify`] found spanning `plane` into its front
    /// and back pieces (exact classification of the vertices, canonical crossing points).
    #[must_use]
    pub fn split(&self, plane: &Plane) -> (Option<PolygonPiece>, Option<PolygonPiece>) {
        let piece = |p: Option<Polygon>| {
            p.map(|poly| PolygonPiece {
                poly,
                source: self.source,
                scale: self.scale,
                thickness: self.thickness,
            })
        };
        match self.poly.split(plane) {
            raster_core::Split::Spanning { front, back } => (piece(front), piece(back)),
            raster_core::Split::Front(p) => (piece(Some(p)), None),
            raster_core::Split::Back(p) => (None, piece(Some(p))),
            raster_core::Split::Coplanar(p) => (piece(Some(p)), None),
        }
    }
}

/// Where a polygon lies against a plane.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Class {
    /// Every vertex in front or on, some in front.
    Front,
    /// Every vertex behind or on, some behind.
    Back,
    /// Every vertex on.
    On,
    /// Vertices on both sides.
    Spanning,
}

impl Class {
    /// The class of a set of points from their sides (stops at the first pair of opposite
    /// sides).
    pub fn of_sides(sides: impl IntoIterator<Item = Side>) -> Class {
        Class::join(sides.into_iter().map(|s| match s {
            Side::Front => Class::Front,
            Side::Back => Class::Back,
            Side::On => Class::On,
        }))
    }

    /// The class of a union of parts from theirs (stops at the first spanning part or pair of
    /// opposite parts).
    pub fn join(parts: impl IntoIterator<Item = Class>) -> Class {
        let (mut front, mut back) = (false, false);
        for c in parts {
            match c {
                Class::Front => front = true,
                Class::Back => back = true,
                Class::Spanning => return Class::Spanning,
                Class::On => {}
            }
            if front && back {
                return Class::Spanning;
            }
        }
        match (front, back) {
            (true, false) => Class::Front,
            (false, true) => Class::Back,
            _ => Class::On,
        }
    }
}

/// Classifies `points` against `plane` with `slack` ([`Plane::side_within`]).
#[must_use]
pub fn classify(points: &[DVec3], plane: &Plane, slack: f64) -> Class {
    Class::of_sides(points.iter().map(|&p| plane.side_within(p, slack)))
}

/// Source polygons of a scene with their planes: what the view-independent orderings (BSP
/// tree, octree, clusters) are built from.
#[derive(Debug, Clone)]
pub struct Sources {
    /// World-space polygons ([`raster_core::Scene::polygons`]).
    pub polygons: Vec<Polygon>,
    /// Their planes.
    pub planes: Vec<Plane>,
    /// Object of each.
    pub objects: Vec<u32>,
}

impl Sources {
    /// The sources of `scene`.
    ///
    /// # Panics
    /// Never: [`raster_core::Scene::polygons`] gives only polygons with a plane.
    #[must_use]
    pub fn new(scene: &raster_core::Scene) -> Sources {
        let polygons = scene.polygons();
        let planes = polygons
            .iter()
            .map(|p| p.plane().expect("Scene::polygons has planes"))
            .collect();
        let objects = polygons
            .iter()
            .map(|p| scene.faces()[p.face as usize].object)
            .collect();
        Sources {
            polygons,
            planes,
            objects,
        }
    }

    /// The sources as whole fragments.
    #[must_use]
    pub fn fragments(&self) -> Vec<PolygonPiece> {
        self.polygons
            .iter()
            .enumerate()
            .map(|(i, p)| PolygonPiece {
                poly: p.clone(),
                source: i as u32,
                scale: p.scale(),
                thickness: self.planes[i].thickness,
            })
            .collect()
    }
}

/// World-space fragments in `order` (back to front) set up for painting in `view`, in order
/// (parallel, deterministic): transformed to view space, clipped, snapped, with the nearness
/// plane of their source's plane (a triangle's own, as in the z-buffer). Back faces of
/// objects whose culling is exact ([`View::backface_cullable`], decided exactly on the
/// source's plane) and edge-on fragments are left out. Returns the polygons and the number of
/// back faces left out.
#[must_use]
pub fn raster_order(
    view: &View<'_>,
    order: &[&PolygonPiece],
    sources: &Sources,
) -> (Vec<RasterPolygon>, u64) {
    let cull = view.backface_cullable();
    let cam = view.camera();
    let (w, h) = (view.width(), view.height());
    let out: Vec<Result<RasterPolygon, bool>> = order
        .par_iter()
        .map_init(
            || (ClipScratch::default(), Vec::new()),
            |(scratch, snapped), f| {
                let src = f.source as usize;
                let anchor = sources.planes[src].anchor.map(|a| cam.to_view(a));
                if cull
                    .get(sources.objects[src] as usize)
                    .copied()
                    .unwrap_or(false)
                    && view.anchor_facing(anchor) == Side::Back
                {
                    return Err(true);
                }
                let nearness = view.nearness_plane(anchor).ok_or(false)?;
                let clip = view
                    .clip_polygon(f.poly.points.iter().map(|&p| cam.to_view(p)), true, scratch)
                    .ok_or(false)?;
                snapped.clear();
                snapped.extend(clip.iter().map(|&c| snap_point(view.clip_to_screen(c))));
                RasterPolygon::new(
                    [&snapped[..]],
                    FillRule::NonZero,
                    f.poly.face,
                    nearness,
                    w,
                    h,
                )
                .ok_or(false)
            },
        )
        .collect();
    let culled = out.iter().filter(|r| matches!(r, Err(true))).count() as u64;
    (out.into_iter().filter_map(Result::ok).collect(), culled)
}

/// Paints world-space fragments given back to front in `view` ([`raster_order`], then
/// [`crate::paint::paint_raster`]): the visible set, with a report of `counters` (the
/// structure's), the back faces left out and the painting counters.
#[must_use]
pub fn paint_world(
    view: &View<'_>,
    order: &[&PolygonPiece],
    sources: &Sources,
    paint: crate::paint::Paint,
    counters: &[(&'static str, u64)],
) -> raster_core::Rendered {
    let (fills, culled) = raster_order(view, order, sources);
    let (visible, pc) = crate::paint::paint_raster(view, &fills, paint);
    let mut report = raster_core::Report::default();
    for &(k, v) in counters {
        report.add(k, v);
    }
    report.add("backfaces_culled", culled);
    pc.report(&mut report);
    raster_core::Rendered { visible, report }
}

/// Closes the cracks between pieces of the same source polygon: where a piece was split
/// again, its new vertex lies on an edge that its neighbour piece (across the earlier cut)
/// still has whole: a T-junction, which snapping to the raster grid would open into a crack
/// a pixel centre can fall into. Every vertex of a piece that lies on the interior of an edge
/// of another piece of the same source (to within the rounding of split points) is inserted
/// into that edge, so both pieces carry the same vertices along their shared edges and the
/// top-left rule fills each centre once. Edges on the source's own outline need nothing: a
/// centre that close to a face's edge is an edge tie. O(k^2 m^2) for k pieces of m vertices
/// per source.
pub fn close_t_junctions(fragments: &mut [PolygonPiece]) {
    let mut by_source: Vec<(u32, u32)> = fragments
        .iter()
        .enumerate()
        .filter(|(_, f)| f.poly.split)
        .map(|(i, f)| (f.source, i as u32))
        .collect();
    by_source.sort_unstable();
    let groups: Vec<&[(u32, u32)]> = by_source.chunk_by(|a, b| a.0 == b.0).collect();
    let repaired: Vec<(u32, Vec<DVec3>)> = groups
        .par_iter()
        .filter(|g| g.len() > 1)
        .flat_map_iter(|g| {
            let members: Vec<&PolygonPiece> =
                g.iter().map(|&(_, i)| &fragments[i as usize]).collect();
            let tol = 64.0 * f64::EPSILON * members[0].scale;
            g.iter()
                .enumerate()
                .filter_map(|(k, &(_, i))| {
                    let pts = &members[k].poly.points;
                    let mut out = Vec::with_capacity(pts.len() + 2);
                    let mut grew = false;
                    for e in 0..pts.len() {
                        let (u, v) = (pts[e], pts[(e + 1) % pts.len()]);
                        out.push(u);
                        let d = v - u;
                        let dd = d.length_squared();
                        if dd == 0.0 {
                            continue;
                        }
                        let mut on: Vec<(f64, DVec3)> = members
                            .iter()
                            .enumerate()
                            .filter(|&(j, _)| j != k)
                            .flat_map(|(_, m)| m.poly.points.iter().copied())
                            .filter(|&w| w != u && w != v)
                            .filter_map(|w| {
                                let t = (w - u).dot(d) / dd;
                                let off = (w - u) - d * t;
                                (t > 0.0 && t < 1.0 && off.length() <= tol).then_some((t, w))
                            })
                            .collect();
                        on.sort_by(|a, b| a.0.total_cmp(&b.0));
                        on.dedup_by(|a, b| a.1 == b.1);
                        grew |= !on.is_empty();
                        out.extend(on.into_iter().map(|(_, w)| w));
                    }
                    grew.then_some((i, out))
                })
                .collect::<Vec<_>>()
        })
        .collect();
    for (i, pts) in repaired {
        fragments[i as usize].poly.points = pts;
    }
}

/// The bounding box of the fragments' vertices.
#[must_use]
pub fn bounds(fragments: &[PolygonPiece]) -> (DVec3, DVec3) {
    fragments
        .iter()
        .flat_map(|f| f.poly.points.iter())
        .fold((DVec3::INFINITY, DVec3::NEG_INFINITY), |(lo, hi), &p| {
            (lo.min(p), hi.max(p))
        })
}

/// Total order key of an f64 (`total_cmp` as an integer).
#[must_use]
#[inline]
pub fn ord_key(x: f64) -> u64 {
    let b = x.to_bits();
    if b >> 63 == 1 { !b } else { b | (1 << 63) }
}
