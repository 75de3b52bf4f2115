//! The seed's visibility tests and the one hidden-surface method they make exact: the plane
//! test (the sign of `A x + B y + C z + D` at the eye, for the plane `A x + B y + C z + D = 0`
//! of a face) and the angle test (the angle between the face normal and the direction to the
//! eye, visible below 90 degrees). Both say which way a face faces; neither says whether
//! something else hides it. So they remove hidden surfaces exactly only for closed,
//! consistently oriented objects seen from outside, and then only the object's own back
//! faces; with one closed convex object that is all there is to hide, and [`ConvexBackface`]
//! is exact (its domain, decided from the scene traits: one object, closed, outward, convex,
//! wholly beyond the near plane).
//!
//! The plane test is exact ([`raster_core::View::face_facing`], Shewchuk's `orient3d` on the
//! face's anchor); [`angle_test`] is its floating-point form, the angle to the direction from
//! the face to the eye, reported for use where an angle is wanted (shading, grazing-angle
//! thresholds). The lecture's angle test takes one direction for the whole view, the
//! camera's ([`view_direction_test`]: visible where the normal makes less than 90 degrees
//! with the direction opposite to the view's, the sign of the normal's view-space z, exact by
//! `orient2d`): right for an orthographic view, where every ray has that direction, but
//! under perspective wrong for the faces whose plane passes between the eye and the point
//! where the view direction would put it, which lie towards the edges of a wide view.
//! [`ConvexBackface`] decides by either ([`Facing`], `render --facing plane|angle`) and its
//! report counts the faces on which the two disagree (`facing_disagreements`); only the
//! plane test makes it exact, and verify runs that one. Cost: O(n) for n faces, then one
//! painting of the front faces (they do not overlap: no depth comparison). Ties and
//! degenerate input: an edge-on face (the eye in its plane) is neither front nor back and
//! covers no pixel centre; a degenerate face has no plane and is skipped.

use rayon::prelude::*;

use raster_core::bands::render_face_bands;
use raster_core::predicates::orient2d;
use raster_core::{
    ClipScratch, Domain, HiddenSurface, RasterPolygon, Rendered, Report, Requirement, Side, View,
};

/// The plane test: which side of the plane of face `face` the eye is on (`Front`: the face
/// is seen from the side its normal points to). Exact.
#[must_use]
pub fn plane_test(view: &View<'_>, face: u32) -> Side {
    view.face_facing(face)
}

/// The angle test: the angle (radians) between the normal of face `face` and the direction
/// from the face towards the eye, None for a degenerate face. Below pi/2 the face is seen
/// from its front; the sign agrees with [`plane_test`] except within rounding of pi/2.
#[must_use]
pub fn angle_test(view: &View<'_>, face: u32) -> Option<f64> {
    let poly = view.face_polygon(face);
    let plane = poly.plane()?;
    let towards_eye = if view.camera().is_perspective() {
        -plane.anchor[0]
    } else {
        glam::DVec3::Z
    };
    Some(plane.normal.angle_between(towards_eye))
}

/// The lecture's angle test with one view direction for the whole view: `Front` where the
/// normal of the plane through `anchor` (view space, wound as the face) makes less than 90
/// degrees with the direction opposite to the view's (`+z` in view space), `Back` where more,
/// `On` at exactly 90. Exact (the sign of the normal's z is `orient2d` of the anchor's image
/// along z). The same as [`View::anchor_facing`] for an orthographic view; under perspective
/// it differs for faces seen from their front at a slant towards the edges of a wide view.
#[must_use]
pub fn view_direction_facing(anchor: [glam::DVec3; 3]) -> Side {
    let [a, b, c] = anchor;
    Side::of(orient2d(a.truncate(), b.truncate(), c.truncate()))
}

/// [`view_direction_facing`] of face `face` (`On` for a degenerate face).
#[must_use]
pub fn view_direction_test(view: &View<'_>, face: u32) -> Side {
    view.face_polygon(face)
        .plane()
        .map_or(Side::On, |pl| view_direction_facing(pl.anchor))
}

/// How the back-face stage decides which way a face faces.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Hash)]
pub enum Facing {
    /// The plane test at the eye: exact for every view.
    #[default]
    Plane,
    /// The lecture's angle test with the camera's one view direction
    /// ([`view_direction_facing`]): exact for orthographic views only.
    Angle,
}

/// Back-face removal as a hidden-surface method: exact for one closed, convex, outward
/// object beyond the near plane, where the front faces are exactly what is visible and never
/// overlap one another in the image, when it decides by the plane test ([`Facing::Plane`],
/// the default).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct ConvexBackface {
    /// The test that says which faces are front faces.
    pub facing: Facing,
}

impl HiddenSurface for ConvexBackface {
    fn name(&self) -> &'static str {
        "convex-backface"
    }

    fn domain(&self) -> Domain {
        Domain(&[
            Requirement::SingleObject,
            Requirement::ClosedOrientedObjects,
            Requirement::ConvexObjects,
            Requirement::BeyondNearPlane,
        ])
    }

    fn render(&self, view: &View<'_>) -> Rendered {
        let polys = view.polygons();
        let (w, h) = (view.width(), view.height());
        // (plane test, angle test) of each polygon.
        let both: Vec<(Side, Side)> = polys
            .par_iter()
            .map(|p| {
                p.plane().map_or((Side::On, Side::On), |pl| {
                    (
                        view.anchor_facing(pl.anchor),
                        view_direction_facing(pl.anchor),
                    )
                })
            })
            .collect();
        let disagreements = both.iter().filter(|(p, a)| p != a).count() as u64;
        let sides: Vec<Side> = both
            .iter()
            .map(|&(p, a)| match self.facing {
                Facing::Plane => p,
                Facing::Angle => a,
            })
            .collect();
        let fills: Vec<RasterPolygon> = polys
            .par_iter()
            .zip(&sides)
            .filter(|(_, s)| **s == Side::Front)
            .map_init(ClipScratch::default, |scratch, (p, _)| {
                let sp = view.screen_polygon(p, scratch)?;
                RasterPolygon::from_screen(&sp, w, h)
            })
            .flatten()
            .collect();
        let bins =
            raster_core::bands::Bins::from_rows(fills.iter().map(|r| (r.bbox[1], r.bbox[3])), h);
        let (kmin, kmax) = view.nearness_range();
        let (visible, written) = render_face_bands(view, |b, out| {
            let y_lo = out.y0;
            let y_hi = (y_lo + raster_core::bands::BAND).min(h);
            let mut n = 0u64;
            for &i in bins.band(b) {
                let r = &fills[i as usize];
                r.for_each_pixel(y_lo, y_hi, |x, y| {
                    let k = r.nearness.at_centre(x, y);
                    if k >= kmin && k <= kmax {
                        out.put(x, y, r.face, k);
                        n += 1;
                    }
                });
            }
            n
        });
        let mut report = Report::default();
        report.add("polygons", polys.len() as u64);
        report.add(
            "front_faces",
            sides.iter().filter(|&&s| s == Side::Front).count() as u64,
        );
        report.add(
            "back_faces",
            sides.iter().filter(|&&s| s == Side::Back).count() as u64,
        );
        report.add("pixels_written", written);
        report.add("facing_disagreements", disagreements);
        Rendered { visible, report }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use visibility_image::ZBuffer;

    #[test]
    fn the_plane_and_angle_tests_agree() {
        let shot = testkit::scenes::embedded("platonic_solids", 64, 64).unwrap();
        let view = shot.view().unwrap();
        for f in 0..shot.scene.face_count() as u32 {
            let side = plane_test(&view, f);
            let angle = angle_test(&view, f).unwrap();
            let half = std::f64::consts::FRAC_PI_2;
            match side {
                Side::Front => assert!(angle < half, "{f}: {angle}"),
                Side::Back => assert!(angle > half, "{f}: {angle}"),
                Side::On => assert!((angle - half).abs() < 1e-9),
            }
        }
    }

    #[test]
    fn back_face_removal_is_the_zbuffer_on_one_convex_object() {
        let shot = testkit::scenes::embedded("chamfer_cube", 96, 96).unwrap();
        let view = shot.view().unwrap();
        let m = ConvexBackface::default();
        assert_eq!(m.violation(&view), None, "the chamfered cube is convex");
        let z = ZBuffer::default().render(&view).visible;
        let r = m.render(&view);
        assert_eq!(r.visible.compare(&z, &view).mismatches, 0, "{}", r.report);
        // Outside the domain: several objects.
        let shot = testkit::scenes::embedded("platonic_solids", 64, 64).unwrap();
        let view = shot.view().unwrap();
        assert_eq!(m.violation(&view), Some(Requirement::SingleObject));
    }
}

#[cfg(test)]
mod angle_tests {
    use super::*;
    use visibility_image::ZBuffer;

    /// Under a wide perspective the lecture's angle test (one view direction) misjudges the
    /// slanted face at the view's edge: the report counts it, and back-face removal by that
    /// test loses the face's pixels against the z-buffer, while the plane test's stays exact.
    /// In an orthographic view of the same box the two tests agree on every face.
    #[test]
    fn the_angle_test_with_one_view_direction_fails_at_the_edge_of_a_wide_view() {
        let shot = testkit::scenes::wide_angle_box(96, 96);
        let view = shot.view().unwrap();
        let z = ZBuffer::default().render(&view).visible;
        let plane = ConvexBackface::default();
        assert_eq!(plane.violation(&view), None);
        let p = plane.render(&view);
        assert_eq!(p.visible.compare(&z, &view).mismatches, 0, "{}", p.report);
        let disagree = p.report.get("facing_disagreements").unwrap();
        // The faces the two tests disagree on, counted independently of the method.
        let by_hand = (0..shot.scene.face_count() as u32)
            .filter(|&f| plane_test(&view, f) != view_direction_test(&view, f))
            .count() as u64;
        assert_eq!(disagree, by_hand);
        assert!(disagree >= 1, "{}", p.report);
        let angle = ConvexBackface {
            facing: Facing::Angle,
        }
        .render(&view);
        assert_eq!(angle.report.get("facing_disagreements"), Some(disagree));
        let wrong = angle.visible.compare(&z, &view).mismatches;
        assert!(wrong > 20, "{wrong} pixels: {}", angle.report);
        // Orthographic: every ray has the view direction, and the tests agree.
        let mut ortho = shot.clone();
        ortho.camera = raster_core::Camera::new(
            glam::DVec3::new(-3.4, 0.0, 5.0),
            glam::DVec3::new(-3.4, 0.0, -2.8),
            glam::DVec3::Y,
            raster_core::Projection::Orthographic { height: 3.0 },
            0.5,
            20.0,
        )
        .unwrap();
        let view = ortho.view().unwrap();
        let r = ConvexBackface {
            facing: Facing::Angle,
        }
        .render(&view);
        assert_eq!(r.report.get("facing_disagreements"), Some(0));
        let z = ZBuffer::default().render(&view).visible;
        assert_eq!(r.visible.compare(&z, &view).mismatches, 0);
    }
}
