//! The ray tracer against independent answers: ray casting's visible set, a direct
//! evaluation of the local model with shadow queries, closed forms for a mirror and a glass
//! slab, bitwise invariance under skipping and thread counts, and no self-intersection at
//! any scale.

use glam::{DVec3, Vec3};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use raster_core::{
    Camera, HiddenSurface, Light, Material, NormalSource, Projection, SceneBuilder, Shot,
};
use raytrace::{PrimaryRays, TraceError, TraceOptions, Tracer};
use visibility_image::RayCast;

fn quad(b: &mut SceneBuilder, corners: [[f32; 3]; 4], m: u32) {
    let v = corners.map(|c| b.position(Vec3::from(c)));
    b.face(&v, m);
}

fn ortho(height: f64, w: u32, h: u32, scene: raster_core::Scene) -> Shot {
    Shot {
        scene,
        camera: Camera::new(
            DVec3::ZERO,
            DVec3::NEG_Z,
            DVec3::Y,
            Projection::Orthographic { height },
            0.1,
            100.0,
        )
        .unwrap(),
        width: w,
        height: h,
    }
}

#[test]
fn the_depth_zero_visible_set_is_ray_casting() {
    let mut shots = vec![
        testkit::scenes::cornell_box(96, 80),
        testkit::scenes::cornell_mirror_glass(64, 64),
        testkit::scenes::embedded("spot", 80, 80).unwrap(),
    ];
    shots.extend(
        testkit::scenes::generated(64, 48)
            .into_iter()
            .map(|c| c.shot),
    );
    for shot in &shots {
        let view = shot.view().unwrap();
        let ours = PrimaryRays.render(&view).visible;
        let reference = RayCast.render(&view).visible;
        assert_eq!(ours.ids(), reference.ids());
        assert_eq!(ours.compare(&reference, &view).mismatches, 0);
    }
}

/// The model written out here, term by term, for one point light with `f_att` = 1 and no
/// specular term (the Cornell box's materials), with a shadow query.
#[test]
fn depth_one_with_one_sample_is_the_local_model_with_shadows() {
    let shot = testkit::scenes::cornell_box(48, 40);
    let view = shot.view().unwrap();
    let opts = TraceOptions {
        max_depth: 1,
        spp: 1,
        normals: NormalSource::Face,
        ..TraceOptions::default()
    };
    let traced = Tracer::new(&shot.scene, opts).unwrap().render(&view);
    assert_eq!(traced.counts.reflection + traced.counts.refraction, 0);
    assert!(traced.counts.shadow > 0);
    let scene = &shot.scene;
    let bvh = view.bvh();
    let cam = view.camera();
    let ambient = scene.ambient();
    let normals = raster_core::face_normals(scene);
    let mut lit_pixels = 0;
    let mut shadowed = 0;
    for y in 0..view.height() {
        for x in 0..view.width() {
            let (o, d) = view.pixel_ray(x, y);
            let got = Vec3::from(traced.image.as_slice()[(y * view.width() + x) as usize]);
            let Some(hit) = bvh.closest_hit(o, d, cam.near(), cam.far()) else {
                assert_eq!(got, Vec3::ZERO);
                continue;
            };
            let m = scene.face_material(hit.face);
            let sp = bvh.surface(&hit);
            // The face's (Newell) normal, toward the eye: the Cornell box's walls are not
            // exactly planar, so this is not the triangle's.
            let mut n = cam.dir_to_view(normals[hit.face as usize]);
            if sp.normal.dot(d) > 0.0 {
                n = -n;
            }
            let mut want = m.ka * ambient + m.ke;
            for l in scene.lights() {
                let Light::Point {
                    position,
                    intensity,
                    ..
                } = *l
                else {
                    panic!("the Cornell box has one point light");
                };
                let lp = cam.to_view(position.as_dvec3());
                let to = (lp - sp.point).normalize();
                let ndl = n.dot(to);
                if ndl <= 0.0 {
                    continue;
                }
                let origin = sp.spawn_origin(to);
                if bvh.occluded(origin, lp - origin, 0.0, 1.0, None) {
                    shadowed += 1;
                    continue;
                }
                lit_pixels += 1;
                want += m.kd * intensity * ndl as f32;
            }
            assert!(
                (got - want).abs().max_element() <= 1e-5 * want.max_element().max(1.0),
                "pixel ({x}, {y}): traced {got}, formula {want}"
            );
        }
    }
    assert!(
        lit_pixels > 500 && shadowed > 20,
        "{lit_pixels} lit, {shadowed} in shadow"
    );
}

/// A mirror (illum 3, Ks 0.8) facing an orthographic camera reflects an emitter behind the
/// camera: exactly Ks times its emission.
#[test]
fn a_mirror_reflects_ks_of_what_it_sees() {
    let mut b = SceneBuilder::new();
    let mirror = b.material(Material {
        ka: Vec3::ZERO,
        kd: Vec3::ZERO,
        ks: Vec3::splat(0.8),
        illum: 3,
        ..Material::default()
    });
    let emitter = b.material(Material {
        ka: Vec3::ZERO,
        kd: Vec3::ZERO,
        ke: Vec3::new(0.5, 0.25, 1.0),
        ..Material::default()
    });
    quad(
        &mut b,
        [
            [-2.0, -2.0, -5.0],
            [2.0, -2.0, -5.0],
            [2.0, 2.0, -5.0],
            [-2.0, 2.0, -5.0],
        ],
        mirror,
    );
    quad(
        &mut b,
        [
            [-9.0, -9.0, 5.0],
            [-9.0, 9.0, 5.0],
            [9.0, 9.0, 5.0],
            [9.0, -9.0, 5.0],
        ],
        emitter,
    );
    b.ambient(Vec3::ZERO);
    let shot = ortho(2.0, 16, 16, b.build().unwrap());
    let view = shot.view().unwrap();
    let t = Tracer::new(&shot.scene, TraceOptions::default())
        .unwrap()
        .render(&view);
    for p in t.image.as_slice() {
        assert_eq!(Vec3::from(*p), Vec3::new(0.4, 0.2, 0.8));
    }
    assert_eq!(t.counts.reflection, 256);
    assert_eq!(t.counts.shadow, 0, "no lights, no shadow rays");
}

/// A glass slab (illum 7, Ni 1.5, d 0) in front of an emitter, seen face-on: the emitter
/// through it is `E (1 - F)^2 (1 + F^2 + F^4 + ...) = E (1 - F) / (1 + F)`, with `F` =
/// 0.04 at normal incidence, summed over the internal reflections.
#[test]
fn a_glass_slab_transmits_the_fresnel_series() {
    let mut b = SceneBuilder::new();
    let glass = b.material(Material {
        ka: Vec3::ZERO,
        kd: Vec3::ZERO,
        ks: Vec3::ZERO,
        ni: 1.5,
        dissolve: 0.0,
        illum: 7,
        ..Material::default()
    });
    let emitter = b.material(Material {
        ka: Vec3::ZERO,
        kd: Vec3::ZERO,
        ke: Vec3::ONE,
        ..Material::default()
    });
    b.object("slab");
    testkit::meshes::add_box(
        &mut b,
        Vec3::new(-3.0, -3.0, -4.0),
        Vec3::new(3.0, 3.0, -3.0),
        glass,
    );
    b.object("emitter");
    quad(
        &mut b,
        [
            [-9.0, -9.0, -8.0],
            [9.0, -9.0, -8.0],
            [9.0, 9.0, -8.0],
            [-9.0, 9.0, -8.0],
        ],
        emitter,
    );
    b.ambient(Vec3::ZERO);
    let shot = ortho(2.0, 8, 8, b.build().unwrap());
    let view = shot.view().unwrap();
    let opts = TraceOptions {
        max_depth: 40,
        min_weight: 0.0,
        normals: NormalSource::Face,
        ..TraceOptions::default()
    };
    let t = Tracer::new(&shot.scene, opts).unwrap().render(&view);
    let f = 0.04f32;
    let want = (1.0 - f) / (1.0 + f);
    for p in t.image.as_slice() {
        for k in 0..3 {
            assert!((p[k] - want).abs() < 1e-5, "{} against {want}", p[k]);
        }
    }
    assert!(t.counts.refraction > 0 && t.counts.reflection > 0);
    assert_eq!(t.counts.self_hits, 0);
}

#[test]
fn skipping_never_changes_the_image_and_the_counters_show_it() {
    for shot in [
        testkit::scenes::cornell_box(40, 32),
        testkit::scenes::cornell_mirror_glass(40, 32),
    ] {
        let view = shot.view().unwrap();
        let run = |skip: bool| {
            let o = TraceOptions {
                max_depth: 3,
                min_weight: 0.0,
                skip_unneeded: skip,
                ..TraceOptions::default()
            };
            Tracer::new(&shot.scene, o).unwrap().render(&view)
        };
        let (skipped, full) = (run(true), run(false));
        assert_eq!(skipped.image, full.image);
        assert!(full.counts.reflection > skipped.counts.reflection);
        assert!(full.counts.refraction > skipped.counts.refraction);
    }
    // At the default cut-off. With skipping off every ray is traced, the weight cut-off
    // included, so that image is the one above (skipping at min_weight 0), bit for bit.
    // With skipping on, a ray is also cut where its path weight w_ray (largest sample) falls
    // below min_weight; each cut ray would have added w_ray L to its pixel, L the radiance
    // it returns, at most L_max = local_max (1 + r + ... + r^(D - 1)) for D bounces left,
    // local_max the largest local term (Ka I_a + Ke + sum of I_p (Kd + Ks): attenuation,
    // cosines and the specular power at most 1) and r the largest weight of one bounce
    // (Ks + the transmitted 1 - d), taken as at least 1 so that the series is at most
    // D r^D. So, summed over pixels, the largest channel differs by at most cut_by_weight
    // * min_weight * L_max.
    let shot = testkit::scenes::cornell_mirror_glass(40, 32);
    let view = shot.view().unwrap();
    let defaults = TraceOptions::default();
    let run = |skip: bool, min_weight: f32| {
        let o = TraceOptions {
            skip_unneeded: skip,
            min_weight,
            ..defaults
        };
        Tracer::new(&shot.scene, o).unwrap().render(&view)
    };
    let w = defaults.min_weight;
    assert!(w > 0.0);
    let (cut, full) = (run(true, w), run(false, w));
    assert_eq!(full.image, run(true, 0.0).image);
    let scene = &shot.scene;
    let ia = scene.ambient();
    let (mut local_max, mut r) = (0.0f64, 0.0f64);
    for m in scene.materials() {
        let mut l = (m.ka * ia + m.ke).max_element();
        for light in scene.lights() {
            let i = match light {
                Light::Point { intensity, .. } | Light::Directional { intensity, .. } => *intensity,
            };
            l += (i * (m.kd + m.ks)).max_element();
        }
        local_max = local_max.max(f64::from(l));
        let transmit = if matches!(m.illum, 4 | 6 | 7) {
            (1.0 - m.dissolve).clamp(0.0, 1.0)
        } else {
            0.0
        };
        r = r.max(f64::from(m.ks.max_element() + transmit).max(1.0));
    }
    let l_max = local_max * f64::from(defaults.max_depth) * r.powi(defaults.max_depth as i32);
    let diff: f64 = cut
        .image
        .as_slice()
        .iter()
        .zip(full.image.as_slice())
        .map(|(a, b)| {
            (0..3)
                .map(|c| f64::from((a[c] - b[c]).abs()))
                .fold(0.0, f64::max)
        })
        .sum();
    let bound = cut.counts.cut_by_weight as f64 * f64::from(w) * l_max;
    eprintln!(
        "PROBE diff {diff} bound {bound} cut {} lmax {l_max}",
        cut.counts.cut_by_weight
    );
    assert!(cut.counts.cut_by_weight > 0, "nothing cut at the default");
    assert!(diff <= bound, "{diff} > {bound}");
    // The plain box needs neither reflection nor refraction rays.
    let shot = testkit::scenes::cornell_box(40, 32);
    let tracer = Tracer::new(&shot.scene, TraceOptions::default()).unwrap();
    let needs = tracer.needs();
    assert!(!needs.reflection && !needs.refraction && needs.shadows);
    let c = tracer.render(&shot.view().unwrap()).counts;
    assert_eq!((c.reflection, c.refraction), (0, 0));
    let needs = Tracer::new(
        &testkit::scenes::cornell_mirror_glass(8, 8).scene,
        TraceOptions::default(),
    )
    .unwrap()
    .needs();
    assert!(needs.reflection && needs.refraction);
}

#[test]
fn the_image_does_not_depend_on_the_thread_count() {
    let shot = testkit::scenes::cornell_mirror_glass(48, 40);
    let view = shot.view().unwrap();
    for (spp, adaptive) in [(1, false), (4, false), (4, true)] {
        let tracer = Tracer::new(
            &shot.scene,
            TraceOptions {
                spp,
                adaptive,
                ..TraceOptions::default()
            },
        )
        .unwrap();
        let run = |threads: usize| {
            rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap()
                .install(|| tracer.render(&view))
        };
        let one = run(1);
        assert_eq!(run(2), one);
        assert_eq!(run(8), one);
        if adaptive {
            let refined = one.counts.refined_pixels;
            assert!(refined > 0 && refined < 48 * 40, "{refined}");
        }
    }
}

/// Random mirrors and panes of glass with coordinates from 1e-4 to 1e5: no spawned ray ever
/// hits the triangle it leaves, in the tracer and in a direct test of spawned origins.
#[test]
fn no_ray_hits_the_surface_it_leaves_at_any_scale() {
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    for scale in [1e-4f32, 1e-2, 1.0, 1e2, 1e5] {
        let mut b = SceneBuilder::new();
        let mirror = b.material(Material {
            ks: Vec3::splat(0.7),
            illum: 3,
            ..Material::default()
        });
        let glass = b.material(Material {
            ks: Vec3::splat(0.2),
            ni: 1.5,
            dissolve: 0.2,
            illum: 7,
            ..Material::default()
        });
        for i in 0..60 {
            let c = Vec3::new(
                rng.random_range(-1.0..1.0),
                rng.random_range(-1.0..1.0),
                rng.random_range(-1.0..1.0),
            );
            let v: Vec<u32> = (0..3)
                .map(|_| {
                    let d = Vec3::new(
                        rng.random_range(-0.5..0.5),
                        rng.random_range(-0.5..0.5),
                        rng.random_range(-0.5..0.5),
                    );
                    b.position((c + d) * scale)
                })
                .collect();
            b.face(&v, if i % 2 == 0 { mirror } else { glass });
        }
        b.light(Light::Point {
            position: Vec3::new(0.3, 2.0, 1.5) * scale,
            intensity: Vec3::ONE,
            attenuation: Vec3::new(1.0, 0.0, 0.0),
        });
        let s = f64::from(scale);
        let shot = Shot {
            scene: b.build().unwrap(),
            camera: Camera::new(
                DVec3::new(0.2, 0.5, 4.0) * s,
                DVec3::ZERO,
                DVec3::Y,
                Projection::Perspective { fovy_deg: 50.0 },
                0.5 * s,
                20.0 * s,
            )
            .unwrap(),
            width: 48,
            height: 48,
        };
        let view = shot.view().unwrap();
        let t = Tracer::new(
            &shot.scene,
            TraceOptions {
                max_depth: 6,
                ..TraceOptions::default()
            },
        )
        .unwrap()
        .render(&view);
        assert!(
            t.counts.reflection > 500 && t.counts.refraction > 200,
            "{:?}",
            t.counts
        );
        assert_eq!(t.counts.self_hits, 0, "scale {scale}");
        // Spawned origins directly: every hit, rays out in random directions both ways.
        let bvh = view.bvh();
        let mut tested = 0;
        for y in (0..48).step_by(3) {
            for x in (0..48).step_by(3) {
                let (o, d) = view.pixel_ray(x, y);
                let Some(hit) = bvh.closest_hit(o, d, view.camera().near(), view.camera().far())
                else {
                    continue;
                };
                let sp = bvh.surface(&hit);
                for _ in 0..8 {
                    let dir = DVec3::new(
                        rng.random_range(-1.0..1.0),
                        rng.random_range(-1.0..1.0),
                        rng.random_range(-1.0..1.0),
                    );
                    if dir.dot(sp.normal).abs() < 1e-3 {
                        continue;
                    }
                    let h = bvh.closest_hit(sp.spawn_origin(dir), dir, 0.0, f64::INFINITY);
                    assert!(
                        h.is_none_or(|h| h.triangle != hit.triangle),
                        "scale {scale}: self-hit"
                    );
                    tested += 1;
                }
            }
        }
        assert!(tested > 300);
    }
}

#[test]
fn bad_options_are_refused_with_a_reason() {
    let scene = testkit::scenes::cornell_box(8, 8).scene;
    let err = |o: TraceOptions| Tracer::new(&scene, o).unwrap_err();
    assert_eq!(
        err(TraceOptions {
            spp: 0,
            ..TraceOptions::default()
        }),
        TraceError::NoSamples
    );
    assert!(matches!(
        err(TraceOptions {
            samples: 10,
            ..TraceOptions::default()
        }),
        TraceError::Samples(_)
    ));
    assert!(matches!(
        err(TraceOptions {
            min_weight: f32::NAN,
            ..TraceOptions::default()
        }),
        TraceError::BadWeight(_)
    ));
    assert!(matches!(
        err(TraceOptions {
            max_depth: 1000,
            ..TraceOptions::default()
        }),
        TraceError::TooDeep(1000)
    ));
    assert!(
        err(TraceOptions {
            spp: 1 << 20,
            ..TraceOptions::default()
        })
        .to_string()
        .contains("at most")
    );
}

/// A glass cube (illum 7) seen obliquely: light that enters one face and meets the next
/// reflects totally (inside angles past 41.8 degrees), and the counter says so.
#[test]
fn total_internal_reflection_is_counted_for_fresnel_glass() {
    let mut b = SceneBuilder::new();
    let glass = b.material(Material {
        ka: Vec3::ZERO,
        kd: Vec3::ZERO,
        ni: 1.5,
        dissolve: 0.0,
        illum: 7,
        ..Material::default()
    });
    let floor = b.material(Material {
        ke: Vec3::splat(0.5),
        ..Material::default()
    });
    b.object("cube");
    testkit::meshes::add_box(&mut b, Vec3::splat(-1.0), Vec3::splat(1.0), glass);
    b.object("floor");
    quad(
        &mut b,
        [
            [-9.0, -1.5, -9.0],
            [-9.0, -1.5, 9.0],
            [9.0, -1.5, 9.0],
            [9.0, -1.5, -9.0],
        ],
        floor,
    );
    let shot = Shot {
        scene: b.build().unwrap(),
        camera: Camera::new(
            DVec3::new(3.0, 2.5, 4.0),
            DVec3::ZERO,
            DVec3::Y,
            Projection::Perspective { fovy_deg: 40.0 },
            0.5,
            50.0,
        )
        .unwrap(),
        width: 48,
        height: 48,
    };
    let t = Tracer::new(
        &shot.scene,
        TraceOptions {
            normals: NormalSource::Face,
            ..TraceOptions::default()
        },
    )
    .unwrap()
    .render(&shot.view().unwrap());
    assert!(t.counts.total_internal > 0, "{:?}", t.counts);
    assert!(t.counts.refraction > 0);
}
