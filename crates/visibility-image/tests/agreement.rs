//! The z-buffer and both ray casters agree with each other on every scene of the testkit
//! suite, outside the tie band, and the two ray casters agree bit for bit.

use raster_core::HiddenSurface;
use visibility_image::{RayCast, RayCastBrute, ZBuffer};

#[test]
fn all_methods_agree_on_the_suite() {
    for case in testkit::scenes::suite(96, 72) {
        let view = case.shot.view().unwrap();
        let z = ZBuffer::default().render(&view);
        let r = RayCast.render(&view);
        let cmp = z.visible.compare(&r.visible, &view);
        assert_eq!(
            cmp.mismatches,
            0,
            "{}: zbuffer vs raycast at {:?}",
            case.name,
            &cmp.mismatch_positions[..cmp.mismatch_positions.len().min(5)]
        );
        assert!(r.visible.covered() > 0, "{}: nothing visible", case.name);
        if case.shot.scene.triangles().len() < 2000 {
            let b = RayCastBrute.render(&view);
            assert_eq!(b.visible, r.visible, "{}: brute vs bvh", case.name);
        }
        println!("{}: equal {} ties {}", case.name, cmp.equal, cmp.ties());
    }
}

#[test]
fn tile_casting_equals_single_ray_queries() {
    for (shot, name) in [
        (testkit::scenes::embedded("spot", 173, 91).unwrap(), "spot"),
        (testkit::scenes::orthographic(77, 130), "orthographic"),
        (testkit::scenes::near_far_crossing(100, 64), "near-far"),
        (testkit::scenes::edges_through_centres(64, 64), "edges"),
    ] {
        let view = shot.view().unwrap();
        let tiles = RayCast.render(&view).visible;
        let (near, far) = (view.camera().near(), view.camera().far());
        for y in 0..view.height() {
            for x in 0..view.width() {
                let (o, d) = view.pixel_ray(x, y);
                let one = view
                    .bvh()
                    .closest_hit(o, d, near, far)
                    .map_or(raster_core::BACKGROUND, |h| h.face);
                let i = (y * view.width() + x) as usize;
                assert_eq!(tiles.ids().as_slice()[i], one, "{name}: pixel {x},{y}");
            }
        }
    }
}

#[test]
fn backface_culling_is_exact_and_only_where_allowed() {
    let no_cull = ZBuffer {
        cull_backfaces: false,
        ..ZBuffer::default()
    };
    for case in testkit::scenes::suite(96, 72) {
        let view = case.shot.view().unwrap();
        let culled = ZBuffer::default().render(&view);
        let full = no_cull.render(&view);
        let cmp = culled.visible.compare(&full.visible, &view);
        assert_eq!(cmp.mismatches, 0, "{}", case.name);
        let n = culled.report.get("backfaces_culled").unwrap();
        // Culling happens exactly where some object allows it (closed, outward, beyond near).
        let cullable = view.backface_cullable().iter().any(|&c| c);
        assert_eq!(
            n > 0,
            cullable,
            "{}: culled {n}, cullable {cullable}",
            case.name
        );
        assert_eq!(full.report.get("backfaces_culled"), Some(0));
        assert!(
            culled.report.get("fragments") < full.report.get("fragments") || !cullable,
            "{}",
            case.name
        );
    }
    // The near plane cutting through closed boxes exposes their insides: no culling there.
    let mut s = testkit::scenes::interpenetrating_boxes(2, 64, 64);
    s.camera = s.camera.with_range(3.9, 7.0).unwrap();
    let view = s.view().unwrap();
    assert!(view.backface_cullable().iter().any(|&c| !c));
    let a = ZBuffer::default().render(&view).visible;
    let b = no_cull.render(&view).visible;
    assert_eq!(a.compare(&b, &view).mismatches, 0);
    assert_eq!(
        a.compare(&RayCast.render(&view).visible, &view).mismatches,
        0
    );
}

/// Regression (review of the f64 BVH): a stack of overlapping coplanar triangles on integer
/// coordinates at depths exactly representable, with the larger face ids first, so that a
/// depth cull without slack could stop at a leaf whose hit rounds a little short and miss an
/// equal hit of a smaller face id. Both ray casters must agree bit for bit, sparse and dense
/// paths alike.
#[test]
fn coplanar_stacks_at_exact_depths_agree_bit_for_bit() {
    use glam::{DVec3, Vec3};
    for (n, size) in [(40u32, 48u32), (400, 24)] {
        let mut b = raster_core::SceneBuilder::new();
        for k in 0..n {
            // Faces k and k+1 overlap; every face lies in the plane z = -3 or z = -4.
            let x = (k % 10) as f32 - 5.0;
            let y = (k / 10 % 10) as f32 - 5.0;
            let z = if k % 3 == 0 { -4.0 } else { -3.0 };
            let v = [
                Vec3::new(x, y, z),
                Vec3::new(x + 3.0, y, z),
                Vec3::new(x, y + 3.0, z),
            ]
            .map(|p| b.position(p));
            b.face(&v, 0);
        }
        let shot = raster_core::Shot {
            scene: b.build().unwrap(),
            camera: raster_core::Camera::new(
                DVec3::new(0.0, 0.0, 0.0),
                DVec3::new(0.0, 0.0, -1.0),
                DVec3::Y,
                raster_core::Projection::Perspective { fovy_deg: 120.0 },
                1.0,
                10.0,
            )
            .unwrap(),
            width: size,
            height: size,
        };
        let view = shot.view().unwrap();
        let r = RayCast.render(&view).visible;
        let b = RayCastBrute.render(&view).visible;
        assert_eq!(r, b, "{n} faces at {size}x{size}");
        assert!(r.covered() > u64::from(size * size / 4), "{}", r.covered());
    }
}
