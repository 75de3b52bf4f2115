//! Invariants across crates: face ids survive clipping and triangulation; translating a
//! scene by 1e6 or scaling it by 1e-4 leaves its visible set unchanged but for ties (thread
//! counts: `xtask/src/registry/method.rs`, over the registry itself).

use std::collections::BTreeSet;

use glam::{DVec3, Vec3};
use raster_core::{BACKGROUND, Camera, HiddenSurface, Projection, Shot};
use visibility_image::{RayCast, ZBuffer};

fn ids_seen(v: &raster_core::VisibleSet) -> BTreeSet<u32> {
    v.ids()
        .as_slice()
        .iter()
        .copied()
        .filter(|&i| i != BACKGROUND)
        .collect()
}

#[test]
fn face_ids_survive_clipping() {
    let shot = testkit::scenes::near_far_crossing(128, 96);
    let view = shot.view().unwrap();
    let (tris, rep) = view.raster_triangles();
    assert!(
        rep.clipped >= 3,
        "the floor and the wall cross near or far: {rep:?}"
    );
    let tf = shot.scene.triangle_faces();
    for t in &tris {
        assert_eq!(t.face, tf[t.triangle as usize]);
    }
    let z = ZBuffer::default().render(&view).visible;
    let seen = ids_seen(&z);
    // Floor (0), wall (1) and the far box all show, each with its own id.
    assert!(seen.contains(&0) && seen.contains(&1), "{seen:?}");
    assert!(seen.iter().all(|&i| (i as usize) < shot.scene.face_count()));
    assert_eq!(ids_seen(&RayCast.render(&view).visible), seen);
}

#[test]
fn face_ids_survive_triangulation() {
    let shot = testkit::scenes::concave_face(128, 128);
    assert_eq!(shot.scene.concave_face_count(), 1);
    assert!(shot.scene.triangle_faces()[..9].iter().all(|&f| f == 0));
    let view = shot.view().unwrap();
    let z = ZBuffer::default().render(&view).visible;
    let r = RayCast.render(&view).visible;
    assert_eq!(z.compare(&r, &view).mismatches, 0);
    // The comb and, through its notches, the quad behind.
    assert_eq!(ids_seen(&z), BTreeSet::from([0, 1]));
    // The centre of the middle notch (world (0.3, 0.6)) shows the quad, not the comb.
    let p = view.project(view.camera().to_view(DVec3::new(0.2, 0.6, 0.0)));
    assert_eq!(z.ids().as_slice()[p.y as usize * 128 + p.x as usize], 1);
}

/// A scene whose coordinates lie on a 1/16 grid, so that adding 1e6 (an integer below 2^20)
/// is exact in f32: the translated scene is the same scene.
fn grid_scene(w: u32, h: u32) -> Shot {
    let mut s = testkit::scenes::random_triangles(42, 60, w, h);
    s.scene = s
        .scene
        .map_positions(|p| (p * 8.0 * 16.0).round() / 16.0)
        .unwrap();
    s.camera = Camera::new(
        DVec3::new(2.4, 3.2, 32.0),
        DVec3::ZERO,
        DVec3::Y,
        Projection::Perspective { fovy_deg: 45.0 },
        8.0,
        64.0,
    )
    .unwrap();
    s
}

fn check_same(a: &Shot, b: &Shot) {
    for m in [&ZBuffer::default() as &dyn HiddenSurface, &RayCast] {
        let va = a.view().unwrap();
        let vb = b.view().unwrap();
        let ra = m.render(&va).visible;
        let rb = m.render(&vb).visible;
        let cmp = ra.compare(&rb, &va);
        assert_eq!(
            cmp.mismatches,
            0,
            "{}: {:?}",
            m.name(),
            cmp.mismatch_positions
        );
        assert!(ra.covered() > 100);
    }
}

#[test]
fn translation_by_1e6_keeps_the_visible_set() {
    let base = grid_scene(96, 96);
    let t = Vec3::splat(1e6);
    let moved = Shot {
        scene: base.scene.map_positions(|p| p + t).unwrap(),
        camera: base.camera.translated(t.as_dvec3()).unwrap(),
        ..base.clone()
    };
    // The translation really is exact.
    for (p, q) in base.scene.positions().iter().zip(moved.scene.positions()) {
        assert_eq!(*q - t, *p);
    }
    check_same(&base, &moved);
}

#[test]
fn scaling_by_1e_4_keeps_the_visible_set() {
    for base in [grid_scene(96, 96), testkit::scenes::cornell_box(96, 96)] {
        let s = 1e-4f32;
        let c = &base.camera;
        let sd = f64::from(s);
        let camera = Camera::new(
            c.eye() * sd,
            c.target() * sd,
            c.up(),
            c.projection(),
            c.near() * sd,
            c.far() * sd,
        )
        .unwrap();
        let scaled = Shot {
            scene: base.scene.map_positions(|p| p * s).unwrap(),
            camera,
            ..base.clone()
        };
        check_same(&base, &scaled);
    }
}
