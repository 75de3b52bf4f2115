//! Scenes for verify, tests and benches: the embedded models and generated adversarial
//! cases (random intersecting triangles, interpenetrating boxes, polygons crossing near and
//! far, edges through pixel centres, an orthographic view, a concave face).

use glam::{DVec3, Quat, Vec3};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use raster_core::{Camera, Light, Material, Projection, SceneBuilder, Shot};

use crate::meshes::{add_box, add_transformed_box};

/// A named shot of a suite.
#[derive(Debug, Clone)]
pub struct Case {
    /// Stable name (used in tables and file names).
    pub name: String,
    /// The shot.
    pub shot: Shot,
}

fn persp(eye: [f64; 3], target: [f64; 3], fovy: f64, near: f64, far: f64) -> Camera {
    Camera::new(
        DVec3::from(eye),
        DVec3::from(target),
        DVec3::Y,
        Projection::Perspective { fovy_deg: fovy },
        near,
        far,
    )
    .expect("valid camera")
}

fn materials(b: &mut SceneBuilder, n: usize, rng: &mut ChaCha8Rng) -> Vec<u32> {
    (0..n)
        .map(|i| {
            b.material(Material {
                name: format!("m{i}"),
                kd: Vec3::new(
                    rng.random_range(0.2..1.0),
                    rng.random_range(0.2..1.0),
                    rng.random_range(0.2..1.0),
                ),
                ..Material::default()
            })
        })
        .collect()
}

fn lit(b: &mut SceneBuilder) {
    b.ambient(Vec3::splat(0.05));
    b.light(Light::Point {
        position: Vec3::new(-4.0, 6.0, 8.0),
        intensity: Vec3::splat(0.9),
        attenuation: Vec3::new(1.0, 0.0, 0.0),
    });
    b.light(Light::Directional {
        direction: Vec3::new(-1.0, -1.0, -0.5),
        intensity: Vec3::splat(0.25),
    });
}

fn shot(b: SceneBuilder, camera: Camera, width: u32, height: u32) -> Shot {
    Shot {
        scene: b.build().expect("generated scene is valid"),
        camera,
        width,
        height,
    }
}

/// The embedded Cornell box at the given size.
///
/// # Panics
/// Never: the scene is valid by construction (a failure is a bug in testkit).
#[must_use]
pub fn cornell_box(width: u32, height: u32) -> Shot {
    embedded("cornell_box", width, height).expect("embedded")
}

/// An embedded model (see [`crate::embedded::MODELS`]) at the given size.
#[must_use]
pub fn embedded(name: &str, width: u32, height: u32) -> Option<Shot> {
    let mut s = crate::embedded::load(name)?.shot;
    s.width = width;
    s.height = height;
    Some(s)
}

/// `n` random triangles in a unit cube in front of the camera: they intersect each other.
#[must_use]
pub fn random_triangles(seed: u64, n: usize, width: u32, height: u32) -> Shot {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut b = SceneBuilder::new();
    let mats = materials(&mut b, 4, &mut rng);
    for i in 0..n {
        let c = Vec3::new(
            rng.random_range(-1.0..1.0),
            rng.random_range(-1.0..1.0),
            rng.random_range(-1.0..1.0),
        );
        let v: Vec<u32> = (0..3)
            .map(|_| {
                let d = Vec3::new(
                    rng.random_range(-0.6..0.6),
                    rng.random_range(-0.6..0.6),
                    rng.random_range(-0.6..0.6),
                );
                b.position(c + d)
            })
            .collect();
        b.face(&v, mats[i % mats.len()]);
    }
    lit(&mut b);
    shot(
        b,
        persp([0.3, 0.4, 4.0], [0.0, 0.0, 0.0], 45.0, 1.0, 8.0),
        width,
        height,
    )
}

/// Boxes rotated at random and pushed into each other.
#[must_use]
pub fn interpenetrating_boxes(seed: u64, width: u32, height: u32) -> Shot {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut b = SceneBuilder::new();
    let mats = materials(&mut b, 6, &mut rng);
    for (i, &m) in mats.iter().enumerate() {
        let q = Quat::from_euler(
            glam::EulerRot::XYZ,
            rng.random_range(0.0..3.0),
            rng.random_range(0.0..3.0),
            rng.random_range(0.0..3.0),
        );
        let c = Vec3::new(
            rng.random_range(-0.5..0.5),
            rng.random_range(-0.5..0.5),
            rng.random_range(-0.5..0.5),
        );
        let s = 0.3 + 0.1 * i as f32;
        add_transformed_box(
            &mut b,
            Vec3::splat(-s),
            Vec3::new(s, s * 0.6, s * 1.4),
            m,
            |p| q * p + c,
        );
    }
    lit(&mut b);
    shot(
        b,
        persp([1.0, 1.5, 4.0], [0.0, 0.0, 0.0], 40.0, 1.5, 7.0),
        width,
        height,
    )
}

/// A floor from behind the eye to beyond the far plane, a wall crossing the near plane at a
/// grazing angle and a box cut by the far plane.
#[must_use]
pub fn near_far_crossing(width: u32, height: u32) -> Shot {
    let mut b = SceneBuilder::new();
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let m = materials(&mut b, 3, &mut rng);
    let floor = [
        [-50.0, -1.0, 20.0],
        [50.0, -1.0, 20.0],
        [50.0, -1.0, -200.0],
        [-50.0, -1.0, -200.0],
    ]
    .map(|p| b.position(Vec3::from(p)));
    b.face(&floor, m[0]);
    // A wall at a grazing angle through the near plane (eye at z = 5, near = 0.5).
    let wall = [
        [-3.0, -1.0, 6.0],
        [0.6, -1.0, -30.0],
        [0.6, 3.0, -30.0],
        [-3.0, 3.0, 6.0],
    ]
    .map(|p| b.position(Vec3::from(p)));
    b.face(&wall, m[1]);
    add_box(
        &mut b,
        Vec3::new(0.8, -1.0, -26.0),
        Vec3::new(3.0, 1.5, -18.0),
        m[2],
    );
    lit(&mut b);
    shot(
        b,
        persp([0.0, 0.0, 5.0], [0.0, 0.0, 0.0], 60.0, 0.5, 28.0),
        width,
        height,
    )
}

/// An orthographic camera with one world unit per pixel: vertices and edges lie exactly on
/// pixel centres and edges run through rows and columns of centres.
///
/// # Panics
/// Never: the scene is valid by construction (a failure is a bug in testkit).
#[must_use]
pub fn edges_through_centres(width: u32, height: u32) -> Shot {
    let mut b = SceneBuilder::new();
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    let m = materials(&mut b, 3, &mut rng);
    let (w, h) = (width as f32, height as f32);
    // World x, y = pixel centre coordinates, y up: world (x, y) -> pixel (x + w/2, h/2 - y).
    let centre = |px: f32, py: f32, z: f32| Vec3::new(px - w / 2.0, h / 2.0 - py, z);
    // A grid of triangle pairs whose corners are pixel centres.
    let step = (width.min(height) / 4).max(1) as f32;
    let mut y = 0.5;
    let mut k = 0;
    while y + step < h {
        let mut x = 0.5;
        while x + step < w {
            let z = -1.0 - (k % 3) as f32 * 0.25;
            let a = b.position(centre(x, y, z));
            let bb = b.position(centre(x + step, y, z));
            let c = b.position(centre(x + step, y + step, z));
            let d = b.position(centre(x, y + step, z));
            b.face(&[a, bb, c], m[k % 3]);
            b.face(&[a, c, d], m[(k + 1) % 3]);
            k += 1;
            x += step;
        }
        y += step;
    }
    // A diagonal sliver in front whose edges pass through centres.
    let s = [
        centre(0.5, 0.5, -0.5),
        centre(w - 0.5, h - 0.5, -0.5),
        centre(w - 0.5, h - 1.5, -0.5),
    ]
    .map(|p| b.position(p));
    b.face(&s, m[2]);
    lit(&mut b);
    let cam = Camera::new(
        DVec3::new(0.0, 0.0, 0.0),
        DVec3::new(0.0, 0.0, -1.0),
        DVec3::Y,
        Projection::Orthographic {
            height: f64::from(height),
        },
        0.1,
        10.0,
    )
    .expect("valid camera");
    shot(b, cam, width, height)
}

/// The platonic solids through an orthographic camera.
///
/// # Panics
/// Never: the scene is valid by construction (a failure is a bug in testkit).
#[must_use]
pub fn orthographic(width: u32, height: u32) -> Shot {
    let mut s = embedded("platonic_solids", width, height).expect("embedded");
    s.camera = Camera::new(
        DVec3::new(2.0, 6.0, 11.5),
        DVec3::new(0.29, 0.87, 0.0),
        DVec3::Y,
        Projection::Orthographic { height: 6.0 },
        8.0,
        19.0,
    )
    .expect("valid camera");
    s
}

/// A concave comb-shaped polygon (one face) in front of a tilted quad that pokes through
/// its notches.
#[must_use]
pub fn concave_face(width: u32, height: u32) -> Shot {
    let mut b = SceneBuilder::new();
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    let m = materials(&mut b, 2, &mut rng);
    // Comb: base along the bottom, three teeth up; v0 sits at a notch so the fan is invalid.
    let comb = [
        [-0.5, 0.2],
        [-0.3, 1.0],
        [-1.0, 1.0],
        [-1.0, -1.0],
        [1.0, -1.0],
        [1.0, 1.0],
        [0.3, 1.0],
        [0.5, 0.2],
        [0.1, 0.2],
        [0.0, 1.0],
        [-0.1, 0.2],
    ];
    let ids: Vec<u32> = comb
        .iter()
        .map(|p| b.position(Vec3::new(p[0], p[1], 0.0)))
        .collect();
    b.face(&ids, m[0]);
    let back = [
        [-1.2, -0.5, -0.6],
        [1.2, -0.5, -0.6],
        [1.2, 1.3, 0.4],
        [-1.2, 1.3, 0.4],
    ]
    .map(|p| b.position(Vec3::from(p)));
    b.face(&back, m[1]);
    lit(&mut b);
    shot(
        b,
        persp([0.2, 0.1, 4.0], [0.0, 0.1, 0.0], 40.0, 1.0, 10.0),
        width,
        height,
    )
}

/// A boolean operation of two closed objects: a box `a` and an icosphere `b` through it, on a
/// floor (a third object, drawn as it is).
#[must_use]
pub fn csg_pair(op: raster_core::CsgOp, width: u32, height: u32) -> Shot {
    let mut b = SceneBuilder::new();
    let mut rng = ChaCha8Rng::seed_from_u64(21);
    let m = materials(&mut b, 3, &mut rng);
    b.object("a");
    let q = Quat::from_euler(glam::EulerRot::XYZ, 0.3, 0.5, 0.1);
    add_transformed_box(&mut b, Vec3::splat(-0.6), Vec3::splat(0.6), m[0], |p| q * p);
    b.object("b");
    crate::meshes::add_icosphere(&mut b, 3, m[1], |p| p * 0.75 + Vec3::new(0.35, 0.3, 0.4));
    b.object("floor");
    let f = [[-3.0, -3.0], [3.0, -3.0], [3.0, 3.0], [-3.0, 3.0]]
        .map(|v| b.position(Vec3::new(v[0], -1.2, v[1])));
    b.face(&[f[0], f[3], f[2], f[1]], m[2]);
    b.csg(raster_core::Csg { op, a: 0, b: 1 });
    lit(&mut b);
    shot(
        b,
        persp([1.2, 1.6, 3.6], [0.0, -0.1, 0.0], 45.0, 1.0, 9.0),
        width,
        height,
    )
}

/// The floor of the CSG scenes: one quad at `y`, a third object drawn as it is.
fn csg_floor(b: &mut SceneBuilder, y: f32, material: u32) {
    b.object("floor");
    let f = [[-3.0, -3.0], [3.0, -3.0], [3.0, 3.0], [-3.0, 3.0]]
        .map(|v| b.position(Vec3::new(v[0], y, v[1])));
    b.face(&[f[0], f[3], f[2], f[1]], material);
}

/// Two boxes: an axis-aligned block `a` and a longer, thinner box `b`, rotated, that pokes
/// out of both ends of it, on a floor; `a op b`.
#[must_use]
pub fn csg_boxes(op: raster_core::CsgOp, width: u32, height: u32) -> Shot {
    let mut b = SceneBuilder::new();
    let mut rng = ChaCha8Rng::seed_from_u64(22);
    let m = materials(&mut b, 3, &mut rng);
    b.object("block");
    add_box(
        &mut b,
        Vec3::new(-0.7, -0.5, -0.6),
        Vec3::new(0.7, 0.5, 0.6),
        m[0],
    );
    b.object("beam");
    let q = Quat::from_euler(glam::EulerRot::XYZ, 0.35, 0.6, 0.2);
    add_transformed_box(
        &mut b,
        Vec3::new(-0.25, -0.22, -1.1),
        Vec3::new(0.25, 0.22, 1.1),
        m[1],
        |p| q * p + Vec3::new(0.05, 0.08, 0.0),
    );
    csg_floor(&mut b, -1.2, m[2]);
    b.csg(raster_core::Csg { op, a: 0, b: 1 });
    lit(&mut b);
    shot(
        b,
        persp([1.4, 1.5, 3.4], [0.0, -0.1, 0.0], 45.0, 1.0, 9.0),
        width,
        height,
    )
}

/// A thin slab `a` and an icosphere `b` (320 faces) thicker than it, poking out of both its
/// faces, on a floor; `a op b` (the difference is a slab with a round hole whose wall is the
/// sphere's).
#[must_use]
pub fn csg_slab_sphere(op: raster_core::CsgOp, width: u32, height: u32) -> Shot {
    let mut b = SceneBuilder::new();
    let mut rng = ChaCha8Rng::seed_from_u64(23);
    let m = materials(&mut b, 3, &mut rng);
    b.object("slab");
    add_box(
        &mut b,
        Vec3::new(-0.9, -0.6, -0.25),
        Vec3::new(0.9, 0.6, 0.25),
        m[0],
    );
    b.object("sphere");
    crate::meshes::add_icosphere(&mut b, 2, m[1], |p| p * 0.5 + Vec3::new(0.2, 0.05, 0.0));
    csg_floor(&mut b, -1.0, m[2]);
    b.csg(raster_core::Csg { op, a: 0, b: 1 });
    lit(&mut b);
    shot(
        b,
        persp([1.0, 1.1, 3.2], [0.0, 0.0, 0.0], 45.0, 1.0, 9.0),
        width,
        height,
    )
}

/// The bore's camera: oblique to the bore's axis (z), so its inner walls show and some rays
/// pass through it.
fn bore_camera(projection: Projection) -> Camera {
    Camera::new(
        DVec3::new(0.9, 0.7, 4.0),
        DVec3::new(0.0, 0.0, 0.0),
        DVec3::Y,
        projection,
        1.0,
        9.0,
    )
    .expect("valid camera")
}

/// A square bore: a block `a` minus a longer, thinner box `b` along z that pokes out of
/// both its faces, seen obliquely in perspective: the bore's inner walls (faces of `b`) are
/// visible, and the background through it.
#[must_use]
pub fn csg_bore(width: u32, height: u32) -> Shot {
    let mut b = SceneBuilder::new();
    let mut rng = ChaCha8Rng::seed_from_u64(24);
    let m = materials(&mut b, 2, &mut rng);
    b.object("block");
    add_box(
        &mut b,
        Vec3::new(-1.0, -0.7, -0.6),
        Vec3::new(1.0, 0.7, 0.6),
        m[0],
    );
    b.object("bore");
    add_box(
        &mut b,
        Vec3::new(-0.3, -0.26, -1.3),
        Vec3::new(0.32, 0.28, 1.3),
        m[1],
    );
    b.csg(raster_core::Csg {
        op: raster_core::CsgOp::Difference,
        a: 0,
        b: 1,
    });
    lit(&mut b);
    shot(
        b,
        bore_camera(Projection::Perspective { fovy_deg: 40.0 }),
        width,
        height,
    )
}

/// [`csg_bore`] through an orthographic camera.
#[must_use]
pub fn csg_bore_orthographic(width: u32, height: u32) -> Shot {
    let mut s = csg_bore(width, height);
    s.camera = bore_camera(Projection::Orthographic { height: 3.0 });
    s
}

/// The eye inside the first operand: a large box `a` around the camera and an icosphere `b`
/// in front of it; `a op b`. Every ray starts inside `a`, so what is seen depends on the
/// state a ray starts in: the sphere's near side for the intersection, its far side (the
/// wall of a cavity) for the difference, nothing for the union.
#[must_use]
pub fn csg_eye_inside(op: raster_core::CsgOp, width: u32, height: u32) -> Shot {
    let mut b = SceneBuilder::new();
    let mut rng = ChaCha8Rng::seed_from_u64(25);
    let m = materials(&mut b, 2, &mut rng);
    b.object("room");
    add_box(
        &mut b,
        Vec3::new(-4.0, -3.5, -4.5),
        Vec3::new(4.5, 4.0, 4.0),
        m[0],
    );
    b.object("sphere");
    crate::meshes::add_icosphere(&mut b, 2, m[1], |p| p * 0.8 + Vec3::new(0.1, -0.05, 0.0));
    b.csg(raster_core::Csg { op, a: 0, b: 1 });
    lit(&mut b);
    shot(
        b,
        persp([0.3, 0.4, 2.5], [0.0, 0.0, 0.0], 50.0, 0.5, 9.0),
        width,
        height,
    )
}

/// The scenes of boolean operations of convex operands that the closed-form oracle
/// ([`crate::csg_oracle`]) answers: union, intersection and difference of two boxes, of a
/// slab and a sphere, and of [`csg_pair`]'s box and sphere; the bore in perspective and
/// orthographic; the boxes' intersection orthographic; the eye inside the first operand
/// (intersection and difference).
///
/// # Panics
/// Never: the scenes are valid by construction (a failure is a bug in testkit).
#[must_use]
pub fn csg_cases(width: u32, height: u32) -> Vec<Case> {
    use raster_core::CsgOp::{Difference, Intersection, Union};
    let mut v = Vec::new();
    for (op, name) in [
        (Union, "union"),
        (Intersection, "intersection"),
        (Difference, "difference"),
    ] {
        for (scene, shot) in [
            ("csg-boxes", csg_boxes(op, width, height)),
            ("csg-slab-sphere", csg_slab_sphere(op, width, height)),
            ("csg-pair", csg_pair(op, width, height)),
        ] {
            v.push(Case {
                name: format!("{scene}-{name}"),
                shot,
            });
        }
    }
    let mut ortho = csg_boxes(Intersection, width, height);
    ortho.camera = Camera::new(
        DVec3::new(1.4, 1.5, 3.4),
        DVec3::new(0.0, -0.1, 0.0),
        DVec3::Y,
        Projection::Orthographic { height: 3.2 },
        1.0,
        9.0,
    )
    .expect("valid camera");
    v.push(Case {
        name: "csg-boxes-intersection-orthographic".into(),
        shot: ortho,
    });
    for (op, name) in [(Intersection, "intersection"), (Difference, "difference")] {
        v.push(Case {
            name: format!("csg-eye-inside-{name}"),
            shot: csg_eye_inside(op, width, height),
        });
    }
    v.push(Case {
        name: "csg-bore".into(),
        shot: csg_bore(width, height),
    });
    v.push(Case {
        name: "csg-bore-orthographic".into(),
        shot: csg_bore_orthographic(width, height),
    });
    v
}

/// The Cornell box with a mirror for its tall block (`illum` 3) and a glass sphere (`illum`
/// 7, `Ni` 1.5, `d` 0) floating above the short block, closed by a blue wall just behind
/// the camera (seen only in reflections): the ray tracer's scene. The same
/// scene is in the repository as `scenes/cornell_mirror_glass.toml` (with its OBJ and MTL).
///
/// # Panics
/// Never: the scene is valid by construction (a failure is a bug in testkit).
#[must_use]
pub fn cornell_mirror_glass(width: u32, height: u32) -> Shot {
    let base = crate::embedded::load("cornell_box").expect("embedded").shot;
    let s = &base.scene;
    let mut b = SceneBuilder::new();
    let ids: Vec<u32> = s.positions().iter().map(|&p| b.position(p)).collect();
    for m in s.materials() {
        b.material(m.clone());
    }
    let mirror = b.material(Material {
        name: "mirror".into(),
        ka: Vec3::splat(0.02),
        kd: Vec3::splat(0.02),
        ks: Vec3::splat(0.9),
        ns: 400.0,
        illum: 3,
        ..Material::default()
    });
    let glass = b.material(Material {
        name: "glass".into(),
        ka: Vec3::ZERO,
        kd: Vec3::ZERO,
        ks: Vec3::splat(0.5),
        ns: 300.0,
        ni: 1.5,
        dissolve: 0.0,
        illum: 7,
        ..Material::default()
    });
    let objects = s.objects();
    for f in 0..s.face_count() as u32 {
        let obj = objects
            .iter()
            .find(|o| o.first_face <= f && f < o.first_face + o.face_count);
        if let Some(o) = obj.filter(|o| o.first_face == f) {
            b.object(o.name.clone());
        }
        let material = if obj.is_some_and(|o| o.name == "tall_block") {
            mirror
        } else {
            s.faces()[f as usize].material
        };
        let v: Vec<u32> = s
            .face_vertices(f)
            .iter()
            .map(|&i| ids[i as usize])
            .collect();
        b.face(&v, material);
    }
    b.object("glass_sphere");
    crate::meshes::add_icosphere(&mut b, 3, glass, |p| {
        p * 75.0 + Vec3::new(186.0, 245.0, 169.0)
    });
    // A wall just behind the camera, facing the box, wide enough to catch every ray that
    // leaves the box's open side: seen only in reflections.
    let blue = b.material(Material {
        name: "blue".into(),
        ka: Vec3::new(0.15, 0.25, 0.6),
        kd: Vec3::new(0.15, 0.25, 0.6),
        ..Material::default()
    });
    b.object("front_wall");
    let q = [
        [-3000.0, -3000.0],
        [3556.0, -3000.0],
        [3556.0, 3548.8],
        [-3000.0, 3548.8],
    ]
    .map(|[x, y]| b.position(Vec3::new(x, y, -810.0)));
    b.face(&[q[0], q[1], q[2], q[3]], blue);
    for l in s.lights() {
        b.light(*l);
    }
    b.ambient(s.ambient());
    shot(b, base.camera, width, height)
}

/// A half-transparent pane (MTL `d` 0.5) in front of an opaque one, partly overlapping, for
/// transparency through the O-buffer.
#[must_use]
pub fn transparent_panes(width: u32, height: u32) -> Shot {
    let mut b = SceneBuilder::new();
    let back = b.material(Material {
        name: "back".into(),
        kd: Vec3::new(0.9, 0.2, 0.1),
        ka: Vec3::new(0.9, 0.2, 0.1),
        ..Material::default()
    });
    let glass = b.material(Material {
        name: "glass".into(),
        kd: Vec3::new(0.1, 0.3, 0.9),
        ka: Vec3::new(0.1, 0.3, 0.9),
        dissolve: 0.5,
        ..Material::default()
    });
    let quad = |b: &mut SceneBuilder, x0: f32, x1: f32, z: f32, m: u32| {
        let v = [[x0, -1.0], [x1, -1.0], [x1, 1.0], [x0, 1.0]]
            .map(|p| b.position(Vec3::new(p[0], p[1], z)));
        b.face(&v, m);
    };
    quad(&mut b, -1.5, 0.5, -1.0, back);
    quad(&mut b, -0.5, 1.5, 0.0, glass);
    lit(&mut b);
    shot(
        b,
        persp([0.0, 0.0, 5.0], [0.0, 0.0, 0.0], 45.0, 1.0, 10.0),
        width,
        height,
    )
}

/// The embedded Cornell box with Spot flying around inside it: `t` in [0, 1) goes once
/// round a circle under the light. The Cornell box's objects come first (the static part:
/// [`cornell_box_objects`]), Spot is the last object.
///
/// # Panics
/// Never: the scene is valid by construction (a failure is a bug in testkit).
#[must_use]
pub fn spot_in_cornell_box(t: f64, width: u32, height: u32) -> Shot {
    let cb = crate::embedded::load("cornell_box").expect("embedded").shot;
    let spot = crate::embedded::load("spot").expect("embedded").shot.scene;
    let mut b = SceneBuilder::new();
    let mut base = Vec::new();
    for p in cb.scene.positions() {
        base.push(b.position(*p));
    }
    for m in cb.scene.materials() {
        b.material(m.clone());
    }
    for (i, o) in cb.scene.objects().iter().enumerate() {
        b.object(o.name.clone());
        for f in o.first_face..o.first_face + o.face_count {
            let _ = i;
            let v: Vec<u32> = cb
                .scene
                .face_vertices(f)
                .iter()
                .map(|&k| base[k as usize])
                .collect();
            b.face(&v, cb.scene.faces()[f as usize].material);
        }
    }
    for l in cb.scene.lights() {
        b.light(*l);
    }
    b.ambient(cb.scene.ambient());
    let m = b.material(spot.materials()[0].clone());
    b.object("spot");
    let a = t * std::f64::consts::TAU;
    let centre = Vec3::new(
        278.0 + 120.0 * a.cos() as f32,
        190.0,
        280.0 + 120.0 * a.sin() as f32,
    );
    let q = Quat::from_rotation_y(a as f32 + 1.0);
    let ids: Vec<u32> = spot
        .positions()
        .iter()
        .map(|&p| b.position(q * p * 110.0 + centre))
        .collect();
    for f in 0..spot.face_count() as u32 {
        let v: Vec<u32> = spot
            .face_vertices(f)
            .iter()
            .map(|&k| ids[k as usize])
            .collect();
        b.face(&v, m);
    }
    shot(b, cb.camera, width, height)
}

/// The static objects of [`spot_in_cornell_box`]: the Cornell box's, not Spot.
///
/// # Panics
/// Never: the scene is valid by construction (a failure is a bug in testkit).
#[must_use]
pub fn cornell_box_objects() -> Vec<bool> {
    let n = crate::embedded::load("cornell_box")
        .expect("embedded")
        .shot
        .scene
        .objects()
        .len();
    let mut v = vec![true; n];
    v.push(false);
    v
}

/// Cyclic overlap without interpenetration: three long thin quads, each passing over the
/// next and under the one after (the classic three sticks, so no depth order of whole
/// polygons exists), and a five-stick version of the same cycle behind them.
#[must_use]
pub fn cyclic_overlap(width: u32, height: u32) -> Shot {
    let mut b = SceneBuilder::new();
    let mut rng = ChaCha8Rng::seed_from_u64(33);
    let m = materials(&mut b, 5, &mut rng);
    for (n, centre, scale) in [
        (3usize, Vec3::new(0.0, 0.0, 0.0), 1.0f32),
        (5, Vec3::new(0.2, 0.1, -2.5), 1.6),
    ] {
        for i in 0..n {
            let a = std::f32::consts::TAU * i as f32 / n as f32;
            let dir = Vec3::new(a.cos(), a.sin(), 0.0);
            let side = Vec3::new(-dir.y, dir.x, 0.0);
            // Each stick rises along its length: its far end passes over the next stick's
            // near end, and under the previous one's.
            let p0 = centre + (-dir * 1.2 + side * 0.45) * scale + Vec3::new(0.0, 0.0, -0.3);
            let p1 = centre + (dir * 1.2 + side * 0.45) * scale + Vec3::new(0.0, 0.0, 0.3);
            let w = side * 0.12 * scale;
            let v = [p0 - w, p1 - w, p1 + w, p0 + w].map(|p| b.position(p));
            b.face(&v, m[i % m.len()]);
        }
    }
    lit(&mut b);
    shot(
        b,
        persp([0.0, 0.0, 5.0], [0.0, 0.0, -0.5], 50.0, 1.0, 12.0),
        width,
        height,
    )
}

/// `n` big triangles across the whole view, deeply overlapping (each covers a good part of
/// the image, so a pixel sees tens of them), at random depths and tilts: many intersect.
/// The dense polygon stack that a method whose cost follows the number of polygon pairs
/// (rather than what is visible) takes minutes on.
#[must_use]
pub fn dense_triangles(seed: u64, n: usize, width: u32, height: u32) -> Shot {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut b = SceneBuilder::new();
    let mats = materials(&mut b, 6, &mut rng);
    for i in 0..n {
        let c = Vec3::new(
            rng.random_range(-1.0..1.0),
            rng.random_range(-1.0..1.0),
            rng.random_range(-1.5..1.5),
        );
        let v: Vec<u32> = (0..3)
            .map(|_| {
                let d = Vec3::new(
                    rng.random_range(-1.6..1.6),
                    rng.random_range(-1.6..1.6),
                    rng.random_range(-0.8..0.8),
                );
                b.position(c + d)
            })
            .collect();
        b.face(&v, mats[i % mats.len()]);
    }
    lit(&mut b);
    shot(
        b,
        persp([0.2, 0.3, 5.0], [0.0, 0.0, 0.0], 45.0, 1.0, 10.0),
        width,
        height,
    )
}

/// [`dense_triangles`] with the scene and the camera translated by `offset` along (1, 1, 1):
/// the same stack far from the origin (the positions rounded to f32 there).
///
/// # Panics
/// Never for a finite offset: the scene is valid by construction.
#[must_use]
pub fn dense_triangles_far(seed: u64, n: usize, offset: f32, width: u32, height: u32) -> Shot {
    let near = dense_triangles(seed, n, width, height);
    let t = Vec3::splat(offset);
    let scene = near.scene.map_positions(|p| p + t).expect("finite offset");
    let c = &near.camera;
    let td = DVec3::splat(f64::from(offset));
    let camera = Camera::new(
        c.eye() + td,
        c.target() + td,
        c.up(),
        c.projection(),
        c.near(),
        c.far(),
    )
    .expect("valid camera");
    Shot {
        scene,
        camera,
        width,
        height,
    }
}

/// `n` overlapping quads parallel to the image plane, at distinct depths and random offsets
/// and sizes, seen through an orthographic camera: a deep stack of parallel polygons.
///
/// # Panics
/// Never: the camera is valid by construction (a failure is a bug in testkit).
#[must_use]
pub fn ortho_quad_stack(seed: u64, n: usize, width: u32, height: u32) -> Shot {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut b = SceneBuilder::new();
    let mats = materials(&mut b, 6, &mut rng);
    for i in 0..n {
        // Distinct depths: evenly spaced, in a shuffled order of the file.
        let z = -4.0 + 8.0 * ((i * 97) % n) as f32 / n as f32;
        let c = Vec3::new(rng.random_range(-1.2..1.2), rng.random_range(-1.2..1.2), z);
        let (hx, hy) = (rng.random_range(0.4..1.4), rng.random_range(0.4..1.4));
        let v = [
            c + Vec3::new(-hx, -hy, 0.0),
            c + Vec3::new(hx, -hy, 0.0),
            c + Vec3::new(hx, hy, 0.0),
            c + Vec3::new(-hx, hy, 0.0),
        ]
        .map(|p| b.position(p));
        b.face(&v, mats[i % mats.len()]);
    }
    lit(&mut b);
    let camera = Camera::new(
        DVec3::new(0.0, 0.0, 10.0),
        DVec3::ZERO,
        DVec3::Y,
        Projection::Orthographic { height: 4.0 },
        1.0,
        20.0,
    )
    .expect("valid camera");
    shot(b, camera, width, height)
}

/// The dense polygon stacks (200 big random triangles, 150 parallel quads in an orthographic
/// view, the triangles translated to 1e6), at one size: the cost cases of polygon-clipping
/// methods. Part of [`generated`].
#[must_use]
pub fn dense(width: u32, height: u32) -> Vec<Case> {
    vec![
        Case {
            name: "dense-triangles".into(),
            shot: dense_triangles(7, 200, width, height),
        },
        Case {
            name: "ortho-quad-stack".into(),
            shot: ortho_quad_stack(8, 150, width, height),
        },
        Case {
            name: "dense-triangles-far".into(),
            shot: dense_triangles_far(7, 200, 1e6, width, height),
        },
    ]
}

/// A box turned 25 degrees about the vertical, at the left edge of a wide view (120 degrees,
/// the eye at the origin looking down `-z`): its right-hand face points a little away from
/// the view direction but still towards the eye, so the lecture's angle test with one view
/// direction calls it a back face where the plane test sees its front (the case of
/// `visibility_object::Facing`). One closed, convex, outward object: back-face removal's
/// domain.
///
/// # Panics
/// Never: the scene is valid by construction (a failure is a bug in testkit).
#[must_use]
pub fn wide_angle_box(width: u32, height: u32) -> Shot {
    let mut b = SceneBuilder::new();
    let mut rng = ChaCha8Rng::seed_from_u64(31);
    let m = materials(&mut b, 1, &mut rng);
    b.object("box");
    let q = Quat::from_rotation_y(25f32.to_radians());
    let centre = Vec3::new(-3.4, 0.0, -2.8);
    crate::meshes::add_transformed_box(&mut b, Vec3::splat(-0.6), Vec3::splat(0.6), m[0], |p| {
        q * p + centre
    });
    lit(&mut b);
    shot(
        b,
        persp([0.0, 0.0, 0.0], [0.0, 0.0, -1.0], 120.0, 0.5, 20.0),
        width,
        height,
    )
}

/// Three closed, non-convex prisms standing apart on the ground: an L, a U and a step (their
/// outlines concave, their faces planar). Each is one of Schumacker's clusters whose faces
/// still hide one another (an L's arm hides the inner face of its other arm), yet in an
/// order the same from every eye outside the object with back faces culled: a fixed priority
/// with edges in its graph, unlike a convex solid's. Seen from `eye` (towards the middle).
///
/// # Panics
/// Never: the scene is valid by construction (a failure is a bug in testkit).
#[must_use]
pub fn concave_prisms_from(eye: [f64; 3], width: u32, height: u32) -> Shot {
    let mut b = SceneBuilder::new();
    let mut rng = ChaCha8Rng::seed_from_u64(47);
    let m = materials(&mut b, 3, &mut rng);
    let shift = |o: &[[f32; 2]], dx: f32| -> Vec<[f32; 2]> {
        o.iter().map(|&[x, z]| [x + dx, z]).collect()
    };
    let l = [
        [0.0, 0.0],
        [2.0, 0.0],
        [2.0, 0.7],
        [0.7, 0.7],
        [0.7, 2.0],
        [0.0, 2.0],
    ];
    let u = [
        [0.0, 0.0],
        [2.0, 0.0],
        [2.0, 2.0],
        [1.4, 2.0],
        [1.4, 0.6],
        [0.6, 0.6],
        [0.6, 2.0],
        [0.0, 2.0],
    ];
    let step = [
        [0.0, 0.0],
        [2.0, 0.0],
        [2.0, 1.0],
        [1.0, 1.0],
        [1.0, 2.0],
        [0.0, 2.0],
    ];
    b.object("l-prism");
    crate::meshes::add_prism(&mut b, &shift(&l, -4.0), 0.0, 1.5, m[0]);
    b.object("u-prism");
    crate::meshes::add_prism(&mut b, &shift(&u, -1.0), 0.0, 1.0, m[1]);
    b.object("step-prism");
    crate::meshes::add_prism(&mut b, &shift(&step, 2.0), 0.0, 2.0, m[2]);
    lit(&mut b);
    shot(
        b,
        persp(eye, [0.0, 0.6, 1.0], 50.0, 0.5, 40.0),
        width,
        height,
    )
}

/// [`concave_prisms_from`] seen from above and in front.
#[must_use]
pub fn concave_prisms(width: u32, height: u32) -> Shot {
    concave_prisms_from([1.5, 5.0, 8.0], width, height)
}

/// The generated part of the verify suite, at one size.
#[must_use]
pub fn generated(width: u32, height: u32) -> Vec<Case> {
    let case = |name: &str, shot: Shot| Case {
        name: name.to_owned(),
        shot,
    };
    vec![
        case("random-triangles", random_triangles(1, 200, width, height)),
        case(
            "interpenetrating-boxes",
            interpenetrating_boxes(2, width, height),
        ),
        case("near-far-crossing", near_far_crossing(width, height)),
        case(
            "edges-through-centres",
            edges_through_centres(width, height),
        ),
        case("orthographic", orthographic(width, height)),
        case("concave-face", concave_face(width, height)),
        case(
            "csg-difference",
            csg_pair(raster_core::CsgOp::Difference, width, height),
        ),
        case("transparent-panes", transparent_panes(width, height)),
        case("cyclic-overlap", cyclic_overlap(width, height)),
        case("concave-prisms", concave_prisms(width, height)),
        case("cornell-mirror-glass", cornell_mirror_glass(width, height)),
    ]
}

/// The embedded models and the generated cases, at one size.
///
/// # Panics
/// Never: the scene is valid by construction (a failure is a bug in testkit).
#[must_use]
pub fn suite(width: u32, height: u32) -> Vec<Case> {
    let mut v: Vec<Case> = crate::embedded::MODELS
        .iter()
        .map(|m| Case {
            name: m.0.replace('_', "-"),
            shot: embedded(m.0, width, height).expect("embedded"),
        })
        .collect();
    v.extend(generated(width, height));
    v
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn generators_are_deterministic_and_have_the_traits_they_claim() {
        let a = random_triangles(5, 50, 16, 16);
        let b = random_triangles(5, 50, 16, 16);
        assert_eq!(a.scene.positions(), b.scene.positions());
        assert!(
            !a.scene.intersections().none(),
            "random triangles intersect"
        );
        let boxes = interpenetrating_boxes(2, 16, 16);
        assert!(boxes.scene.traits().closed && boxes.scene.traits().oriented);
        assert!(!boxes.scene.intersections().none());
        let comb = concave_face(16, 16);
        assert_eq!(comb.scene.concave_face_count(), 1);
        assert_eq!(comb.scene.triangles().len(), 9 + 2);
    }

    /// The three front sticks of [`cyclic_overlap`] form a cycle: each is in front of the
    /// next where they overlap (checked by ray casting their quads at the crossings), and no
    /// two interpenetrate.
    #[test]
    fn the_three_sticks_overlap_cyclically() {
        let shot = cyclic_overlap(200, 200);
        assert!(shot.scene.intersections().none());
        let view = shot.view().unwrap();
        let mut front_of = [[false; 3]; 3];
        for y in 0..200 {
            for x in 0..200 {
                let (o, d) = view.pixel_ray(x, y);
                let mut hits: Vec<(f64, u32)> = Vec::new();
                view.bvh()
                    .all_hits(o, d, 0.0, f64::INFINITY, |h| hits.push((h.t, h.face)));
                hits.sort_by(|a, b| a.0.total_cmp(&b.0));
                hits.dedup_by_key(|h| h.1);
                let front: Vec<u32> = hits.iter().map(|h| h.1).filter(|&f| f < 3).collect();
                if front.len() >= 2 {
                    front_of[front[0] as usize][front[1] as usize] = true;
                }
            }
        }
        // A cycle 0 -> 1 -> 2 -> 0 or the other way round.
        let fwd = front_of[0][1] && front_of[1][2] && front_of[2][0];
        let back = front_of[1][0] && front_of[2][1] && front_of[0][2];
        assert!(fwd || back, "{front_of:?}");
    }

    #[test]
    fn grid_cube_and_icosphere_are_closed_and_oriented() {
        let mut b = SceneBuilder::new();
        crate::meshes::add_grid_cube(&mut b, 3, 0, |p| p);
        let s = b.build().unwrap();
        assert!(s.traits().closed && s.traits().oriented, "{:?}", s.traits());
        let mut b = SceneBuilder::new();
        crate::meshes::add_icosphere(&mut b, 2, 0, |p| p);
        let s = b.build().unwrap();
        assert!(s.traits().closed && s.traits().oriented);
        assert!(s.intersections().none());
    }
}
