//! Flat, Gouraud and Phong shading against independent evaluations: Phong with face normals
//! is the model evaluated exactly at every visible point; 3 samples are the RGB formula bit
//! for bit; skipping never changes an image; every hidden-surface method is shaded alike;
//! screen-space interpolation over a triangle is the seed's scanline interpolation; Phong's
//! interpolated normal is the closed form on a sphere of exact corner normals; Gouraud over
//! a rectangle is bilinear in its corners; incremental interpolation is the closed form within
//! a derived rounding bound; images do not depend on the thread count.

use glam::{DVec2, DVec3, Vec3};
use raster_core::{
    BACKGROUND, Framebuffer, HiddenSurface, Light, NormalSource, Side, View, WatertightRay,
    face_normals,
};
use shading_local::{
    Interpolation, ModelOptions, ShadeOptions, Shader, Shading, scanline_interpolate,
};
use visibility_image::{RayCast, ZBuffer};

fn scenes() -> Vec<(&'static str, raster_core::Shot)> {
    vec![
        ("cornell_box", testkit::scenes::cornell_box(64, 64)),
        ("spot", testkit::scenes::embedded("spot", 64, 64).unwrap()),
        (
            "platonic",
            testkit::scenes::embedded("platonic_solids", 72, 48).unwrap(),
        ),
        ("orthographic", testkit::scenes::orthographic(48, 48)),
    ]
}

/// The exact point of face `f` under the centre of pixel `(x, y)`: the nearest hit of the
/// centre ray on the face's triangles (world space).
fn exact_point(view: &View<'_>, f: u32, x: u32, y: u32) -> Option<DVec3> {
    let (o, d) = view.pixel_ray(x, y);
    let r = WatertightRay::new(o, d);
    let tf = view.scene().triangle_faces();
    let mut best: Option<f64> = None;
    for t in (0..tf.len()).filter(|&t| tf[t] == f) {
        let v = view.triangle(t as u32);
        if let Some(h) = r.intersect(v[0], v[1], v[2], 0.0, f64::INFINITY) {
            best = Some(best.map_or(h.t, |b: f64| b.min(h.t)));
        }
    }
    best.map(|t| view.camera().eye() + view.camera().dir_to_world(o + d * t))
}

#[test]
fn phong_with_face_normals_is_the_model_at_every_visible_point() {
    for (name, shot) in scenes() {
        let view = shot.view().unwrap();
        let vis = ZBuffer::default().render(&view).visible;
        let shader = Shader::new(
            &shot.scene,
            ShadeOptions {
                shading: Shading::Phong,
                normals: NormalSource::Face,
                ..ShadeOptions::default()
            },
        )
        .unwrap();
        let img = shader.shade(&view, &vis).image;
        let model = shader.model();
        let normals = face_normals(&shot.scene);
        let facing = view.facing();
        let eye = view.camera().eye();
        let mut checked = 0;
        for y in 0..vis.height() {
            for x in 0..vis.width() {
                let f = vis.ids().get(x, y);
                if f == BACKGROUND {
                    assert_eq!(img.get(x, y), [0.0; 3]);
                    continue;
                }
                let Some(p) = exact_point(&view, f, x, y) else {
                    continue; // an edge tie: the centre ray passes beside the face
                };
                let mut n = normals[f as usize];
                if facing[f as usize] == Side::Back {
                    n = -n;
                }
                let v = if view.camera().is_perspective() {
                    (eye - p).normalize()
                } else {
                    view.camera().dir_to_world(DVec3::Z)
                };
                let m = shot.scene.faces()[f as usize].material;
                let want = model.evaluate_rgb(m, p, n, v, &mut Default::default());
                let got = Vec3::from(img.get(x, y));
                assert!(
                    (got - want).abs().max_element() <= 1e-5 * want.max_element().max(1.0),
                    "{name} ({x}, {y}): {got} vs {want}"
                );
                checked += 1;
            }
        }
        assert!(checked > 500, "{name}: {checked}");
    }
}

/// The model of CONVENTIONS.md written out in plain RGB, independently of the spectrum type.
fn rgb_model(scene: &raster_core::Scene, m: u32, p: DVec3, n: DVec3, v: DVec3) -> Vec3 {
    let mat = &scene.materials()[m as usize];
    let mut c = mat.ka * scene.ambient() + mat.ke;
    for l in scene.lights() {
        let (to_light, ip, att) = match *l {
            Light::Point {
                position,
                intensity,
                attenuation,
            } => {
                let d = position.as_dvec3() - p;
                let dist = d.length();
                let a = attenuation.as_dvec3();
                let den = a.x + a.y * dist + a.z * dist * dist;
                (
                    d * (1.0 / dist),
                    intensity,
                    if den > 0.0 { (1.0 / den).min(1.0) } else { 1.0 },
                )
            }
            Light::Directional {
                direction,
                intensity,
            } => (-direction.as_dvec3().normalize(), intensity, 1.0),
        };
        let ndl = n.dot(to_light);
        if ndl <= 0.0 {
            continue;
        }
        c += mat.kd * ip * (ndl * att) as f32;
        if mat.is_specular() {
            let r = n * (2.0 * ndl) - to_light;
            let s = r.dot(v);
            if s > 0.0 {
                c += mat.ks * ip * (shading_local::specular_power(s as f32, mat.ns) * att as f32);
            }
        }
    }
    c
}

#[test]
fn three_samples_give_the_rgb_formula_bit_for_bit() {
    // The model with 3 samples against the RGB formula, at every visible point of each
    // scene (exact point, face normal turned to the eye), bit for bit.
    for (name, shot) in scenes() {
        let view = shot.view().unwrap();
        let vis = ZBuffer::default().render(&view).visible;
        let shader = Shader::new(&shot.scene, ShadeOptions::default()).unwrap();
        let model = shader.model();
        let normals = face_normals(&shot.scene);
        let facing = view.facing();
        let eye = view.camera().eye();
        let mut checked = 0;
        for y in 0..vis.height() {
            for x in 0..vis.width() {
                let f = vis.ids().get(x, y);
                if f == BACKGROUND {
                    continue;
                }
                let Some(p) = exact_point(&view, f, x, y) else {
                    continue;
                };
                let n = if facing[f as usize] == Side::Back {
                    -normals[f as usize]
                } else {
                    normals[f as usize]
                };
                let v = if view.camera().is_perspective() {
                    (eye - p).normalize_or_zero()
                } else {
                    view.camera().dir_to_world(DVec3::Z)
                };
                let m = shot.scene.faces()[f as usize].material;
                let got = model.evaluate_rgb(m, p, n, v, &mut Default::default());
                let want = rgb_model(&shot.scene, m, p, n, v);
                assert_eq!(
                    got.to_array().map(f32::to_bits),
                    want.to_array().map(f32::to_bits),
                    "{name} ({x}, {y})"
                );
                checked += 1;
            }
        }
        assert!(checked > 500, "{name}");
    }
}

#[test]
fn gouraud_is_the_corner_intensities_interpolated_in_the_image() {
    for (name, shot) in scenes() {
        let view = shot.view().unwrap();
        let vis = ZBuffer::default().render(&view).visible;
        let opts = ShadeOptions {
            shading: Shading::Gouraud,
            ..ShadeOptions::default()
        };
        let shader = Shader::new(&shot.scene, opts).unwrap();
        let img = shader.shade(&view, &vis).image;
        let model = shader.model();
        let corners = raster_core::CornerNormals::compute(&shot.scene, opts.normals, None);
        let facing = view.facing();
        let eye = view.camera().eye();
        let vp = view.view_positions();
        let mut checked = 0;
        for y in 0..vis.height() {
            for x in 0..vis.width() {
                let f = vis.ids().get(x, y);
                if f == BACKGROUND {
                    continue;
                }
                let verts = shot.scene.face_vertices(f);
                if verts.iter().any(|&i| vp[i as usize].z >= 0.0) {
                    continue; // crosses the eye plane: perspective-correct instead
                }
                // Corner intensities by the model, independently of the shader.
                let vals: Vec<[f32; 3]> = verts
                    .iter()
                    .zip(corners.face(&shot.scene, f))
                    .map(|(&i, n)| {
                        let p = shot.scene.positions()[i as usize].as_dvec3();
                        let mut n = n.as_dvec3().normalize_or_zero();
                        if facing[f as usize] == Side::Back {
                            n = -n;
                        }
                        let v = if view.camera().is_perspective() {
                            (eye - p).normalize()
                        } else {
                            view.camera().dir_to_world(DVec3::Z)
                        };
                        let m = shot.scene.faces()[f as usize].material;
                        model
                            .evaluate_rgb(m, p, n, v, &mut Default::default())
                            .to_array()
                    })
                    .collect();
                let pts: Vec<DVec2> = verts
                    .iter()
                    .map(|&i| view.project(vp[i as usize]))
                    .collect();
                let c = DVec2::new(f64::from(x) + 0.5, f64::from(y) + 0.5);
                let want = if pts.len() == 3 {
                    let (e1, e2) = (pts[1] - pts[0], pts[2] - pts[0]);
                    let d = e1.perp_dot(e2);
                    let b1 = ((c - pts[0]).perp_dot(e2) / d) as f32;
                    let b2 = (e1.perp_dot(c - pts[0]) / d) as f32;
                    let b0 = 1.0 - b1 - b2;
                    [0, 1, 2].map(|k| vals[0][k] * b0 + vals[1][k] * b1 + vals[2][k] * b2)
                } else {
                    scanline_interpolate(&pts, &vals, c)
                };
                let got = img.get(x, y);
                for k in 0..3 {
                    assert!(
                        (got[k] - want[k]).abs() <= 1e-4 * want[k].abs().max(1.0),
                        "{name} ({x}, {y}): {got:?} vs {want:?}"
                    );
                }
                checked += 1;
            }
        }
        assert!(checked > 500, "{name}: {checked}");
    }
}

#[test]
fn faces_are_two_sided_and_faces_across_the_eye_plane_have_no_seam() {
    // One triangle seen from behind, a light on the viewer's side: lit in every shading.
    let mut b = raster_core::SceneBuilder::new();
    let v = [
        Vec3::new(-1.0, -1.0, 0.0),
        Vec3::new(0.0, 1.0, 0.0),
        Vec3::new(1.0, -1.0, 0.0),
    ]
    .map(|p| b.position(p)); // clockwise from +z: its normal points to -z
    b.face(&v, 0);
    b.light(Light::Point {
        position: Vec3::new(0.0, 0.0, 3.0),
        intensity: Vec3::ONE,
        attenuation: Vec3::new(1.0, 0.0, 0.0),
    });
    let shot = raster_core::Shot {
        scene: b.build().unwrap(),
        camera: raster_core::Camera::new(
            DVec3::new(0.0, 0.0, 4.0),
            DVec3::ZERO,
            DVec3::Y,
            raster_core::Projection::Perspective { fovy_deg: 50.0 },
            0.5,
            10.0,
        )
        .unwrap(),
        width: 32,
        height: 32,
    };
    let view = shot.view().unwrap();
    assert_eq!(view.facing(), vec![Side::Back]);
    let vis = ZBuffer::default().render(&view).visible;
    for shading in [Shading::Flat, Shading::Gouraud, Shading::Phong] {
        let img = Shader::new(
            &shot.scene,
            ShadeOptions {
                shading,
                ..ShadeOptions::default()
            },
        )
        .unwrap()
        .shade(&view, &vis)
        .image;
        let c = img.get(16, 18);
        assert!(c[0] > 0.5, "{shading:?}: {c:?}");
    }
    // A floor from behind the eye: screen-space interpolation falls back to
    // perspective-correct on the whole face, so both options agree on it.
    let shot = testkit::stress::floor_through_eye_plane(0.4, 0.5, 100.0, 80, 60);
    let view = shot.view().unwrap();
    let vis = ZBuffer::default().render(&view).visible;
    let floor = shot.scene.face_count() as u32 - 1;
    let run = |interpolation| {
        Shader::new(
            &shot.scene,
            ShadeOptions {
                shading: Shading::Gouraud,
                interpolation,
                ..ShadeOptions::default()
            },
        )
        .unwrap()
        .shade(&view, &vis)
        .image
    };
    let (a, b) = (run(Interpolation::Screen), run(Interpolation::Perspective));
    let mut n = 0;
    for y in 0..60 {
        for x in 0..80 {
            if vis.ids().get(x, y) == floor {
                assert_eq!(a.get(x, y), b.get(x, y), "({x}, {y})");
                n += 1;
            }
        }
    }
    assert!(n > 100, "{n}");
}

#[test]
fn skipping_never_changes_an_image() {
    // Spot has a specular material and lights; strip the lights and the Ks to make scenes
    // where the skips apply, and compare with the model that evaluates everything.
    let spot = testkit::scenes::embedded("spot", 64, 64).unwrap();
    let mut dark = spot.clone();
    dark.scene = {
        let mut b = raster_core::SceneBuilder::new();
        for p in spot.scene.positions() {
            b.position(*p);
        }
        let m = b.material(spot.scene.materials()[0].clone());
        for f in 0..spot.scene.face_count() as u32 {
            b.face(spot.scene.face_vertices(f), m);
        }
        b.ambient(Vec3::splat(0.3));
        b.build().unwrap()
    };
    let cornell = testkit::scenes::cornell_box(64, 64);
    for (name, shot) in [
        ("spot", &spot),
        ("spot without lights", &dark),
        ("cornell box (no Ks)", &cornell),
    ] {
        let view = shot.view().unwrap();
        let vis = ZBuffer::default().render(&view).visible;
        for shading in [Shading::Flat, Shading::Gouraud, Shading::Phong] {
            let run = |skip: bool| {
                Shader::new(
                    &shot.scene,
                    ShadeOptions {
                        shading,
                        model: ModelOptions {
                            skip_unneeded: skip,
                            ..ModelOptions::default()
                        },
                        ..ShadeOptions::default()
                    },
                )
                .unwrap()
                .shade(&view, &vis)
            };
            let (a, b) = (run(true), run(false));
            let bits = |s: &shading_local::Shaded| -> Vec<u32> {
                s.image
                    .as_slice()
                    .iter()
                    .flatten()
                    .map(|v| v.to_bits())
                    .collect()
            };
            assert_eq!(bits(&a), bits(&b), "{name} {shading:?}");
            if name.contains("without") {
                assert_eq!(a.report.get("diffuse_terms"), Some(0));
                assert_eq!(a.report.get("specular_evaluated"), Some(0));
            }
            if name.contains("no Ks") {
                // The counters prove the skip: no specular term with it, some without.
                assert_eq!(a.report.get("specular_terms"), Some(0));
                assert!(
                    b.report.get("specular_terms").unwrap() > 0,
                    "{name} {shading:?}"
                );
            }
        }
    }
}

#[test]
fn every_method_is_shaded_alike() {
    for (name, shot) in scenes() {
        let view = shot.view().unwrap();
        let z = ZBuffer::default().render(&view).visible;
        let r = RayCast.render(&view).visible;
        for shading in [Shading::Flat, Shading::Gouraud, Shading::Phong] {
            for interpolation in [Interpolation::Screen, Interpolation::Perspective] {
                let shader = Shader::new(
                    &shot.scene,
                    ShadeOptions {
                        shading,
                        interpolation,
                        ..ShadeOptions::default()
                    },
                )
                .unwrap();
                let (a, b) = (shader.shade(&view, &z).image, shader.shade(&view, &r).image);
                // A visible set without triangle ids is shaded the same too.
                let bare = raster_core::VisibleSet::from_parts(z.ids().clone(), z.depth().clone())
                    .unwrap();
                let c = shader.shade(&view, &bare).image;
                for y in 0..z.height() {
                    for x in 0..z.width() {
                        if z.ids().get(x, y) != r.ids().get(x, y) {
                            continue;
                        }
                        for other in [b.get(x, y), c.get(x, y)] {
                            let d = (Vec3::from(a.get(x, y)) - Vec3::from(other))
                                .abs()
                                .max_element();
                            assert!(
                                d < 1e-4,
                                "{name} {shading:?} {interpolation:?} ({x}, {y}): {d}"
                            );
                        }
                    }
                }
            }
        }
    }
}

#[test]
fn screen_interpolation_over_a_triangle_is_the_seed_scanline_rule() {
    let tri = [
        DVec2::new(1.5, 2.0),
        DVec2::new(40.0, 10.5),
        DVec2::new(12.0, 33.0),
    ];
    let vals = [[1.0f32, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
    for (px, py) in [(10.0, 10.0), (20.5, 15.25), (13.0, 28.0), (5.0, 5.0)] {
        let p = DVec2::new(px, py);
        let got = scanline_interpolate(&tri, &vals, p);
        // Barycentrics in the image, independently.
        let (e1, e2) = (tri[1] - tri[0], tri[2] - tri[0]);
        let d = e1.perp_dot(e2);
        let b1 = (p - tri[0]).perp_dot(e2) / d;
        let b2 = e1.perp_dot(p - tri[0]) / d;
        let want = [1.0 - b1 - b2, b1, b2];
        for k in 0..3 {
            assert!(
                (f64::from(got[k]) - want[k]).abs() < 1e-5,
                "{p}: {got:?} vs {want:?}"
            );
        }
    }
    // Over a quad it depends on the quad's orientation in the image: the seed's weakness.
    let quad = [
        DVec2::new(0.0, 0.0),
        DVec2::new(10.0, 0.0),
        DVec2::new(10.0, 10.0),
        DVec2::new(0.0, 10.0),
    ];
    let vals = [[1.0f32, 0.0, 0.0], [0.0; 3], [1.0, 0.0, 0.0], [0.0; 3]];
    let centre = scanline_interpolate(&quad, &vals, DVec2::new(5.0, 5.0))[0];
    let turn = |p: DVec2| {
        let a = 0.6f64;
        DVec2::new(p.x * a.cos() - p.y * a.sin(), p.x * a.sin() + p.y * a.cos())
    };
    let rotated = quad.map(turn);
    assert!((centre - 0.5).abs() < 1e-6);
    let off = DVec2::new(2.0, 7.0);
    let a = scanline_interpolate(&quad, &vals, off)[0];
    let b = scanline_interpolate(&rotated, &vals, turn(off))[0];
    assert!(
        (a - b).abs() > 1e-3,
        "{a} {b}: a rotated quad interpolates differently"
    );
}

#[test]
fn transparency_composites_the_obuffer_layers_front_to_back() {
    let shot = testkit::scenes::transparent_panes(64, 48);
    let view = shot.view().unwrap();
    let lists = visibility_image::OBufferLists::build(&view, 1 << 30).unwrap();
    let layers: Vec<_> = (0..lists.depth_complexity())
        .map(|k| lists.layer(&view, k))
        .collect();
    assert_eq!(layers.len(), 2);
    let shader = Shader::new(&shot.scene, ShadeOptions::default()).unwrap();
    let out = shader.shade_layers(&view, &layers).image;
    let (front, back) = (
        shader.shade(&view, &layers[0]).image,
        shader.shade(&view, &layers[1]).image,
    );
    let (mut both, mut alone) = (0, 0);
    for y in 0..48 {
        for x in 0..64 {
            let ids = [layers[0].ids().get(x, y), layers[1].ids().get(x, y)];
            let got = Vec3::from(out.get(x, y));
            let want = match ids {
                // The glass (face 1, d = 0.5) over the back pane.
                [1, 0] => {
                    both += 1;
                    Vec3::from(front.get(x, y)) * 0.5 + Vec3::from(back.get(x, y)) * 0.5
                }
                // The glass alone: half its colour over black.
                [1, BACKGROUND] => {
                    alone += 1;
                    Vec3::from(front.get(x, y)) * 0.5
                }
                // The opaque pane alone: itself.
                [0, _] => Vec3::from(front.get(x, y)),
                _ => Vec3::ZERO,
            };
            assert!(
                (got - want).abs().max_element() < 1e-6,
                "({x}, {y}) {ids:?}: {got} vs {want}"
            );
        }
    }
    assert!(both > 50 && alone > 50, "{both} {alone}");
}

/// A unit icosahedron about the origin whose corners carry the exact sphere normals (their
/// own directions) as OBJ normals, lit by a point and a directional light, seen in
/// perspective.
fn normal_sphere(width: u32, height: u32) -> raster_core::Shot {
    let mut b = raster_core::SceneBuilder::new();
    let m = b.material(raster_core::Material {
        ka: Vec3::splat(0.1),
        kd: Vec3::new(0.6, 0.5, 0.4),
        ks: Vec3::splat(0.4),
        ns: 20.0,
        illum: 2,
        ..raster_core::Material::default()
    });
    let phi = (1.0 + 5f32.sqrt()) / 2.0;
    let mut pts = Vec::new();
    for s in [-1.0f32, 1.0] {
        for t in [-1.0f32, 1.0] {
            pts.push(Vec3::new(0.0, s, t * phi));
            pts.push(Vec3::new(s, t * phi, 0.0));
            pts.push(Vec3::new(t * phi, 0.0, s));
        }
    }
    let pts: Vec<Vec3> = pts.iter().map(|p| p.normalize()).collect();
    let ids: Vec<u32> = pts.iter().map(|&p| b.position(p)).collect();
    // The faces: the triples of mutually adjacent corners (edge 2 before normalising),
    // wound outward.
    let edge = (pts[0] - pts[1]).length().min((pts[0] - pts[3]).length());
    let near = |i: usize, j: usize| ((pts[i] - pts[j]).length() - edge).abs() < 1e-4;
    let mut faces = 0;
    for i in 0..12 {
        for j in i + 1..12 {
            for k in j + 1..12 {
                if !(near(i, j) && near(j, k) && near(i, k)) {
                    continue;
                }
                let (a, bb, c) = (pts[i], pts[j], pts[k]);
                let tri = if (bb - a).cross(c - a).dot(a + bb + c) > 0.0 {
                    [i, j, k]
                } else {
                    [i, k, j]
                };
                b.face_with_normals(&tri.map(|v| ids[v]), &tri.map(|v| pts[v]), m);
                faces += 1;
            }
        }
    }
    assert_eq!(faces, 20);
    b.light(Light::Point {
        position: Vec3::new(2.0, 3.0, 4.0),
        intensity: Vec3::splat(0.8),
        attenuation: Vec3::new(1.0, 0.0, 0.0),
    });
    b.light(Light::Directional {
        direction: Vec3::new(1.0, 0.5, -1.0),
        intensity: Vec3::splat(0.3),
    });
    b.ambient(Vec3::splat(0.2));
    raster_core::Shot {
        scene: b.build().unwrap(),
        camera: raster_core::Camera::new(
            DVec3::new(0.4, 0.3, 3.5),
            DVec3::ZERO,
            DVec3::Y,
            raster_core::Projection::Perspective { fovy_deg: 40.0 },
            0.5,
            10.0,
        )
        .unwrap(),
        width,
        height,
    }
}

/// Phong's interpolated normal, checked on its own. On the icosahedron with exact sphere
/// normals at its corners, at every visible pixel the normal must be the closed form:
/// the corner normals weighted by the screen barycentrics of the pixel centre in the
/// projected triangle (linear interpolation in the image), renormalised; the image must be
/// the model (written out here in RGB) at the exact point with that normal. Twenty faces
/// bend the normal far from the face's: most pixels are more than 5 degrees off it, and there
/// the face normal gives a visibly different colour.
#[test]
fn phong_interpolates_the_corner_normals_in_the_image_and_renormalises() {
    let shot = normal_sphere(64, 64);
    let scene = &shot.scene;
    let view = shot.view().unwrap();
    let vis = ZBuffer::default().render(&view).visible;
    let shader = Shader::new(
        scene,
        ShadeOptions {
            shading: Shading::Phong,
            normals: NormalSource::Obj,
            ..ShadeOptions::default()
        },
    )
    .unwrap();
    let img = shader.shade(&view, &vis).image;
    let vp = view.view_positions();
    let face_n = face_normals(scene);
    let eye = view.camera().eye();
    let (mut checked, mut bent) = (0, 0);
    for y in 0..vis.height() {
        for x in 0..vis.width() {
            let f = vis.ids().get(x, y);
            if f == BACKGROUND {
                continue;
            }
            let Some(p) = exact_point(&view, f, x, y) else {
                continue;
            };
            let verts = scene.face_vertices(f);
            let pts: Vec<DVec2> = verts
                .iter()
                .map(|&i| view.project(vp[i as usize]))
                .collect();
            let c = DVec2::new(f64::from(x) + 0.5, f64::from(y) + 0.5);
            let (e1, e2) = (pts[1] - pts[0], pts[2] - pts[0]);
            let d = e1.perp_dot(e2);
            let b1 = (c - pts[0]).perp_dot(e2) / d;
            let b2 = e1.perp_dot(c - pts[0]) / d;
            let b = [1.0 - b1 - b2, b1, b2];
            let n: DVec3 = verts
                .iter()
                .zip(b)
                .map(|(&i, w)| scene.positions()[i as usize].as_dvec3().normalize() * w)
                .sum::<DVec3>()
                .normalize();
            let v = (eye - p).normalize();
            let m = scene.faces()[f as usize].material;
            let want = rgb_model(scene, m, p, n, v);
            let got = Vec3::from(img.get(x, y));
            assert!(
                (got - want).abs().max_element() <= 1e-4 * want.max_element().max(1.0),
                "({x}, {y}): {got} vs {want}"
            );
            checked += 1;
            let nf = face_n[f as usize];
            let flat = rgb_model(scene, m, p, nf, v);
            if n.angle_between(nf).to_degrees() > 5.0 && (flat - want).abs().max_element() > 1e-2 {
                bent += 1;
            }
        }
    }
    assert!(
        checked > 1000 && bent > checked / 2,
        "{checked} checked, {bent} bent"
    );
}

/// Gouraud over a quad against bilinear interpolation. A rectangle facing an orthographic
/// camera squarely projects to an axis-aligned rectangle, where the scanline rule (along
/// the two vertical edges, then along the span) is exactly bilinear interpolation of the
/// corner intensities in the rectangle's own coordinates (s, t). A point light close to it
/// makes the four corner intensities (the model written out here, at each corner) differ.
#[test]
fn gouraud_over_a_rectangle_is_bilinear_in_its_corners() {
    let mut b = raster_core::SceneBuilder::new();
    let m = b.material(raster_core::Material {
        ka: Vec3::splat(0.1),
        kd: Vec3::new(0.7, 0.6, 0.5),
        ks: Vec3::splat(0.3),
        ns: 8.0,
        illum: 2,
        ..raster_core::Material::default()
    });
    let corners = [[-1.5f32, -1.0], [1.5, -1.0], [1.5, 1.0], [-1.5, 1.0]];
    let ids = corners.map(|[x, y]| b.position(Vec3::new(x, y, -5.0)));
    b.face(&ids, m);
    b.light(Light::Point {
        position: Vec3::new(-1.2, 0.7, -4.0),
        intensity: Vec3::ONE,
        attenuation: Vec3::new(0.5, 0.0, 0.5),
    });
    b.ambient(Vec3::splat(0.2));
    let shot = raster_core::Shot {
        scene: b.build().unwrap(),
        camera: raster_core::Camera::new(
            DVec3::ZERO,
            DVec3::NEG_Z,
            DVec3::Y,
            raster_core::Projection::Orthographic { height: 2.4 },
            0.1,
            100.0,
        )
        .unwrap(),
        width: 48,
        height: 36,
    };
    let scene = &shot.scene;
    let view = shot.view().unwrap();
    let vis = ZBuffer::default().render(&view).visible;
    let shader = Shader::new(
        scene,
        ShadeOptions {
            shading: Shading::Gouraud,
            normals: NormalSource::Face,
            ..ShadeOptions::default()
        },
    )
    .unwrap();
    let img = shader.shade(&view, &vis).image;
    let v = DVec3::Z;
    let val: Vec<Vec3> = corners
        .iter()
        .map(|&[x, y]| {
            rgb_model(
                scene,
                m,
                DVec3::new(f64::from(x), f64::from(y), -5.0),
                DVec3::Z,
                v,
            )
        })
        .collect();
    let spread = val.iter().map(|c| c.x).fold(0.0f32, f32::max)
        - val.iter().map(|c| c.x).fold(f32::INFINITY, f32::min);
    assert!(spread > 0.5, "{val:?}");
    // The rectangle in pixels: x from -1.5 to 1.5 and y from 1 to -1 over 48 x 36 pixels of
    // 2.4 / 36 world units.
    let px = 36.0 / 2.4;
    let (x0, x1) = (24.0 - 1.5 * px, 24.0 + 1.5 * px);
    let (y0, y1) = (18.0 + px, 18.0 - px);
    let mut checked = 0;
    for y in 0..vis.height() {
        for x in 0..vis.width() {
            if vis.ids().get(x, y) == BACKGROUND {
                continue;
            }
            let s = (f64::from(x) + 0.5 - x0) / (x1 - x0);
            let t = (f64::from(y) + 0.5 - y0) / (y1 - y0);
            let (s, t) = (s as f32, t as f32);
            let want = val[0] * (1.0 - s) * (1.0 - t)
                + val[1] * s * (1.0 - t)
                + val[2] * s * t
                + val[3] * (1.0 - s) * t;
            let got = Vec3::from(img.get(x, y));
            assert!(
                (got - want).abs().max_element() <= 1e-4,
                "({x}, {y}): {got} vs {want}"
            );
            checked += 1;
        }
    }
    assert_eq!(checked, 45 * 30);
}

/// A wavy height field of 2 x 24 x 24 small triangles (a dense mesh: faces of a few pixels),
/// and, beside it, polygons of many sides: a regular 40-gon (monotone in y), a ten-pointed
/// star of 20 corners and a comb of 11 (neither monotone), all tilted in perspective and lit
/// close by, so that the corner values differ.
fn dense_and_many_sided(width: u32, height: u32) -> raster_core::Shot {
    let mut b = raster_core::SceneBuilder::new();
    let m = b.material(raster_core::Material {
        ka: Vec3::splat(0.1),
        kd: Vec3::new(0.7, 0.6, 0.5),
        ks: Vec3::splat(0.4),
        ns: 16.0,
        illum: 2,
        ..raster_core::Material::default()
    });
    let n = 24;
    let at = |i: usize, j: usize| {
        let (x, y) = (
            i as f32 / n as f32 * 2.0 - 2.2,
            j as f32 / n as f32 * 2.0 - 1.0,
        );
        Vec3::new(x, y, 0.25 * (3.0 * x).sin() * (2.0 * y).cos())
    };
    let mut grid = vec![0u32; (n + 1) * (n + 1)];
    for j in 0..=n {
        for i in 0..=n {
            grid[j * (n + 1) + i] = b.position(at(i, j));
        }
    }
    for j in 0..n {
        for i in 0..n {
            let v = |di: usize, dj: usize| grid[(j + dj) * (n + 1) + i + di];
            b.face(&[v(0, 0), v(1, 0), v(1, 1)], m);
            b.face(&[v(0, 0), v(1, 1), v(0, 1)], m);
        }
    }
    let place = |b: &mut raster_core::SceneBuilder, pts: &[[f32; 2]], c: [f32; 2], z: f32| {
        let ids: Vec<u32> = pts
            .iter()
            .map(|p| b.position(Vec3::new(c[0] + p[0], c[1] + p[1], z + 0.3 * p[1])))
            .collect();
        b.face(&ids, m);
    };
    let gon: Vec<[f32; 2]> = (0..40)
        .map(|k| {
            let a = k as f32 / 40.0 * std::f32::consts::TAU;
            [0.45 * a.cos(), 0.45 * a.sin()]
        })
        .collect();
    place(&mut b, &gon, [0.9, 0.5], 0.1);
    let star: Vec<[f32; 2]> = (0..20)
        .map(|k| {
            let a = k as f32 / 20.0 * std::f32::consts::TAU + 0.1;
            let r = if k % 2 == 0 { 0.5 } else { 0.2 };
            [r * a.cos(), r * a.sin()]
        })
        .collect();
    place(&mut b, &star, [0.9, -0.5], 0.0);
    let comb = [
        [-0.25, 0.1],
        [-0.15, 0.5],
        [-0.5, 0.5],
        [-0.5, -0.5],
        [0.5, -0.5],
        [0.5, 0.5],
        [0.15, 0.5],
        [0.25, 0.1],
        [0.05, 0.1],
        [0.0, 0.5],
        [-0.05, 0.1],
    ];
    place(&mut b, &comb, [1.9, 0.0], -0.2);
    b.light(Light::Point {
        position: Vec3::new(0.3, 0.6, 1.2),
        intensity: Vec3::splat(0.9),
        attenuation: Vec3::new(0.2, 0.0, 0.8),
    });
    b.ambient(Vec3::splat(0.1));
    raster_core::Shot {
        scene: b.build().unwrap(),
        camera: raster_core::Camera::new(
            DVec3::new(-0.2, -1.2, 3.2),
            DVec3::new(0.0, 0.0, 0.0),
            DVec3::Y,
            raster_core::Projection::Perspective { fovy_deg: 60.0 },
            0.5,
            20.0,
        )
        .unwrap(),
        width,
        height,
    }
}

/// Incremental interpolation ([`Interpolation::Screen`]: each face's outline walked scanline
/// by scanline, the edge crossings stepped down the edges, the spans along x) is the closed
/// form ([`Interpolation::ScreenClosed`]) within rounding, on the Cornell box's quads, on
/// dense meshes (Spot; a height field of small triangles), on the platonic solids and on
/// polygons of 11 to 40 sides, concave ones among them.
///
/// The bound. Let u = 2^-24 (f32 rounding) and V the largest magnitude of the interpolated
/// values (the corner colours for Gouraud, the unit corner normals for Phong: V = 1). An edge
/// crossing's value is the closed form at the edge's first row in its band (the same
/// operations as the closed form's: equal), then j <= `STEP_BAND` - 1 additions of the
/// edge's increment; the increment `(vb - va) * (1 / dy)` is off by at most 3 u of its
/// magnitude and each addition rounds by at most u V, so the crossing is within
/// (j + 3 + 2) u V of the closed form's (whose own rounding is at most 2 u V), its x within
/// j 2^-52 |x| (f64: nothing at this scale). A span's first pixel is the closed form of the
/// two crossings (4 more roundings), and its k-th pixel k additions of the span's increment,
/// off by 3 u of the range over the span (at most 2 V, reached within the span: k |step| <=
/// 2 V) and each rounding by u V: within (k + 6) u V more. So the k-th pixel of a span is
/// within (k + j + 16) u 2V of the closed form, k at most the image width. For Phong the
/// difference is in the interpolated normal (V = 1, before normalising a vector of length at
/// least cos of the largest corner angle, taken here as 1/8), and the model's colour changes
/// by at most (I + 2 n I) per unit change of a unit normal for lights of total intensity I and
/// exponent n.
#[test]
fn incremental_spans_are_the_closed_form_within_rounding() {
    let u = f64::from(f32::EPSILON) / 2.0;
    for (name, shot) in [
        ("cornell_box", testkit::scenes::cornell_box(96, 96)),
        ("spot", testkit::scenes::embedded("spot", 96, 96).unwrap()),
        (
            "platonic",
            testkit::scenes::embedded("platonic_solids", 96, 64).unwrap(),
        ),
        ("dense_and_many_sided", dense_and_many_sided(200, 120)),
        ("concave_face", testkit::scenes::concave_face(96, 96)),
    ] {
        let view = shot.view().unwrap();
        let vis = ZBuffer::default().render(&view).visible;
        if name == "dense_and_many_sided" {
            // The 40-gon, the star and the comb (the last three faces) are in sight, and
            // large.
            let faces = shot.scene.face_count() as u32;
            for f in faces - 3..faces {
                let px = vis.ids().as_slice().iter().filter(|&&i| i == f).count();
                assert!(px > 250, "face {f}: {px} pixels");
            }
        }
        let k = f64::from(view.width());
        let j = f64::from(shading_local::STEP_BAND);
        for shading in [Shading::Gouraud, Shading::Phong] {
            let run = |interpolation| {
                Shader::new(
                    &shot.scene,
                    ShadeOptions {
                        shading,
                        interpolation,
                        ..ShadeOptions::default()
                    },
                )
                .unwrap()
                .shade(&view, &vis)
            };
            let (inc, closed) = (run(Interpolation::Screen), run(Interpolation::ScreenClosed));
            // Most pixels are one increment from their left neighbour where faces are large
            // (the Cornell box); on meshes of small faces, still many; and edges are stepped.
            let steps = inc.report.get("span_steps").unwrap();
            let least = if name == "cornell_box" { 9 } else { 3 };
            assert!(
                steps * 10 > vis.covered() * least,
                "{name} {shading:?}: {}",
                inc.report
            );
            assert!(inc.report.get("edge_steps").unwrap() > 0, "{}", inc.report);
            assert_eq!(closed.report.get("span_steps"), Some(0));
            assert_eq!(closed.report.get("edge_steps"), Some(0));
            let (a, b) = (inc.image.as_slice(), closed.image.as_slice());
            let v_max = b.iter().flatten().fold(0f32, |m, &c| m.max(c.abs())) as f64;
            let lights: f64 = shot
                .scene
                .lights()
                .iter()
                .map(|l| match l {
                    Light::Point { intensity, .. } | Light::Directional { intensity, .. } => {
                        f64::from(intensity.max_element())
                    }
                })
                .sum();
            let ns = shot
                .scene
                .materials()
                .iter()
                .map(|m| f64::from(m.ns))
                .fold(0.0, f64::max);
            let per_unit = match shading {
                Shading::Phong => 8.0 * 2.0 * (lights + 2.0 * ns * lights),
                _ => 2.0 * v_max.max(1.0),
            };
            let bound = (k + j + 16.0) * u * per_unit;
            let worst = a
                .iter()
                .zip(b)
                .flat_map(|(p, q)| (0..3).map(move |c| f64::from((p[c] - q[c]).abs())))
                .fold(0.0, f64::max);
            assert!(
                worst <= bound,
                "{name} {shading:?}: worst {worst:e} against the bound {bound:e}"
            );
            eprintln!("{name} {shading:?}: worst {worst:e}, bound {bound:e}");
        }
    }
}

/// The incremental walk restarts every band of [`shading_local::STEP_BAND`] rows (and the
/// closed form has no state): the image is the same, bit for bit, for 1, 2 or 3 threads.
#[test]
fn images_do_not_depend_on_the_thread_count() {
    let shot = dense_and_many_sided(200, 120);
    let view = shot.view().unwrap();
    let vis = ZBuffer::default().render(&view).visible;
    for shading in [Shading::Gouraud, Shading::Phong] {
        for interpolation in [Interpolation::Screen, Interpolation::ScreenClosed] {
            let shader = Shader::new(
                &shot.scene,
                ShadeOptions {
                    shading,
                    interpolation,
                    ..ShadeOptions::default()
                },
            )
            .unwrap();
            let images: Vec<Vec<u32>> = [1, 2, 3]
                .into_iter()
                .map(|n| {
                    let pool = rayon::ThreadPoolBuilder::new()
                        .num_threads(n)
                        .build()
                        .unwrap();
                    let s = pool.install(|| shader.shade(&view, &vis));
                    s.image
                        .as_slice()
                        .iter()
                        .flatten()
                        .map(|c| c.to_bits())
                        .collect()
                })
                .collect();
            assert!(
                images.windows(2).all(|w| w[0] == w[1]),
                "{shading:?} {interpolation:?}"
            );
        }
    }
}

/// Band-wise shading ([`Shader::shade_rows`], over the scanline z-buffer's bands of whole
/// `STEP_BAND` row groups) equals whole-frame shading bit for bit, for every shading and
/// interpolation, with the bands' triangles and without them (found per band), the last
/// band shorter (heights 64 and 48 against bands of 32, 64 and 96 rows); a band that
/// starts elsewhere is refused.
#[test]
fn band_wise_shading_equals_whole_frame_shading_bit_for_bit() {
    use std::num::NonZeroU32;
    use visibility_image::ScanlineZBuffer;
    let bits = |img: &raster_core::Buffer<[f32; 3]>| -> Vec<[u32; 3]> {
        img.as_slice().iter().map(|p| p.map(f32::to_bits)).collect()
    };
    for (name, shot) in scenes() {
        let view = shot.view().unwrap();
        let whole = ZBuffer::default().render(&view).visible;
        for shading in [Shading::Flat, Shading::Gouraud, Shading::Phong] {
            for interpolation in [
                Interpolation::Screen,
                Interpolation::ScreenClosed,
                Interpolation::Perspective,
            ] {
                let shader = Shader::new(
                    &shot.scene,
                    ShadeOptions {
                        shading,
                        interpolation,
                        ..ShadeOptions::default()
                    },
                )
                .unwrap();
                let expected = bits(&shader.shade(&view, &whole).image);
                for (rows, strip) in [(32, false), (32, true), (64, false), (96, true)] {
                    let m = ScanlineZBuffer::with_band(NonZeroU32::new(rows).unwrap());
                    let mut got = Vec::new();
                    m.render_bands(&view, |y0, band| {
                        let band = if strip {
                            raster_core::VisibleSet::from_parts(
                                band.ids().clone(),
                                band.depth().clone(),
                            )
                            .unwrap()
                        } else {
                            band
                        };
                        got.extend(bits(&shader.shade_rows(&view, y0, &band).image));
                        Ok::<(), ()>(())
                    })
                    .unwrap();
                    assert!(
                        got == expected,
                        "{name} {shading:?} {interpolation:?}: bands of {rows} rows \
                         (triangles stripped: {strip}) differ from the whole frame"
                    );
                }
            }
        }
    }
}

#[test]
#[should_panic(expected = "multiple of STEP_BAND")]
fn a_band_off_the_step_band_grid_is_refused() {
    let shot = testkit::scenes::cornell_box(16, 64);
    let view = shot.view().unwrap();
    let vis = ZBuffer::default().render(&view).visible;
    let band = raster_core::VisibleSet::from_parts(
        raster_core::Buffer::from_vec(16, 8, vis.ids().as_slice()[16 * 8..16 * 16].to_vec())
            .unwrap(),
        raster_core::Buffer::from_vec(16, 8, vis.depth().as_slice()[16 * 8..16 * 16].to_vec())
            .unwrap(),
    )
    .unwrap();
    let shader = Shader::new(&shot.scene, ShadeOptions::default()).unwrap();
    let _ = shader.shade_rows(&view, 8, &band);
}
