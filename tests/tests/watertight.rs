//! Watertightness: a closed convex mesh covers every pixel centre of its silhouette exactly
//! once with its front faces (and once with its back faces), and rays aimed exactly at shared
//! vertices and edges of closed meshes never pass through.

use std::collections::HashMap;

use glam::{DVec3, Quat, Vec3};
use raster_core::{Camera, Framebuffer, HiddenSurface, Projection, SceneBuilder, Shot};
use realism_tests::coverage_counts;
use testkit::meshes::{add_grid_cube, add_icosphere};

fn meshes() -> Vec<(&'static str, raster_core::Scene)> {
    let q = Quat::from_euler(glam::EulerRot::XYZ, 0.3, 0.7, 0.2);
    let moved = move |p: Vec3| q * (p * 3.7) + Vec3::new(123.0, -57.0, 89.0);
    let build = |f: &dyn Fn(&mut SceneBuilder)| {
        let mut b = SceneBuilder::new();
        f(&mut b);
        b.build().unwrap()
    };
    vec![
        (
            "cube",
            build(&|b| {
                add_grid_cube(b, 8, 0, |p| p);
            }),
        ),
        (
            "cube-moved",
            build(&|b| {
                add_grid_cube(b, 8, 0, moved);
            }),
        ),
        (
            "icosphere",
            build(&|b| {
                add_icosphere(b, 3, 0, |p| p);
            }),
        ),
        (
            "icosphere-moved",
            build(&|b| {
                add_icosphere(b, 3, 0, moved);
            }),
        ),
    ]
}

fn camera_for(scene: &raster_core::Scene, ortho: bool) -> Camera {
    let (lo, hi) = scene.bounds();
    let c = ((lo + hi) / 2.0).as_dvec3();
    let r = f64::from((hi - lo).length());
    let proj = if ortho {
        Projection::Orthographic { height: r * 1.2 }
    } else {
        Projection::Perspective { fovy_deg: 50.0 }
    };
    Camera::new(
        c + DVec3::new(0.37, 0.51, 1.3).normalize() * r * 1.6,
        c,
        DVec3::Y,
        proj,
        r * 0.2,
        r * 4.0,
    )
    .unwrap()
}

#[test]
fn closed_convex_meshes_cover_each_centre_once() {
    for (name, scene) in meshes() {
        for ortho in [false, true] {
            let shot = Shot {
                scene: scene.clone(),
                camera: camera_for(&scene, ortho),
                width: 97,
                height: 83,
            };
            let view = shot.view().unwrap();
            let (front, back) = coverage_counts(&view);
            let vis = visibility_image::ZBuffer::default().render(&view).visible;
            let mut covered = 0;
            for y in 0..83 {
                for x in 0..97 {
                    let (f, b) = (front.get(x, y), back.get(x, y));
                    assert!(
                        f <= 1 && b <= 1,
                        "{name} ortho={ortho}: pixel {x},{y} covered {f} + {b} times"
                    );
                    assert_eq!(
                        f, b,
                        "{name} ortho={ortho}: pixel {x},{y}: a hole in one layer"
                    );
                    assert_eq!(
                        f == 1,
                        vis.ids().get(x, y) != raster_core::BACKGROUND,
                        "{name}: {x},{y}"
                    );
                    covered += u32::from(f);
                }
            }
            assert!(
                covered > 400,
                "{name}: the mesh should fill much of the image ({covered})"
            );
        }
    }
}

#[test]
fn rays_at_shared_vertices_and_edges_never_pass_through() {
    for (name, scene) in meshes() {
        let shot = Shot {
            scene: scene.clone(),
            camera: camera_for(&scene, false),
            width: 64,
            height: 64,
        };
        let view = shot.view().unwrap();
        let vp = view.view_positions();
        let (lo, hi) = scene.bounds();
        let inside = view.camera().to_view(((lo + hi) / 2.0).as_dvec3());
        // Inside rays: every vertex, edge midpoint and third point. Outside rays (from the
        // eye): only points away from the silhouette (every face touching them faces the
        // eye strictly), which must be hit there or before.
        let tris = scene.triangles();
        let facing: Vec<bool> = tris
            .iter()
            .map(|t| {
                let v = t.map(|i| vp[i as usize]);
                (v[1] - v[0]).cross(v[2] - v[0]).dot(v[0]) < 0.0
            })
            .collect();
        let mut around: HashMap<u32, Vec<usize>> = HashMap::new();
        let mut edge_faces: HashMap<(u32, u32), Vec<usize>> = HashMap::new();
        for (k, t) in tris.iter().enumerate() {
            for j in 0..3 {
                around.entry(t[j]).or_default().push(k);
                let (a, b) = (t[j], t[(j + 1) % 3]);
                edge_faces.entry((a.min(b), a.max(b))).or_default().push(k);
            }
        }
        let mut targets: Vec<(DVec3, bool)> = Vec::new();
        for (&v, ts) in &around {
            targets.push((vp[v as usize], ts.iter().all(|&k| facing[k])));
        }
        for (&(a, b), ts) in &edge_faces {
            let (pa, pb) = (vp[a as usize], vp[b as usize]);
            let front = ts.iter().all(|&k| facing[k]);
            targets.push(((pa + pb) / 2.0, front));
            targets.push((pa + (pb - pa) / 3.0, front));
        }
        targets.sort_by(|x, y| x.0.to_array().partial_cmp(&y.0.to_array()).unwrap());
        let mut rays = 0;
        for (target, front) in targets {
            let origins: &[DVec3] = if front {
                &[DVec3::ZERO, inside]
            } else {
                &[inside]
            };
            for &origin in origins {
                let d = target - origin;
                let bvh = view.bvh().closest_hit(origin, d, 1e-9, f64::INFINITY);
                assert!(
                    bvh.is_some(),
                    "{name}: ray from {origin} at {target} passed through"
                );
                if rays % 7 == 0 {
                    let brute = view.closest_hit_brute(origin, d, 1e-9, f64::INFINITY);
                    assert_eq!(bvh, brute, "{name}: BVH and brute force disagree");
                }
                assert!(view.bvh().occluded(origin, d, 1e-9, f64::INFINITY, None));
                rays += 1;
            }
        }
        assert!(rays > 1000);
    }
}
