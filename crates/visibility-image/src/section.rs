//! Section views from the O-buffer's lists ("retall", the seed's third use of the O-buffer):
//! per pixel, every surface along the ray, those in front of the cutting plane dropped, and
//! the cap where the ray meets the plane inside an object.
//!
//! [`OBufferSection`] renders the *original* scene's view: each pixel's list (the O-buffer's,
//! [`crate::obuffer`]) in depth order; an entry whose point along the pixel ray lies in front
//! of the plane (`normal . x + offset > 0`, the convention of [`raster_core::SectionPlane`])
//! is dropped. Where the ray crosses the plane at a depth `t_p` in `[near, far]`, it is inside
//! a closed, outward object there when the winding number of the object's kept surfaces along
//! the ray, counted from the plane into the kept half-space, is positive (a back face beyond
//! the plane is one the ray leaves it by: the in/out rule of the boolean operations,
//! [`crate::obuffer::csg_first`]; for one shell, the first surface's facing decides; for
//! overlapping shells, their union); inside an open object that the geometric construction
//! capped (its own boundary wholly on one side of the plane), the same count over its
//! surfaces on the other side, the piece that closes with the cap: the removed side where the
//! holes are kept (those surfaces only the O-buffer still holds). The cap is then a
//! candidate at `t_p`. The nearest of the
//! kept surfaces and the caps is visible; equal depths go to the smaller face id. Face ids
//! are those of the geometric construction ([`raster_core::Scene::sectioned`]): its
//! `face_of` for the scene's faces and its caps' ids (the cap polygon that contains the
//! crossing point: labels only; where the caps are is decided here, from the lists), so the
//! two constructions compare pixel for pixel (verify).
//!
//! Cost: the O-buffer's, O(fragments log depth), plus O(depth) per pixel; in parallel over
//! bands of rows, the same for any thread count. Ties and degenerate input: a point within
//! `1e-9` (relative) of the plane counts as on it and is kept, like a vertex on the plane; a
//! ray parallel to the plane crosses it nowhere and makes no cap; a surface the
//! geometric construction removed whole (wholly in front) that a pixel keeps by rounding
//! shows as BACKGROUND, so it is counted as a mismatch, never hidden.

use raster_core::bands::{BAND, Bins, render_face_bands};
use raster_core::{BACKGROUND, Rendered, Report, Sectioned, View};

use crate::obuffer::{band_lists, facing};

/// The section view of [`Sectioned`] from the O-buffer's lists of the original scene.
#[derive(Debug, Clone, Copy)]
pub struct OBufferSection<'a> {
    /// The geometric section: the plane, and the face ids of what is left and of the caps.
    pub sectioned: &'a Sectioned,
}

/// Relative tolerance of "on the plane".
const ON_PLANE: f64 = 1e-9;

impl OBufferSection<'_> {
    /// The visible set of the sectioned scene (ids of [`Sectioned::scene`]) from `view`, a
    /// view of the original scene.
    #[must_use]
    pub fn render(&self, view: &View<'_>) -> Rendered {
        let sec = self.sectioned;
        let scene = view.scene();
        let cam = view.camera();
        let objects: Vec<u32> = scene.faces().iter().map(|f| f.object).collect();
        // Per object: which piece its caps close (None: no cap).
        let mut closes: Vec<Option<bool>> = vec![None; scene.objects().len()];
        for c in &sec.caps {
            closes[c.object as usize] = Some(c.closes_removed);
        }
        // The plane in view space: n_v . q + d_v, for q = R (p - eye).
        let n_v = cam.dir_to_view(sec.plane.normal());
        let d_v = sec.plane.value(cam.eye());
        let scale = sec.plane.normal().length() * cam.eye().length() + sec.plane.offset().abs();
        let n_len = n_v.length();
        let (near, far) = (cam.near(), cam.far());
        let h = view.height();
        let (tris, _) = view.raster_triangles();
        let front = facing(view, &tris);
        let bins = Bins::new(&tris, h);
        let range = view.nearness_range();
        let nearness = |t: f64| if cam.is_perspective() { 1.0 / t } else { -t };
        let (visible, c) = render_face_bands(view, |b, out| {
            let geom = (out.y0, (out.y0 + BAND).min(h), out.width);
            let (start, entries) = band_lists(&tris, &front, &bins, b, geom, range);
            let mut c = Counts::default();
            // Per entry of one list: (depth, side value, tolerance).
            let mut sides: Vec<(f64, f64, f64)> = Vec::new();
            // The objects already tried at one pixel's crossing of the plane.
            let mut seen: Vec<u32> = Vec::new();
            for p in 0..start.len() - 1 {
                let list = &entries[start[p] as usize..start[p + 1] as usize];
                let (x, y) = (p as u32 % out.width, out.y0 + p as u32 / out.width);
                let (o, d) = view.pixel_ray(x, y);
                let s0 = n_v.dot(o) + d_v;
                let ds = n_v.dot(d);
                sides.clear();
                sides.extend(list.iter().map(|e| {
                    let t = view.nearness_to_depth(e.nearness);
                    let q = o + d * t;
                    let tol = ON_PLANE * (n_len * q.length() + scale);
                    (t, n_v.dot(q) + d_v, tol)
                }));
                // The nearest kept surface.
                let mut best: Option<(f64, u32)> = None;
                for (e, &(t, s, tol)) in list.iter().zip(&sides) {
                    if s > tol {
                        c.dropped += 1;
                        continue;
                    }
                    let id = sec.face_of[e.face as usize];
                    best = Some((t, id));
                    break;
                }
                // The caps where the ray crosses the plane.
                if ds != 0.0 {
                    let tp = -s0 / ds;
                    // Along the ray the kept side lies beyond the plane when s decreases.
                    let kept_beyond = ds < 0.0;
                    if tp >= near && tp <= far && best.is_none_or(|(t, _)| tp <= t) {
                        let at = o + d * tp;
                        let world = cam.eye() + cam.dir_to_world(at);
                        seen.clear();
                        for e in list {
                            let obj = objects[e.face as usize];
                            if seen.contains(&obj) {
                                continue;
                            }
                            seen.push(obj);
                            // The piece of the object that its caps close: its surfaces on
                            // that side are counted from the plane outwards.
                            let Some(removed) = closes[obj as usize] else {
                                continue;
                            };
                            let beyond = kept_beyond != removed;
                            if inside_at_plane(list, &sides, &objects, (obj, removed), beyond)
                                && let Some((cap, inside)) = sec.cap_at(obj, world)
                            {
                                c.caps += 1;
                                c.cap_edge_fallbacks += u64::from(!inside);
                                if best.is_none_or(|(t, id)| tp < t || (tp == t && cap < id)) {
                                    best = Some((tp, cap));
                                }
                            }
                        }
                    }
                }
                if let Some((t, id)) = best
                    && id != BACKGROUND
                {
                    out.put(x, y, id, nearness(t));
                }
            }
            c.entries += entries.len() as u64;
            c
        });
        let mut report = Report::default();
        report.add("entries", c.entries);
        report.add("dropped_in_front", c.dropped);
        report.add("cap_candidates", c.caps);
        report.add("cap_edge_fallbacks", c.cap_edge_fallbacks);
        Rendered { visible, report }
    }
}

/// Whether the ray is inside object `obj.0` where it meets the plane: the winding number of
/// the object's surfaces on one side of the plane (the removed side where `obj.1`, else the
/// kept side, entries on the plane included), counted from the plane outwards along the ray,
/// is positive. On a side beyond the plane (`beyond`) a back face is one the ray leaves the
/// object by (+1) and a front face one it enters by (-1); on a side before it, counted from
/// the eye, the reverse. For one closed shell this is the first surface's facing; for shells
/// that overlap it is their union.
fn inside_at_plane(
    list: &[crate::obuffer::Entry],
    sides: &[(f64, f64, f64)],
    objects: &[u32],
    (obj, removed): (u32, bool),
    beyond: bool,
) -> bool {
    let winding: i64 = list
        .iter()
        .zip(sides)
        .filter(|(e, (_, s, tol))| objects[e.face as usize] == obj && (s > tol) == removed)
        .map(|(e, _)| if e.front != beyond { 1 } else { -1 })
        .sum();
    winding > 0
}

raster_core::counters! {
    /// Counters of one band, summed.
    #[derive(Debug, Clone, Copy, Default)]
    struct Counts {
        entries: u64,
        dropped: u64,
        caps: u64,
        /// Cap pixels whose plane point no cap polygon holds (at a cap's edge, within
        /// rounding), given the object's first cap.
        cap_edge_fallbacks: u64,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::zbuffer::ZBuffer;
    use glam::DVec3;
    use raster_core::{HiddenSurface, SectionPlane, Shot, default_cap_material};

    /// The O-buffer's per-pixel section of the original scene and the z-buffer (and ray
    /// casting) on the geometrically sectioned scene: `(mismatches, cap pixels)`.
    fn agreement(shot: &Shot, plane: &SectionPlane) -> Option<(u64, u64)> {
        // Only a plane that leaves nothing, or a refused cap with a hole (listed by the
        // caller), goes untested.
        let sec = match shot.scene.sectioned(plane, &default_cap_material()) {
            Ok(sec) => sec,
            Err(raster_core::SectionError::Scene(_)) => return Some((0, 0)),
            Err(raster_core::SectionError::CapWithHole { .. }) => return None,
            Err(e) => panic!("{plane:?}: {e}"),
        };
        // Faces that share an edge share its crossing point: every cut of a closed object
        // closes (a crack would leave a chain open).
        assert_eq!(sec.report.open_chains, 0, "{plane:?}");
        let view = shot.view().unwrap();
        let cut = Shot {
            scene: sec.scene.clone(),
            ..shot.clone()
        };
        let cut_view = cut.view().unwrap();
        let o = OBufferSection { sectioned: &sec }.render(&view);
        let z = ZBuffer {
            cull_backfaces: false,
            ..ZBuffer::default()
        }
        .render(&cut_view);
        let cmp = o.visible.compare(&z.visible, &cut_view);
        let caps: Vec<u32> = sec.caps.iter().map(|c| c.face).collect();
        let cap_px = o
            .visible
            .ids()
            .as_slice()
            .iter()
            .filter(|f| caps.contains(f))
            .count() as u64;
        Some((cmp.mismatches, cap_px))
    }

    #[test]
    fn the_obuffer_section_is_the_zbuffer_of_the_sectioned_scene() {
        let mut any_caps = 0;
        let mut refused: Vec<String> = Vec::new();
        for case in testkit::scenes::suite(64, 48) {
            if case.shot.scene.csg().is_some() {
                continue;
            }
            for (name, plane) in testkit::scenes::section_planes(&case.shot) {
                let Some((m, caps)) = agreement(&case.shot, &plane) else {
                    refused.push(format!("{} {name}", case.name));
                    continue;
                };
                assert_eq!(m, 0, "{} {plane:?}", case.name);
                any_caps += caps;
            }
        }
        assert!(any_caps > 0);
        // Refused as caps with holes: the concave prisms cut through the middle normal to z
        // and obliquely, where the U prism's cut crosses both its arms and has no hole (a
        // defect of the hole test, found here and not yet mended); nothing else.
        assert_eq!(
            refused,
            ["concave-prisms z", "concave-prisms oblique"],
            "refused sections"
        );
    }

    /// A cube `[0, 2]^3` seen along -x in an orthographic view 4 units high on 64 rows (16
    /// pixels a unit, the cap's edges on pixel boundaries), cut by `x = 1`: the cap is the
    /// 2 x 2 square, 32 x 32 pixels, by either construction.
    #[test]
    fn the_cap_of_a_cut_cube_covers_its_analytic_area() {
        let mut b = raster_core::SceneBuilder::new();
        testkit::meshes::add_box(&mut b, glam::Vec3::ZERO, glam::Vec3::splat(2.0), 0);
        let camera = raster_core::Camera::new(
            DVec3::new(10.0, 1.0, 1.0),
            DVec3::new(0.0, 1.0, 1.0),
            DVec3::Y,
            raster_core::Projection::Orthographic { height: 4.0 },
            1.0,
            20.0,
        )
        .unwrap();
        let shot = Shot {
            scene: b.build().unwrap(),
            camera,
            width: 64,
            height: 64,
        };
        let plane = SectionPlane::new(DVec3::X, -1.0).unwrap();
        let sec = shot
            .scene
            .sectioned(&plane, &default_cap_material())
            .unwrap();
        assert_eq!(sec.caps.len(), 1);
        let cap = sec.caps[0].face;
        let o = OBufferSection { sectioned: &sec }.render(&shot.view().unwrap());
        let count =
            |v: &raster_core::VisibleSet| v.ids().as_slice().iter().filter(|&&f| f == cap).count();
        assert_eq!(count(&o.visible), 32 * 32);
        let cut = Shot {
            scene: sec.scene.clone(),
            ..shot.clone()
        };
        let z = ZBuffer::default().render(&cut.view().unwrap());
        assert_eq!(count(&z.visible), 32 * 32);
        assert_eq!(o.visible.ids(), z.visible.ids());
        // At the depth of the plane: 9 units from the eye.
        assert!(
            o.visible
                .depth()
                .as_slice()
                .iter()
                .zip(o.visible.ids().as_slice())
                .all(|(&d, &f)| f != cap || d == 9.0)
        );
    }
}
