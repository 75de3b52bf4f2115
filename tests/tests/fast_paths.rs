//! The dense-mesh fast paths change no result: the z-buffer (shared vertex stage, early
//! rejects, small triangles resolved to pixel fragments, span walking, stripes, back-face
//! culling) equals a plain z-buffer pass over the flat raster-triangle list bit for bit, and
//! ray casting (bundles, projected-rectangle filters, grids) equals brute force bit for bit,
//! over the verify suite, the stress scenes and seeded dense soups of sub-pixel triangles.

use glam::Vec3;
use proptest::prelude::*;
use raster_core::bands::clamp_depth;
use raster_core::visible::NO_TRIANGLE;
use raster_core::{BACKGROUND, Buffer, HiddenSurface, Shot, View, VisibleSet};
use visibility_image::{RayCast, RayCastBrute, ZBuffer};

/// The textbook pass: every triangle of [`View::raster_triangles`] in scene order, every
/// covered centre tested with the exact nearness, ties to the smaller triangle index.
fn plain_zbuffer(view: &View<'_>) -> VisibleSet {
    let (w, h) = (view.width(), view.height());
    let (tris, _) = view.raster_triangles();
    let (kmin, kmax) = view.nearness_range();
    let mut near = vec![f64::NEG_INFINITY; (w * h) as usize];
    let mut best = vec![NO_TRIANGLE; (w * h) as usize];
    for t in &tris {
        t.for_each_pixel(0, h, |x, y| {
            let k = t.nearness.at_centre(x, y);
            if !(k >= kmin && k <= kmax) {
                return;
            }
            let p = (y * w + x) as usize;
            if k > near[p] || (k == near[p] && t.triangle < best[p]) {
                near[p] = k;
                best[p] = t.triangle;
            }
        });
    }
    let faces = view.scene().triangle_faces();
    let ids: Vec<u32> = best
        .iter()
        .map(|&t| {
            if t == NO_TRIANGLE {
                BACKGROUND
            } else {
                faces[t as usize]
            }
        })
        .collect();
    let depth: Vec<f32> = best
        .iter()
        .zip(&near)
        .map(|(&t, &k)| {
            if t == NO_TRIANGLE {
                f32::INFINITY
            } else {
                clamp_depth(view.nearness_to_depth(k))
            }
        })
        .collect();
    VisibleSet::from_parts(
        Buffer::from_vec(w, h, ids).unwrap(),
        Buffer::from_vec(w, h, depth).unwrap(),
    )
    .and_then(|v| v.with_triangles(Buffer::from_vec(w, h, best).unwrap()))
    .unwrap()
}

fn check(name: &str, shot: &Shot) {
    let view = shot.view().unwrap();
    let plain = plain_zbuffer(&view);
    for cull in [true, false] {
        let z = ZBuffer {
            cull_backfaces: cull,
            ..ZBuffer::default()
        }
        .render(&view)
        .visible;
        assert!(
            z == plain,
            "{name}: z-buffer (cull {cull}) differs from the plain pass"
        );
    }
    let r = RayCast.render(&view).visible;
    let b = RayCastBrute.render(&view).visible;
    assert!(r == b, "{name}: ray casting differs from brute force");
}

/// A soup of `n` triangles about `size` units across around the origin, seen from 4 units:
/// at 64 pixels, triangles of 0.1 unit cover about two pixels.
fn dense_soup(seed: u64, n: usize, size: f32, w: u32, h: u32) -> Shot {
    let mut s = testkit::scenes::random_triangles(seed, n, w, h);
    let scale = size / 1.2;
    s.scene = s
        .scene
        .map_positions(|p| p * Vec3::splat(scale))
        .expect("a scaled scene");
    s
}

#[test]
fn fast_paths_equal_the_plain_passes_over_the_suite() {
    for case in testkit::scenes::suite(61, 47) {
        check(&case.name, &case.shot);
    }
    let (degenerate, _) = testkit::stress::degenerate_faces(40, 30);
    check("degenerate-faces", &degenerate);
    check("slivers", &testkit::stress::slivers(0.01, 40, 30));
    check(
        "floor-through-eye-plane",
        &testkit::stress::floor_through_eye_plane(0.5, 0.1, 50.0, 40, 30),
    );
    check(
        "clip-planes",
        &testkit::stress::clip_planes(2.0, 6.0, 40, 30),
    );
}

#[test]
fn small_triangles_take_the_fragment_path() {
    let shot = dense_soup(7, 4000, 0.1, 64, 64);
    let view = shot.view().unwrap();
    let r = ZBuffer::default().render(&view);
    assert!(
        r.report.get("small").unwrap_or(0) > 1000,
        "most triangles are small: {}",
        r.report
    );
    assert!(r.visible == plain_zbuffer(&view));
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 24, rng_seed: proptest::test_runner::RngSeed::Fixed(0xfa57), failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn dense_soups_are_unchanged_by_the_fast_paths(seed in any::<u64>(), n in 200usize..3000, size in 0.02f32..0.6, w in 8u32..80, h in 8u32..80) {
        let shot = dense_soup(seed, n, size, w, h);
        let view = shot.view().unwrap();
        let z = ZBuffer::default().render(&view).visible;
        prop_assert!(z == plain_zbuffer(&view));
        let r = RayCast.render(&view).visible;
        let b = RayCastBrute.render(&view).visible;
        prop_assert!(r == b);
    }
}
