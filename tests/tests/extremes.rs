//! Exactness at the extremes (CONVENTIONS.md ties, relative to the depths involved):
//! coordinates up to the f32 limit, tiny triangles beside huge ones, far planes at 1e30 and
//! at infinity, near planes at 1e-6, a floor crossing the near plane at a grazing angle.
//! Every method agrees with the others outside ties, and a method that sees nothing is
//! caught.

use raster_core::{HiddenSurface, Projection, Shot, VisibleSet};
use visibility_image::{DepthStorage, RayCast, RayCastBrute, ZBuffer};

/// The exact methods (z-buffer with f64 depth, ray casting) and, run but not held to
/// exactness, the z-buffer's lower-precision depth storages.
fn methods() -> Vec<(String, Box<dyn HiddenSurface>, bool)> {
    let mut v: Vec<(String, Box<dyn HiddenSurface>, bool)> = vec![
        ("raycast".into(), Box::new(RayCast), true),
        ("raycast-brute".into(), Box::new(RayCastBrute), true),
    ];
    for depth in DepthStorage::ALL {
        let z = ZBuffer {
            depth,
            ..ZBuffer::default()
        };
        v.push((
            format!("zbuffer {}", depth.name()),
            Box::new(z),
            depth == DepthStorage::F64,
        ));
    }
    v
}

/// Every exact method against brute-force ray casting: 0 mismatches; the others render
/// without NaN depths. Returns the number of covered pixels.
fn all_agree(name: &str, shot: &Shot) -> u64 {
    let view = shot.view().unwrap();
    let reference = RayCastBrute.render(&view).visible;
    for (label, m, exact) in methods() {
        let r = m
            .render_checked(&view)
            .unwrap_or_else(|e| panic!("{name}: {e}"));
        assert!(
            r.visible.depth().as_slice().iter().all(|d| !d.is_nan()),
            "{name}: {label}"
        );
        if exact {
            let c = r.visible.compare(&reference, &view);
            assert_eq!(c.mismatches, 0, "{name}: {label}: {c:?}");
        }
    }
    reference.covered()
}

#[test]
fn huge_ordinary_and_tiny_triangles_with_a_far_plane_at_1e30() {
    for huge in [1e20f32, 1e30, 3e38] {
        let shot = testkit::stress::extreme_triangles(huge, 1e30, 64, 64);
        let view = shot.view().unwrap();
        let covered = all_agree(&format!("huge {huge:e}"), &shot);
        assert!(covered > 1000, "{covered}");
        // Ray casting sees it too (it once hit nothing at 3e38).
        let r = RayCast.render(&view).visible;
        assert_eq!(r.covered(), covered);
        // A method that sees nothing is caught: every covered pixel is a mismatch (no
        // centre here is within 1e-3 px of an edge, and no band is relative to far).
        let nothing = VisibleSet::new(64, 64);
        let c = nothing.compare(&r, &view);
        assert_eq!((c.mismatches, c.ties()), (covered, 0), "huge {huge:e}");
    }
}

#[test]
fn infinite_and_extreme_clip_planes() {
    for (near, far) in [
        (1e-6, 1e6),
        (0.5, 1e30),
        (0.5, f64::INFINITY),
        (1e-6, f64::INFINITY),
    ] {
        let name = format!("near {near:e} far {far:e}");
        all_agree(&name, &testkit::stress::clip_planes(near, far, 96, 80));
        all_agree(
            &format!("grazing, {name}"),
            &testkit::stress::grazing_near(near, far, 96, 80),
        );
    }
    // The windowed depth storages use the window depth's limit under an infinite far plane in
    // perspective, and are refused, by name, in an orthographic view without a far plane.
    let mut s = testkit::stress::clip_planes(0.5, f64::INFINITY, 64, 48);
    let view = s.view().unwrap();
    for depth in DepthStorage::ALL {
        let z = ZBuffer {
            depth,
            ..ZBuffer::default()
        };
        let r = z.render_checked(&view).expect("perspective is fine");
        assert!(r.visible.depth().as_slice().iter().all(|d| !d.is_nan()));
    }
    s.camera = raster_core::Camera::new(
        s.camera.eye(),
        s.camera.target(),
        s.camera.up(),
        Projection::Orthographic { height: 8.0 },
        0.0,
        f64::INFINITY,
    )
    .unwrap();
    let view = s.view().unwrap();
    let fixed = ZBuffer {
        depth: DepthStorage::Fixed24,
        ..ZBuffer::default()
    };
    let err = fixed.render_checked(&view).unwrap_err();
    assert_eq!(
        err.to_string(),
        "method `zbuffer` is exact only for views with a finite far plane (in an orthographic view), and this one has not"
    );
    // The exact methods take it.
    let z = ZBuffer::default().render_checked(&view).unwrap().visible;
    let r = RayCast.render_checked(&view).unwrap().visible;
    assert_eq!(z.compare(&r, &view).mismatches, 0);
}

#[test]
fn the_extreme_scene_file_of_the_corpus_verifies() {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../crates/raster-io/tests/data/malformed/extreme_coordinates.toml");
    let shot = raster_io::load_scene(&path).unwrap().shot;
    assert!(all_agree("extreme_coordinates.toml", &shot) > 1000);
}

/// Depths beyond the f32 range (eye and triangle near opposite ends of it, no far plane):
/// every method sees the triangle, and the depth map stores `f32::MAX` there, not the
/// background's infinity.
#[test]
fn depths_beyond_the_f32_range_saturate() {
    use glam::{DVec3, Vec3};
    let mut b = raster_core::SceneBuilder::new();
    let v = [
        Vec3::new(-1e38, -1e38, 3e38),
        Vec3::new(1e38, -1e38, 3e38),
        Vec3::new(0.0, 1e38, 3e38),
    ]
    .map(|p| b.position(p));
    b.face(&v, 0);
    let shot = Shot {
        scene: b.build().unwrap(),
        camera: raster_core::Camera::new(
            DVec3::new(0.0, 0.0, -3e38),
            DVec3::new(0.0, 0.0, 3e38),
            DVec3::Y,
            Projection::Perspective { fovy_deg: 40.0 },
            1.0,
            f64::INFINITY,
        )
        .unwrap(),
        width: 32,
        height: 32,
    };
    let covered = all_agree("depth 6e38", &shot);
    assert!(covered > 50, "{covered}");
    let view = shot.view().unwrap();
    let z = ZBuffer::default().render(&view).visible;
    let centre = z.depth().as_slice()[16 * 32 + 16];
    assert_eq!(centre, f32::MAX);
}
