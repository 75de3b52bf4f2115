//! The O-buffer (the seed's object buffer, after the A-buffer of Carpenter 1984): per pixel,
//! every surface along the pixel ray — depth, face id, triangle, facing — in depth order.
//!
//! Fragments come from the view's clipped, set-up screen triangles with the z-buffer's
//! pixel-centre, top-left and snapping rules and its `[near, far]` test; each pixel's list is
//! sorted nearest first, ties to the smaller triangle index, so the first entry of every list
//! is exactly the z-buffer's visible set ([`OBuffer`] as a hidden-surface method). Along a
//! ray through a closed mesh the surfaces alternate between front and back faces, so a closed
//! mesh gives every pixel an even count. Two uses of the seed are built on the lists:
//! transparency (composited front to back by the runner with shading-local, over
//! [`OBufferLists::layer`]), and boolean operations of closed objects ([`OBufferCsg`]): the
//! in/out intervals of the two operands along each ray, from the facing of their surfaces,
//! combined by the operation; the first surface where the result is entered is visible. The
//! same intervals from ray casting's list of every hit along the ray ([`RayCastCsg`]) is the
//! independent check. Memory is O(fragments); [`OBufferLists::build`] refuses, with the size
//! it would need, to build lists over a cap. Cost: O(fragments log depth) in parallel over
//! bands of rows; the result does not depend on the thread count. Degenerate input:
//! triangles with no centre inside give no fragment.

use rayon::prelude::*;

use raster_core::visible::NO_TRIANGLE;
use raster_core::{
    BACKGROUND, Buffer, Csg, Domain, HiddenSurface, RasterTriangle, Rendered, Report, Requirement,
    Scene, View, VisibleSet,
};

use raster_core::bands::clamp_depth;
use raster_core::bands::{BAND, Bins, render_bands};

/// One surface along a pixel ray.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Entry {
    /// Nearness at the pixel centre (larger is nearer: [`View::nearness_range`]).
    pub nearness: f64,
    /// Scene triangle.
    pub triangle: u32,
    /// Face id.
    pub face: u32,
    /// True when the triangle faces the eye.
    pub front: bool,
}

/// Sort key: nearest first, then the smaller triangle.
#[inline]
fn order(a: &Entry, b: &Entry) -> std::cmp::Ordering {
    b.nearness
        .total_cmp(&a.nearness)
        .then(a.triangle.cmp(&b.triangle))
}

/// The O-buffer's lists would not fit the memory cap.
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
#[error("O-buffer: {entries} surfaces need {needed} bytes, over the cap of {cap} bytes")]
pub struct OBufferError {
    /// Fragments.
    pub entries: u64,
    /// Bytes the lists would need.
    pub needed: u64,
    /// The cap.
    pub cap: u64,
}

/// The default cap on the lists: 2 GiB.
pub const DEFAULT_CAP: u64 = 2 << 30;

/// Per triangle of `tris`, whether its scene triangle faces the eye.
pub(crate) fn facing(view: &View<'_>, tris: &[RasterTriangle]) -> Vec<bool> {
    tris.par_iter()
        .map(|t| !view.is_back_facing(&view.triangle(t.triangle)))
        .collect()
}

/// Calls `f(pixel index in band, entry)` for every fragment of band `b`.
fn band_fragments(
    tris: &[RasterTriangle],
    front: &[bool],
    bins: &Bins,
    b: usize,
    (y_lo, y_hi, width): (u32, u32, u32),
    (kmin, kmax): (f64, f64),
    mut f: impl FnMut(usize, Entry),
) {
    for &i in bins.band(b) {
        let t = &tris[i as usize];
        t.for_each_pixel(y_lo, y_hi, |x, y| {
            let k = t.nearness.at_centre(x, y);
            if k >= kmin && k <= kmax {
                f(
                    ((y - y_lo) * width + x) as usize,
                    Entry {
                        nearness: k,
                        triangle: t.triangle,
                        face: t.face,
                        front: front[i as usize],
                    },
                );
            }
        });
    }
}

/// Per-pixel lists of one band, sorted: `start[p]..start[p + 1]` in `entries`.
pub(crate) fn band_lists(
    tris: &[RasterTriangle],
    front: &[bool],
    bins: &Bins,
    b: usize,
    geom: (u32, u32, u32),
    range: (f64, f64),
) -> (Vec<u32>, Vec<Entry>) {
    let n = ((geom.1 - geom.0) * geom.2) as usize;
    let mut start = vec![0u32; n + 1];
    band_fragments(tris, front, bins, b, geom, range, |p, _| start[p + 1] += 1);
    for p in 0..n {
        start[p + 1] += start[p];
    }
    let mut fill = start.clone();
    let blank = Entry {
        nearness: 0.0,
        triangle: NO_TRIANGLE,
        face: BACKGROUND,
        front: false,
    };
    let mut entries = vec![blank; start[n] as usize];
    band_fragments(tris, front, bins, b, geom, range, |p, e| {
        entries[fill[p] as usize] = e;
        fill[p] += 1;
    });
    for p in 0..n {
        entries[start[p] as usize..start[p + 1] as usize].sort_unstable_by(order);
    }
    (start, entries)
}

/// The O-buffer as a hidden-surface method: the nearest entry of every list.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct OBuffer;

#[derive(Debug, Clone, Copy, Default)]
struct Counts {
    entries: u64,
    deepest: u64,
    odd: u64,
}

// Not declared with `raster_core::counters!`: `deepest` is a maximum, not a sum.
impl std::ops::AddAssign for Counts {
    fn add_assign(&mut self, o: Counts) {
        self.entries += o.entries;
        self.deepest = self.deepest.max(o.deepest);
        self.odd += o.odd;
    }
}

impl HiddenSurface for OBuffer {
    fn name(&self) -> &'static str {
        "obuffer"
    }

    fn render(&self, view: &View<'_>) -> Rendered {
        let h = view.height();
        let (tris, prep) = view.raster_triangles();
        let front = facing(view, &tris);
        let bins = Bins::new(&tris, h);
        let range = view.nearness_range();
        let (visible, c) = render_bands(view, |b, out| {
            let geom = (out.y0, (out.y0 + BAND).min(h), out.width);
            let (start, entries) = band_lists(&tris, &front, &bins, b, geom, range);
            let mut c = Counts::default();
            for p in 0..start.len() - 1 {
                let list = &entries[start[p] as usize..start[p + 1] as usize];
                c.entries += list.len() as u64;
                c.deepest = c.deepest.max(list.len() as u64);
                c.odd += (list.len() % 2) as u64;
                if let Some(e) = list.first() {
                    let (x, y) = (p as u32 % out.width, out.y0 + p as u32 / out.width);
                    out.put(x, y, e.triangle, e.nearness);
                }
            }
            c
        });
        let mut report = Report::default();
        report.add("raster_triangles", prep.raster_triangles);
        report.add("entries", c.entries);
        report.add("deepest_list", c.deepest);
        report.add("pixels_with_odd_count", c.odd);
        Rendered { visible, report }
    }
}

/// Every pixel's list, for the uses that need all of them.
#[derive(Debug, Clone)]
pub struct OBufferLists {
    width: u32,
    height: u32,
    start: Vec<u64>,
    entries: Vec<Entry>,
}

impl OBufferLists {
    /// Builds the lists of `view`; refuses when they would take more than `cap` bytes.
    ///
    /// # Errors
    /// [`OBufferError`] when the lists would take more than `cap` bytes.
    pub fn build(view: &View<'_>, cap: u64) -> Result<Self, OBufferError> {
        let (w, h) = (view.width(), view.height());
        let (tris, _) = view.raster_triangles();
        let front = facing(view, &tris);
        let bins = Bins::new(&tris, h);
        let range = view.nearness_range();
        let bands = h.div_ceil(BAND) as usize;
        // Count first, so nothing large is allocated over the cap.
        let total: u64 = (0..bands)
            .into_par_iter()
            .map(|b| {
                let y0 = b as u32 * BAND;
                let mut n = 0u64;
                band_fragments(
                    &tris,
                    &front,
                    &bins,
                    b,
                    (y0, (y0 + BAND).min(h), w),
                    range,
                    |_, _| n += 1,
                );
                n
            })
            .sum();
        let needed =
            total * std::mem::size_of::<Entry>() as u64 + (u64::from(w) * u64::from(h) + 1) * 8;
        if needed > cap {
            return Err(OBufferError {
                entries: total,
                needed,
                cap,
            });
        }
        let per_band: Vec<(Vec<u32>, Vec<Entry>)> = (0..bands)
            .into_par_iter()
            .map(|b| {
                let y0 = b as u32 * BAND;
                band_lists(&tris, &front, &bins, b, (y0, (y0 + BAND).min(h), w), range)
            })
            .collect();
        let mut start = Vec::with_capacity((w * h) as usize + 1);
        let mut entries = Vec::with_capacity(total as usize);
        for (s, e) in per_band {
            let base = entries.len() as u64;
            start.extend(s[..s.len() - 1].iter().map(|&x| base + u64::from(x)));
            entries.extend(e);
        }
        start.push(entries.len() as u64);
        Ok(Self {
            width: w,
            height: h,
            start,
            entries,
        })
    }

    /// The list of pixel `(x, y)`, nearest first.
    #[must_use]
    pub fn pixel(&self, x: u32, y: u32) -> &[Entry] {
        let p = (y * self.width + x) as usize;
        &self.entries[self.start[p] as usize..self.start[p + 1] as usize]
    }

    /// Total number of entries.
    #[must_use]
    pub fn len(&self) -> usize {
        self.entries.len()
    }

    /// True when no pixel sees anything.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.entries.is_empty()
    }

    /// The longest list.
    #[must_use]
    pub fn depth_complexity(&self) -> usize {
        self.start
            .windows(2)
            .map(|w| (w[1] - w[0]) as usize)
            .max()
            .unwrap_or(0)
    }

    /// Layer `k` of every pixel as a visible set: the `k`-th surface along each ray (the
    /// first layer is the visible set), BACKGROUND where a list is shorter.
    ///
    /// # Panics
    /// Never for a view of the lists' size (the buffers are made at that size).
    #[must_use]
    pub fn layer(&self, view: &View<'_>, k: usize) -> VisibleSet {
        let (w, h) = (self.width, self.height);
        let pick = |x: u32, y: u32| self.pixel(x, y).get(k).copied();
        let ids = Buffer::par_from_fn(w, h, |x, y| pick(x, y).map_or(BACKGROUND, |e| e.face));
        let depth = Buffer::par_from_fn(w, h, |x, y| {
            pick(x, y).map_or(f32::INFINITY, |e| {
                clamp_depth(view.nearness_to_depth(e.nearness))
            })
        });
        let tris = Buffer::par_from_fn(w, h, |x, y| pick(x, y).map_or(NO_TRIANGLE, |e| e.triangle));
        VisibleSet::from_parts(ids, depth)
            .and_then(|v| v.with_triangles(tris))
            .expect("same size")
    }
}

/// The first surface where `csg` is entered along a ray whose surfaces are `hits` (nearest
/// first: depth key, an id the caller chooses, object, whether it faces the ray's origin):
/// its key and id, or None. An operand whose first surface along the ray faces away is one
/// the ray starts inside; a surface sets its operand's state by its facing (entering through
/// a front face, leaving through a back face), so a ray meeting both triangles at a shared
/// edge counts once.
pub fn csg_first(
    csg: Csg,
    hits: impl Iterator<Item = (f64, u32, u32, bool)> + Clone,
) -> Option<(f64, u32)> {
    let starts_inside = |obj: u32| hits.clone().find(|h| h.2 == obj).is_some_and(|h| !h.3);
    let (mut a, mut b) = (starts_inside(csg.a), starts_inside(csg.b));
    let mut inside = csg.op.apply(a, b);
    for (key, face, obj, front) in hits {
        if obj == csg.a {
            a = front;
        } else if obj == csg.b {
            b = front;
        } else {
            continue;
        }
        let now = csg.op.apply(a, b);
        if now && !inside {
            return Some((key, face));
        }
        inside = now;
    }
    None
}

/// The domain of the boolean operation methods: a scene with a boolean operation of two
/// closed, outward objects.
const CSG_DOMAIN: Domain = Domain(&[Requirement::CsgOfClosedObjects]);

/// The visible set of the scene's boolean operation, from the O-buffer's intervals: per
/// pixel, the nearer of the first surface where the operation is entered and the nearest
/// surface of the other objects.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct OBufferCsg;

fn object_of_faces(scene: &Scene) -> Vec<u32> {
    scene.faces().iter().map(|f| f.object).collect()
}

impl HiddenSurface for OBufferCsg {
    fn name(&self) -> &'static str {
        "obuffer-csg"
    }

    fn domain(&self) -> Domain {
        CSG_DOMAIN
    }

    fn render(&self, view: &View<'_>) -> Rendered {
        let Some(csg) = view.scene().csg() else {
            // Outside the domain (`render_checked` refuses it): the plain O-buffer, which is
            // not this method, and the report says so.
            let mut r = OBuffer.render(view);
            r.report.add(Report::FALLBACK, 1);
            return r;
        };
        let objects = object_of_faces(view.scene());
        let h = view.height();
        let (tris, _) = view.raster_triangles();
        let front = facing(view, &tris);
        let bins = Bins::new(&tris, h);
        let range = view.nearness_range();
        let (visible, entries) = render_bands(view, |b, out| {
            let geom = (out.y0, (out.y0 + BAND).min(h), out.width);
            let (start, entries) = band_lists(&tris, &front, &bins, b, geom, range);
            for p in 0..start.len() - 1 {
                let list = &entries[start[p] as usize..start[p + 1] as usize];
                let other = list.iter().find(|e| {
                    objects[e.face as usize] != csg.a && objects[e.face as usize] != csg.b
                });
                let surf = csg_first(
                    csg,
                    list.iter()
                        .map(|e| (e.nearness, e.triangle, objects[e.face as usize], e.front)),
                );
                let best = match (other, surf) {
                    (Some(o), Some((k, t)))
                        if k > o.nearness || (k == o.nearness && t < o.triangle) =>
                    {
                        Some((t, k))
                    }
                    (Some(o), _) => Some((o.triangle, o.nearness)),
                    (None, s) => s.map(|(k, t)| (t, k)),
                };
                if let Some((t, k)) = best {
                    let (x, y) = (p as u32 % out.width, out.y0 + p as u32 / out.width);
                    out.put(x, y, t, k);
                }
            }
            entries.len() as u64
        });
        let mut report = Report::default();
        report.add("entries", entries);
        Rendered { visible, report }
    }
}

/// The visible set of the scene's boolean operation from ray casting's lists of every hit
/// along each pixel ray (the independent check of [`OBufferCsg`]).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct RayCastCsg;

impl HiddenSurface for RayCastCsg {
    fn name(&self) -> &'static str {
        "raycast-csg"
    }

    fn domain(&self) -> Domain {
        CSG_DOMAIN
    }

    fn render(&self, view: &View<'_>) -> Rendered {
        let Some(csg) = view.scene().csg() else {
            // Outside the domain (`render_checked` refuses it): plain ray casting, which is
            // not this method, and the report says so.
            let mut r = crate::raycast::RayCast.render(view);
            r.report.add(Report::FALLBACK, 1);
            return r;
        };
        let objects = object_of_faces(view.scene());
        let bvh = view.bvh();
        let (near, far) = (view.camera().near(), view.camera().far());
        let (w, h) = (view.width(), view.height());
        let (visible, hits) = render_bands(view, |_, out| {
            let mut n = 0u64;
            let mut list: Vec<(f64, u32, u32, bool)> = Vec::new();
            for y in out.y0..(out.y0 + BAND).min(h) {
                for x in 0..w {
                    let (o, d) = view.pixel_ray(x, y);
                    list.clear();
                    bvh.all_hits(o, d, near, far, |hit| {
                        let v = view.triangle(hit.triangle);
                        let nrm = (v[1] - v[0]).cross(v[2] - v[0]);
                        // (t, triangle, object, faces the origin)
                        list.push((
                            hit.t,
                            hit.triangle,
                            objects[hit.face as usize],
                            nrm.dot(d) < 0.0,
                        ));
                    });
                    n += list.len() as u64;
                    list.sort_unstable_by(|p, q| p.0.total_cmp(&q.0).then(p.1.cmp(&q.1)));
                    let other = list.iter().find(|e| e.2 != csg.a && e.2 != csg.b);
                    let surf = csg_first(csg, list.iter().copied());
                    let best = match (other, surf) {
                        (Some(o), Some((t, tri))) if t < o.0 || (t == o.0 && tri < o.1) => {
                            Some((tri, t))
                        }
                        (Some(o), _) => Some((o.1, o.0)),
                        (None, s) => s.map(|(t, tri)| (tri, t)),
                    };
                    if let Some((tri, t)) = best {
                        out.put(
                            x,
                            y,
                            tri,
                            if view.camera().is_perspective() {
                                1.0 / t
                            } else {
                                -t
                            },
                        );
                    }
                }
            }
            n
        });
        let mut report = Report::default();
        report.add("hits", hits);
        Rendered { visible, report }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::zbuffer::ZBuffer;

    #[test]
    fn nearest_entries_are_the_zbuffer_and_closed_meshes_give_even_counts() {
        for case in testkit::scenes::suite(72, 56) {
            let view = case.shot.view().unwrap();
            let z = ZBuffer {
                cull_backfaces: false,
                ..ZBuffer::default()
            }
            .render(&view);
            let o = OBuffer.render(&view);
            assert_eq!(o.visible, z.visible, "{}", case.name);
            let lists = OBufferLists::build(&view, DEFAULT_CAP).unwrap();
            assert_eq!(lists.layer(&view, 0), z.visible);
            let traits = case.shot.scene.traits();
            if traits.closed && traits.oriented {
                // Every centre off the silhouette edges is crossed an even number of times;
                // the near plane does not cut these scenes.
                assert_eq!(
                    o.report.get("pixels_with_odd_count"),
                    Some(0),
                    "{}",
                    case.name
                );
            }
        }
    }

    /// Without a boolean operation the CSG methods refuse (`render_checked`); rendered
    /// anyway they report the fallback to the plain method, and with one they never do.
    #[test]
    fn csg_methods_refuse_or_report_a_scene_without_csg() {
        let plain = testkit::scenes::cornell_box(48, 36);
        let view = plain.view().unwrap();
        let with = testkit::scenes::csg_pair(raster_core::CsgOp::Difference, 48, 36);
        let csg_view = with.view().unwrap();
        for m in [&OBufferCsg as &dyn HiddenSurface, &RayCastCsg] {
            assert!(m.render_checked(&view).is_err(), "{}", m.name());
            assert!(m.render(&view).report.fell_back(), "{}", m.name());
            let r = m.render_checked(&csg_view).unwrap();
            assert!(!r.report.fell_back(), "{}: {}", m.name(), r.report);
        }
    }

    #[test]
    fn the_memory_cap_is_a_clear_error() {
        let shot = testkit::scenes::cornell_box(64, 64);
        let view = shot.view().unwrap();
        let e = OBufferLists::build(&view, 1000).unwrap_err();
        assert!(e.needed > 1000 && e.entries > 0);
        assert!(e.to_string().starts_with("O-buffer: "), "{e}");
    }

    #[test]
    fn boolean_operations_agree_between_the_obuffer_and_ray_casting() {
        for op in [
            raster_core::CsgOp::Union,
            raster_core::CsgOp::Intersection,
            raster_core::CsgOp::Difference,
        ] {
            let shot = testkit::scenes::csg_pair(op, 96, 80);
            let view = shot.view().unwrap();
            let a = OBufferCsg.render_checked(&view).unwrap();
            let b = RayCastCsg.render_checked(&view).unwrap();
            let cmp = a.visible.compare(&b.visible, &view);
            assert_eq!(
                cmp.mismatches,
                0,
                "{op:?}: {:?}",
                &cmp.mismatch_positions[..cmp.mismatch_positions.len().min(5)]
            );
            // The operation changes what is seen.
            let plain = OBuffer.render(&view).visible;
            assert!(
                plain.compare(&a.visible, &view).mismatches > 0 || op == raster_core::CsgOp::Union,
                "{op:?}"
            );
        }
    }
}
