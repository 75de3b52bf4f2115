//! Shadows in the local model: the light's O-buffer gives ray casting's light factors bit
//! for bit on every opaque scene of the suite (and a seeded random scene), and the BVH's
//! transmittance on transmissive ones; ray casting equals a brute-force loop over every
//! triangle; a transmissive pane tints its shadow by exactly `1 - d`; the shadowed image is
//! the unshadowed one where nothing is blocked, and the same for 1 and 4 threads; the
//! model's per-light parts add up to the whole; with transparency each layer is shadowed.

use glam::{DVec3, Vec3};
use raster_core::visible::NO_TRIANGLE;
use raster_core::{
    Framebuffer, HiddenSurface, Light, LightSource, Material, SceneBuilder, Shot, View, VisibleSet,
    WatertightRay,
};
use shading_local::model::SpectralLight;
use shading_local::{LocalModel, ShadeOptions, Shader, Shading, Shadows, light_factors};
use visibility_image::ZBuffer;

fn opaque(shot: &Shot) -> bool {
    (0..shot.scene.face_count() as u32).all(|f| shot.scene.face_material(f).dissolve >= 1.0)
}

fn visible(view: &View<'_>) -> VisibleSet {
    let mut v = ZBuffer::default().render(view).visible;
    v.attach_surface(view);
    v
}

fn model(shot: &Shot) -> LocalModel {
    Shader::new(&shot.scene, ShadeOptions::default())
        .unwrap()
        .model()
        .clone()
}

fn source(l: &SpectralLight) -> LightSource {
    match l {
        SpectralLight::Point { position, .. } => LightSource::Point(*position),
        SpectralLight::Directional { to_light, .. } => LightSource::Directional(*to_light),
    }
}

/// The opaque scenes with lights: the suite's (at 48 x 40) and a seeded random scene.
fn opaque_scenes() -> Vec<(String, Shot)> {
    let mut v: Vec<(String, Shot)> = testkit::scenes::suite(48, 40)
        .into_iter()
        .filter(|c| opaque(&c.shot) && !c.shot.scene.lights().is_empty())
        .map(|c| (c.name, c.shot))
        .collect();
    v.push((
        "random-triangles-9".into(),
        testkit::scenes::random_triangles(9, 400, 64, 64),
    ));
    v
}

#[test]
fn obuffer_shadows_equal_raycast_shadows_on_opaque_scenes() {
    let scenes = opaque_scenes();
    assert!(scenes.len() >= 6, "too few opaque scenes: {}", scenes.len());
    let (mut shadowed, mut lit) = (0usize, 0usize);
    for (name, shot) in &scenes {
        let view = shot.view().unwrap();
        let vis = visible(&view);
        let m = model(shot);
        let ray = light_factors(&view, &vis, &m, Shadows::Raycast);
        let ob = light_factors(&view, &vis, &m, Shadows::OBuffer);
        assert_eq!(ray.factors.len(), shot.scene.lights().len());
        for (i, (a, b)) in ray.factors.iter().zip(&ob.factors).enumerate() {
            for (p, (x, y)) in a.as_slice().iter().zip(b.as_slice()).enumerate() {
                assert_eq!(x.to_bits(), y.to_bits(), "{name}: light {i}, pixel {p}");
                shadowed += usize::from(*x == 0.0);
                lit += usize::from(*x == 1.0 && vis.ids().as_slice()[p] != raster_core::BACKGROUND);
            }
        }
        // Every list that met a surface stopped there (all opaque).
        assert!(ob.report.get("light_list_entries") <= ray.report.get("shadow_rays"));
    }
    assert!(
        shadowed > 500 && lit > 500,
        "shadowed {shadowed}, lit {lit}"
    );
}

#[test]
fn obuffer_shadows_equal_the_bvh_transmittance_on_transmissive_scenes() {
    let mut partial = 0;
    for (name, shot) in [
        ("pane-over-floor", pane_over_floor(48, 48)),
        (
            "transparent-panes",
            testkit::scenes::transparent_panes(64, 48),
        ),
        (
            "cornell-mirror-glass",
            testkit::scenes::cornell_mirror_glass(48, 48),
        ),
    ] {
        let view = shot.view().unwrap();
        let vis = visible(&view);
        let m = model(&shot);
        let ob = light_factors(&view, &vis, &m, Shadows::OBuffer);
        let lights = m.in_view(view.camera());
        let scene = view.scene();
        let tris = vis.triangles().unwrap();
        for (i, f) in ob.factors.iter().enumerate() {
            let src = source(&lights.lights()[i]);
            for y in 0..view.height() {
                for x in 0..view.width() {
                    let t = tris.get(x, y);
                    let want = if t == NO_TRIANGLE {
                        1.0
                    } else {
                        let sp = view.surface_at(x, y, t).unwrap();
                        let (l, _) = lights.light_direction(i, sp.point);
                        let o = sp.spawn_origin(l);
                        let (dir, tmax) = src.shadow_ray(o);
                        view.bvh().transmittance(o, dir, 0.0, tmax, |face| {
                            1.0 - scene.face_material(face).dissolve.clamp(0.0, 1.0)
                        })
                    };
                    let got = f.get(x, y);
                    assert_eq!(got.to_bits(), want.to_bits(), "{name} light {i} ({x}, {y})");
                    partial += usize::from(got > 0.0 && got < 1.0);
                }
            }
        }
    }
    assert!(partial > 20, "{partial} tinted pixels");
}

#[test]
fn raycast_shadows_equal_brute_force_over_every_triangle() {
    let mut checked = 0;
    for (name, shot) in opaque_scenes().into_iter().take(4) {
        let view = shot.view().unwrap();
        let vis = visible(&view);
        let m = model(&shot);
        let ray = light_factors(&view, &vis, &m, Shadows::Raycast);
        let lights = m.in_view(view.camera());
        let n = shot.scene.triangles().len() as u32;
        let tris = vis.triangles().unwrap();
        for (i, f) in ray.factors.iter().enumerate() {
            let src = source(&lights.lights()[i]);
            for y in (0..view.height()).step_by(2) {
                for x in 0..view.width() {
                    let t = tris.get(x, y);
                    if t == NO_TRIANGLE {
                        continue;
                    }
                    let sp = view.surface_at(x, y, t).unwrap();
                    let (l, _) = lights.light_direction(i, sp.point);
                    let o = sp.spawn_origin(l);
                    let (dir, tmax) = src.shadow_ray(o);
                    let wr = WatertightRay::new(o, dir);
                    let blocked = (0..n).any(|k| {
                        let v = view.triangle(k);
                        wr.intersect(v[0], v[1], v[2], 0.0, tmax).is_some()
                    });
                    assert_eq!(
                        f.get(x, y),
                        if blocked { 0.0 } else { 1.0 },
                        "{name} ({x}, {y})"
                    );
                    checked += 1;
                }
            }
        }
    }
    assert!(checked > 2000, "{checked}");
}

/// A floor (y = 0) under a pane (y = 1, `d` = 0.25, over x, z in [-0.5, 0.5]) under a point
/// light at (0, 3, 0), seen from above: floor points whose light ray crosses the pane's
/// square get exactly 0.75 of the light, the others all of it.
fn pane_over_floor(width: u32, height: u32) -> Shot {
    let mut b = SceneBuilder::new();
    let floor = b.material(Material {
        name: "floor".into(),
        kd: Vec3::splat(0.8),
        ..Material::default()
    });
    let pane = b.material(Material {
        name: "pane".into(),
        kd: Vec3::new(0.2, 0.4, 0.9),
        dissolve: 0.25,
        ..Material::default()
    });
    let quad = |b: &mut SceneBuilder, h: f32, y: f32, m: u32| {
        let v = [[-h, -h], [h, -h], [h, h], [-h, h]].map(|p| b.position(Vec3::new(p[0], y, p[1])));
        b.face(&v, m);
    };
    quad(&mut b, 3.0, 0.0, floor);
    quad(&mut b, 0.5, 1.0, pane);
    b.ambient(Vec3::ZERO);
    b.light(Light::Point {
        position: Vec3::new(0.0, 3.0, 0.0),
        intensity: Vec3::splat(1.0),
        attenuation: Vec3::new(1.0, 0.0, 0.0),
    });
    Shot {
        scene: b.build().unwrap(),
        camera: raster_core::Camera::new(
            DVec3::new(0.3, 8.0, 0.2),
            DVec3::ZERO,
            DVec3::Z,
            raster_core::Projection::Perspective { fovy_deg: 40.0 },
            1.0,
            20.0,
        )
        .unwrap(),
        width,
        height,
    }
}

#[test]
fn a_transmissive_pane_tints_its_shadow_by_one_minus_d() {
    let shot = pane_over_floor(96, 96);
    let view = shot.view().unwrap();
    let vis = visible(&view);
    let m = model(&shot);
    let ob = light_factors(&view, &vis, &m, Shadows::OBuffer);
    let ray = light_factors(&view, &vis, &m, Shadows::Raycast);
    let shader = Shader::new(&shot.scene, ShadeOptions::default()).unwrap();
    let img = shader.shade_shadowed(&view, &vis, Shadows::OBuffer).image;
    let plain = shader.shade(&view, &vis).image;
    let (mut inside, mut outside) = (0, 0);
    for y in 0..96 {
        for x in 0..96 {
            if vis.ids().get(x, y) != 0 {
                continue; // the pane itself, or background
            }
            let (o, d) = view.pixel_ray(x, y);
            let p = view.camera().eye()
                + view
                    .camera()
                    .dir_to_world(o + d * vis.depth().get(x, y) as f64);
            // The light ray from p to (0, 3, 0) crosses y = 1 at a third of the way.
            let c = p + (DVec3::new(0.0, 3.0, 0.0) - p) / 3.0;
            let margin = c.x.abs().max(c.z.abs()) - 0.5;
            if margin.abs() < 0.02 {
                continue; // the shadow's edge, within the depth map's rounding
            }
            let under = margin < 0.0;
            let f = ob.factors[0].get(x, y);
            assert_eq!(f, if under { 0.75 } else { 1.0 }, "({x}, {y})");
            // Ray casting's binary test: the pane blocks.
            assert_eq!(ray.factors[0].get(x, y), if under { 0.0 } else { 1.0 });
            // The image (no ambient light): the light's part times 0.75.
            let (a, b) = (img.get(x, y)[1], plain.get(x, y)[1]);
            let want = if under { b * 0.75 } else { b };
            assert!(
                (a - want).abs() <= 1e-5 * b.max(1e-3),
                "({x}, {y}): {a} against {want}"
            );
            if under {
                inside += 1;
            } else {
                outside += 1;
            }
        }
    }
    assert!(
        inside > 100 && outside > 1000,
        "{inside} under, {outside} not"
    );
}

#[test]
fn shadowed_shading_is_the_unshadowed_image_where_nothing_blocks() {
    let shot = testkit::scenes::cornell_box(64, 64);
    let view = shot.view().unwrap();
    let vis = visible(&view);
    for shading in [Shading::Flat, Shading::Gouraud, Shading::Phong] {
        let shader = Shader::new(
            &shot.scene,
            ShadeOptions {
                shading,
                ..ShadeOptions::default()
            },
        )
        .unwrap();
        let plain = shader.shade(&view, &vis).image;
        assert_eq!(
            shader.shade_shadowed(&view, &vis, Shadows::None).image,
            plain
        );
        let lf = light_factors(&view, &vis, shader.model(), Shadows::Raycast);
        let img = shader.shade_shadowed(&view, &vis, Shadows::Raycast).image;
        let (mut same, mut darker) = (0, 0);
        for p in 0..plain.as_slice().len() {
            let (a, b) = (img.as_slice()[p], plain.as_slice()[p]);
            if lf.factors.iter().all(|f| f.as_slice()[p] == 1.0) {
                for k in 0..3 {
                    assert!(
                        (a[k] - b[k]).abs() <= 1e-5 * b[k].max(1e-2),
                        "{shading:?} {p}"
                    );
                }
                same += 1;
            } else {
                assert!(
                    a.iter().zip(&b).all(|(x, y)| *x <= *y + 1e-6),
                    "{shading:?} {p}"
                );
                darker += usize::from(a.iter().zip(&b).any(|(x, y)| *x < *y - 1e-3));
            }
        }
        assert!(
            same > 1000 && darker > 100,
            "{shading:?}: {same} same, {darker} darker"
        );
    }
}

#[test]
fn shadowed_images_do_not_depend_on_the_thread_count() {
    let shot = testkit::scenes::transparent_panes(80, 60);
    let view = shot.view().unwrap();
    let vis = visible(&view);
    let shader = Shader::new(
        &shot.scene,
        ShadeOptions {
            shading: Shading::Phong,
            ..ShadeOptions::default()
        },
    )
    .unwrap();
    let run = |threads: usize, mode: Shadows| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
            .install(|| shader.shade_shadowed(&view, &vis, mode).image)
    };
    for mode in [Shadows::Raycast, Shadows::OBuffer] {
        let one = run(1, mode);
        let four = run(4, mode);
        assert!(
            one.as_slice()
                .iter()
                .zip(four.as_slice())
                .all(|(a, b)| a.map(f32::to_bits) == b.map(f32::to_bits)),
            "{mode:?}"
        );
    }
}

#[test]
fn the_models_parts_add_up_to_the_whole_with_several_lights() {
    // Two lights (a point and a directional one), four materials; points and normals around.
    let shot = testkit::scenes::random_triangles(3, 20, 16, 16);
    let m = model(&shot);
    assert_eq!(m.lights().len(), 2);
    let parts: Vec<LocalModel> = [None, Some(0), Some(1)]
        .into_iter()
        .map(|l| m.only_light(l))
        .collect();
    let mut tc = shading_local::TermCounts::default();
    let mut lit_by_both = 0;
    for mat in 0..shot.scene.materials().len() as u32 {
        for k in 0..50 {
            let a = f64::from(k) * 0.37;
            let p = DVec3::new(a.sin(), a.cos() * 0.5, (a * 1.3).sin());
            let n = DVec3::new((a * 0.7).cos(), 1.0, (a * 0.9).sin()).normalize();
            let v = DVec3::new(0.2, 0.4, 1.0).normalize();
            let whole = m.evaluate_rgb(mat, p, n, v, &mut tc);
            let sum: Vec3 = parts
                .iter()
                .map(|q| q.evaluate_rgb(mat, p, n, v, &mut tc))
                .sum();
            assert!(
                (whole - sum).abs().max_element() <= 1e-5,
                "{mat} {k}: {whole} {sum}"
            );
            let mut one = |i: usize| parts[i + 1].evaluate_rgb(mat, p, n, v, &mut tc);
            lit_by_both += usize::from(one(0).max_element() > 1e-3 && one(1).max_element() > 1e-3);
        }
    }
    assert!(lit_by_both > 20, "{lit_by_both}");
}

/// `--transparency --shadows obuffer`: each layer of the O-buffer's lists is shadowed. On the
/// tinted-shadows scene seen from above, a pixel whose nearest surface is opaque is that layer's shadowed
/// colour exactly; through the glass pane the floor behind is composited with its own
/// shadows (darker than unshadowed where the card's or the pane's shadow falls).
#[test]
fn transparency_layers_are_each_shadowed() {
    let mut shot = testkit::scenes::tinted_shadows(96, 96);
    // From above, so the floor seen through the pane lies in the pane's own shadow.
    shot.camera = raster_core::Camera::new(
        DVec3::new(-0.3, 9.0, -1.0),
        DVec3::new(-0.5, 0.0, 0.0),
        DVec3::Z,
        raster_core::Projection::Perspective { fovy_deg: 40.0 },
        1.0,
        20.0,
    )
    .unwrap();
    let view = shot.view().unwrap();
    let lists =
        visibility_image::OBufferLists::build(&view, visibility_image::obuffer::DEFAULT_CAP)
            .unwrap();
    let layers: Vec<VisibleSet> = (0..lists.depth_complexity())
        .map(|k| lists.layer(&view, k))
        .collect();
    assert!(layers.len() >= 2);
    let shader = Shader::new(&shot.scene, ShadeOptions::default()).unwrap();
    let plain = shader.shade_layers(&view, &layers).image;
    assert_eq!(
        shader
            .shade_layers_shadowed(&view, &layers, Shadows::None)
            .image,
        plain
    );
    let img = shader
        .shade_layers_shadowed(&view, &layers, Shadows::OBuffer)
        .image;
    let first = shader
        .shade_shadowed(&view, &layers[0], Shadows::OBuffer)
        .image;
    let ids = layers[0].ids().as_slice();
    let (mut opaque, mut through_darker) = (0, 0);
    for p in 0..ids.len() {
        if ids[p] == raster_core::BACKGROUND {
            continue;
        }
        if shot.scene.face_material(ids[p]).dissolve >= 1.0 {
            assert_eq!(img.as_slice()[p], first.as_slice()[p], "pixel {p}");
            opaque += 1;
        } else {
            // Through the pane: the floor's own shadow darkens the composite.
            let (a, b) = (img.as_slice()[p], plain.as_slice()[p]);
            through_darker += usize::from(a[1] < b[1] - 1e-3);
        }
    }
    assert!(
        opaque > 1000 && through_darker > 50,
        "{opaque} opaque, {through_darker} darker through the pane"
    );
}
