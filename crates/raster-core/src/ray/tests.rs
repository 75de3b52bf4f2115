//! Tests of the ray engine: BVH queries against brute force from far origins and near the
//! f32 limit, primary bounds that hold every hit, shadow bundles against single rays.

use glam::DVec3;

use super::bvh::{BuildPreset, Bvh};
use super::frustum::Frustum;
use super::leaves::LeafList;
use super::primary::PrimaryBounds;
use super::triangles::{TriangleSet, brute};
use super::watertight::WatertightRay;

/// Every hit of the watertight test on a primary ray lies in the triangle's projected
/// rectangle, for rays aimed exactly at vertices and along edges (where rounding is
/// worst), at scales from 1e-6 to 1e6, perspective and orthographic.
#[test]
fn primary_rectangles_hold_every_hit() {
    use rand::{Rng, SeedableRng};
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(11);
    let mut hits = 0;
    for round in 0..400 {
        let scale = 10f64.powi(rng.random_range(-6..=6));
        let v: [DVec3; 3] = std::array::from_fn(|_| {
            DVec3::new(
                rng.random_range(-1.0..1.0),
                rng.random_range(-1.0..1.0),
                rng.random_range(-3.0..-0.5),
            ) * scale
        });
        let perspective = round % 2 == 0;
        let rect = PrimaryBounds::rect(&v, perspective);
        let bounds = PrimaryBounds {
            bvh: 0,
            perspective,
            rects: vec![rect],
            nodes: Vec::new(),
            pairs: None,
        };
        for k in 0..60 {
            // Aim at a vertex, a point on an edge, or inside.
            let (a, b) = (v[k % 3], v[(k + 1) % 3]);
            let f = [0.0, 1.0, 0.5, 1e-12, 1.0 - 1e-12][k % 5];
            let target = a + (b - a) * f;
            let (o, d) = if perspective {
                (DVec3::ZERO, target / -target.z)
            } else {
                (DVec3::new(target.x, target.y, 0.0), DVec3::NEG_Z)
            };
            let wr = WatertightRay::new(o, d);
            if wr.intersect(v[0], v[1], v[2], 0.0, f64::INFINITY).is_some() {
                hits += 1;
                let [x, y] = bounds.key(o, d).expect("a primary ray");
                assert!(
                    x >= f64::from(rect[0])
                        && x <= f64::from(rect[2])
                        && y >= f64::from(rect[1])
                        && y <= f64::from(rect[3]),
                    "hit outside {rect:?}: key ({x}, {y}), triangle {v:?}"
                );
            }
        }
    }
    assert!(hits > 5000, "the rays hit: {hits}");
}

/// Triangles reaching the eye plane get the whole plane; others a finite rectangle.
#[test]
fn triangles_at_the_eye_plane_are_never_filtered() {
    let v = [
        DVec3::new(0.0, 0.0, -1.0),
        DVec3::new(1.0, 0.0, 0.0),
        DVec3::new(0.0, 1.0, -1.0),
    ];
    assert_eq!(PrimaryBounds::rect(&v, true), PrimaryBounds::ALL);
    let r = PrimaryBounds::rect(&v, false);
    assert!(r.iter().all(|c| c.is_finite()));
}

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

fn soup(rng: &mut ChaCha8Rng, n: usize, scale: f64, centre: DVec3) -> TriangleSet {
    let mut set = TriangleSet::default();
    for i in 0..n {
        let c = centre + DVec3::new(rng.random(), rng.random(), rng.random()) * scale;
        let e = scale * 0.2;
        set.vertices.push(std::array::from_fn(|_| {
            c + DVec3::new(
                rng.random_range(-e..e),
                rng.random_range(-e..e),
                rng.random_range(-e..e),
            )
        }));
        set.faces.push(i as u32 / 2);
    }
    set
}

/// Bundles of shadow rays (toward a point, and along a direction) culled by one frustum
/// give exactly the answers of single-ray traversal, at every scale.
#[test]
fn shadow_bundles_give_the_single_ray_answers() {
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    for (scale, centre) in [
        (1.0, DVec3::ZERO),
        (1e-3, DVec3::splat(1e4)),
        (1e5, DVec3::new(-3e6, 2e5, 0.0)),
    ] {
        let set = soup(&mut rng, 400, scale, centre);
        let bvh = Bvh::build(&set, BuildPreset::Fast);
        let mut differ = 0;
        let mut blocked = 0;
        for _ in 0..40 {
            // A cluster of origins on triangles, as a 4x4 block of hits would be.
            let t0 = rng.random_range(0..set.len());
            let (points, normals): (Vec<DVec3>, Vec<DVec3>) = (0..16)
                .map(|_| {
                    let t = set.vertices[(t0 + rng.random_range(0..8)) % set.len()];
                    let (a, b) = (rng.random::<f64>() * 0.5, rng.random::<f64>() * 0.5);
                    let n = (t[1] - t[0]).cross(t[2] - t[0]).normalize();
                    (t[0] + (t[1] - t[0]) * a + (t[2] - t[0]) * b, n)
                })
                .unzip();
            let toward = |n: DVec3, d: DVec3| if n.dot(d) >= 0.0 { n } else { -n };
            let light = centre
                + DVec3::new(
                    rng.random_range(-2.0..3.0),
                    rng.random_range(-2.0..3.0),
                    rng.random_range(-2.0..3.0),
                ) * scale;
            let dir = DVec3::new(
                rng.random_range(-1.0..1.0),
                1.0,
                rng.random_range(-1.0..1.0),
            );
            let mut list = LeafList::new();
            if let Some(f) = Frustum::toward_point(light, &points) {
                bvh.leaves_in(&f, f64::NEG_INFINITY, f64::INFINITY, &mut list);
                for (&p, &n) in points.iter().zip(&normals) {
                    let a = bvh.occluded(p, light - p, 1e-9, 1.0, None);
                    blocked += usize::from(a);
                    differ +=
                        usize::from(a != bvh.occluded_in(&list, p, light - p, 1e-9, 1.0, None));
                    let m = toward(n, light - p);
                    differ += usize::from(
                        a != bvh.occluded_in_front(&list, p, light - p, 1e-9, 1.0, None, Some(m)),
                    );
                }
            }
            let f = Frustum::along(dir, &points).expect("a direction");
            bvh.leaves_in(&f, f64::NEG_INFINITY, f64::INFINITY, &mut list);
            for (&p, &n) in points.iter().zip(&normals) {
                let a = bvh.occluded(p, dir, 1e-9 * scale, f64::INFINITY, None);
                blocked += usize::from(a);
                differ += usize::from(
                    a != bvh.occluded_in(&list, p, dir, 1e-9 * scale, f64::INFINITY, None),
                );
                let m = toward(n, dir);
                let b = bvh.occluded_in_front(
                    &list,
                    p,
                    dir,
                    1e-9 * scale,
                    f64::INFINITY,
                    None,
                    Some(m),
                );
                differ += usize::from(a != b);
            }
        }
        assert_eq!(differ, 0, "scale {scale}");
        assert!(blocked > 50, "the test must see occluded rays: {blocked}");
    }
}

/// Rays from far-away origins (up to 1e8 times the scene size), aimed at points on the
/// triangles and at random points: the BVH finds exactly the hit brute force finds.
#[test]
fn bvh_equals_brute_force_from_far_origins() {
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    for (scale, centre) in [
        (1.0, DVec3::ZERO),
        (1e-3, DVec3::splat(1e4)),
        (1e5, DVec3::new(-3e6, 2e5, 0.0)),
    ] {
        let set = soup(&mut rng, 300, scale, centre);
        for preset in [BuildPreset::Fastest, BuildPreset::Fast] {
            let bvh = Bvh::build(&set, preset);
            for k in 0..600 {
                let far = 10f64.powf(rng.random_range(0.0..8.0)) * scale;
                let dir0 = DVec3::new(
                    rng.random_range(-1.0..1.0),
                    rng.random_range(-1.0..1.0),
                    rng.random_range(-1.0..1.0),
                )
                .normalize();
                let target = if k % 2 == 0 {
                    let t = set.vertices[rng.random_range(0..set.len())];
                    let (a, b) = (rng.random::<f64>(), rng.random::<f64>());
                    let (a, b) = if a + b > 1.0 {
                        (1.0 - a, 1.0 - b)
                    } else {
                        (a, b)
                    };
                    t[0] + (t[1] - t[0]) * a + (t[2] - t[0]) * b
                } else {
                    centre + DVec3::new(rng.random(), rng.random(), rng.random()) * scale
                };
                let origin = target - dir0 * far;
                let dir = target - origin;
                let want = set.closest_hit_brute(origin, dir, 0.0, f64::INFINITY);
                let got = bvh.closest_hit(origin, dir, 0.0, f64::INFINITY);
                assert_eq!(got, want, "scale {scale} far {far:e} ray {k}");
                assert_eq!(
                    bvh.occluded(origin, dir, 0.0, f64::INFINITY, None),
                    want.is_some()
                );
                if let Some(h) = want {
                    // Excluding the face hit finds the next face, as brute force does.
                    let next =
                        bvh.closest_hit_excluding(origin, dir, 0.0, f64::INFINITY, Some(h.face));
                    let brute_next = brute(
                        set.vertices
                            .iter()
                            .zip(&set.faces)
                            .enumerate()
                            .filter(|(_, (_, f))| **f != h.face)
                            .map(|(i, (v, &f))| (*v, f, i as u32)),
                        origin,
                        dir,
                        0.0,
                        f64::INFINITY,
                    );
                    assert_eq!(next, brute_next);
                    let s = bvh.surface(&h);
                    let err = (s.point - (origin + dir * h.t)).length();
                    assert!(
                        err <= 1e-9 * (far + scale + centre.length()),
                        "{err} {:?} {h:?}",
                        s
                    );
                }
            }
        }
    }
}

/// Coordinates near the f32 limit: the boxes are scaled into range, and the BVH still
/// finds what brute force finds.
#[test]
fn coordinates_near_the_f32_limit() {
    let big = 3e38;
    let set = TriangleSet {
        vertices: vec![
            [
                DVec3::ZERO,
                DVec3::new(big, 0.0, 0.0),
                DVec3::new(0.0, big, 0.0),
            ],
            [
                DVec3::new(-1.0, -1.0, -5.0),
                DVec3::new(1.0, -1.0, -5.0),
                DVec3::new(0.0, 1.0, -5.0),
            ],
            [
                DVec3::new(0.0, 0.0, -1.0),
                DVec3::new(1e-38, 0.0, -1.0),
                DVec3::new(0.0, 1e-38, -1.0),
            ],
        ],
        faces: vec![0, 1, 2],
    };
    let bvh = Bvh::build(&set, BuildPreset::Fast);
    for (o, d) in [
        (DVec3::new(0.0, 0.0, 10.0), DVec3::NEG_Z),
        (DVec3::new(1e37, 1e37, 10.0), DVec3::NEG_Z),
        (DVec3::new(0.25, 0.1, 10.0), DVec3::new(0.0, 0.0, -1.0)),
        (DVec3::new(1e-39, 1e-39, 10.0), DVec3::NEG_Z),
    ] {
        let want = set.closest_hit_brute(o, d, 0.0, f64::INFINITY);
        assert!(want.is_some());
        assert_eq!(bvh.closest_hit(o, d, 0.0, f64::INFINITY), want);
    }
}
