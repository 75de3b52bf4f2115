//! Adversarial scenes for numerical stress tests: degenerate faces, slivers far thinner than
//! a pixel, stacks of nearly coplanar faces, extreme far/near ratios.

use glam::{DVec3, Vec3};
use raster_core::{Camera, Projection, SceneBuilder, Shot};

fn camera(near: f64, far: f64) -> Camera {
    Camera::new(
        DVec3::new(0.0, 0.0, 4.0),
        DVec3::ZERO,
        DVec3::Y,
        Projection::Perspective { fovy_deg: 40.0 },
        near,
        far,
    )
    .expect("valid camera")
}

fn shot(b: SceneBuilder, camera: Camera, w: u32, h: u32) -> Shot {
    Shot {
        scene: b.build().expect("valid scene"),
        camera,
        width: w,
        height: h,
    }
}

/// A back quad and, in front of it, faces of zero area: repeated vertices, collinear
/// vertices, a zero-length edge, a point. Returns the shot and the number of degenerate faces.
#[must_use]
pub fn degenerate_faces(w: u32, h: u32) -> (Shot, usize) {
    let mut b = SceneBuilder::new();
    let p = |b: &mut SceneBuilder, x: f32, y: f32, z: f32| b.position(Vec3::new(x, y, z));
    let q = [
        p(&mut b, -1.0, -1.0, 0.0),
        p(&mut b, 1.0, -1.0, 0.0),
        p(&mut b, 1.0, 1.0, 0.0),
        p(&mut b, -1.0, 1.0, 0.0),
    ];
    b.face(&q, 0);
    let a = p(&mut b, -0.5, -0.5, 0.5);
    let c = p(&mut b, 0.5, 0.5, 0.5);
    let m = p(&mut b, 0.0, 0.0, 0.5);
    let a2 = p(&mut b, -0.5, -0.5, 0.5); // welds onto `a`: a zero-length edge
    b.face(&[a, a, c], 0); // repeated vertex
    b.face(&[a, m, c], 0); // collinear
    b.face(&[a, a2, c], 0); // zero-length edge after welding
    b.face(&[m, m, m], 0); // a point
    b.face(&[a, m, c, m], 0); // a degenerate quad
    (shot(b, camera(1.0, 10.0), w, h), 5)
}

/// Slivers: triangles `width_px` pixels wide (at the image centre's depth) across the
/// image, over a back quad.
#[must_use]
pub fn slivers(width_px: f64, w: u32, h: u32) -> Shot {
    let mut b = SceneBuilder::new();
    let cam = camera(1.0, 10.0);
    // World size of a pixel at depth 4: 2 tan(20 deg) * 4 / h.
    let px = (2.0 * 20f64.to_radians().tan() * 4.0 / f64::from(h)) as f32;
    let q = [
        [-2.0, -2.0, -0.5],
        [2.0, -2.0, -0.5],
        [2.0, 2.0, -0.5],
        [-2.0, 2.0, -0.5],
    ]
    .map(|v| b.position(Vec3::from(v)));
    b.face(&q, 0);
    for k in 0..9 {
        let y = -1.2 + 0.3 * k as f32;
        let s = width_px as f32 * px;
        let v = [
            b.position(Vec3::new(-1.5, y, 0.0)),
            b.position(Vec3::new(1.5, y + 0.37, 0.0)),
            b.position(Vec3::new(1.5, y + 0.37 + s, 0.0)),
        ];
        b.face(&v, 0);
    }
    shot(b, cam, w, h)
}

/// Two parallel quads `gap_rel` apart relative to their depth: in the planes z = 0 and
/// z = dz (dz = `gap_rel` times the largest depth of the back quad, rounded to f32, exactly
/// representable near 0), seen obliquely, so that along every pixel ray the front quad (id
/// 1) is nearer by at least `gap_rel` of the depth. Returns the shot and the front face id.
///
/// # Panics
/// Never: the scene is valid by construction (a failure is a bug in testkit).
#[must_use]
pub fn coplanar_pair(gap_rel: f64, w: u32, h: u32) -> (Shot, u32) {
    let cam = Camera::new(
        DVec3::new(1.3, 0.9, 4.0),
        DVec3::ZERO,
        DVec3::Y,
        Projection::Perspective { fovy_deg: 40.0 },
        1.0,
        10.0,
    )
    .expect("valid camera");
    let corners = [[-1.0, -1.0], [1.0, -1.0], [1.0, 1.0], [-1.0, 1.0]];
    let max_depth = corners
        .iter()
        .map(|c| -cam.to_view(DVec3::new(c[0], c[1], 0.0)).z)
        .fold(0.0, f64::max);
    let dz = (gap_rel * max_depth) as f32;
    let mut b = SceneBuilder::new();
    let quad = |b: &mut SceneBuilder, z: f32| {
        corners.map(|c| b.position(Vec3::new(c[0] as f32, c[1] as f32, z)))
    };
    let back = quad(&mut b, 0.0);
    let front = quad(&mut b, dz);
    b.face(&back, 0);
    b.face(&front, 0);
    (shot(b, cam, w, h), 1)
}

/// The Cornell-box-like layout of boxes seen with `far / near = ratio`: far stays, near moves.
///
/// # Panics
/// Never: the scene is valid by construction (a failure is a bug in testkit).
#[must_use]
pub fn far_near_ratio(ratio: f64, w: u32, h: u32) -> Shot {
    let mut s = crate::scenes::interpenetrating_boxes(2, w, h);
    let far = 8.0;
    s.camera = s.camera.with_range(far / ratio, far).expect("valid range");
    s
}

/// Three triangles of wildly different sizes (../shared issue 15): a huge one with legs of
/// length `huge` in the plane z = 0 (up to the f32 limit, 3e38), an ordinary one at z = -5
/// partly behind it, and a tiny one (legs 1e-38) at the origin, seen from z = 10 with the
/// given far plane.
///
/// # Panics
/// Never: the scene is valid by construction (a failure is a bug in testkit).
#[must_use]
pub fn extreme_triangles(huge: f32, far: f64, w: u32, h: u32) -> Shot {
    let mut b = SceneBuilder::new();
    let tri = |b: &mut SceneBuilder, v: [[f32; 3]; 3]| {
        let i = v.map(|p| b.position(Vec3::from(p)));
        b.face(&i, 0);
    };
    tri(
        &mut b,
        [[0.0, 0.0, 0.0], [huge, 0.0, 0.0], [0.0, huge, 0.0]],
    );
    tri(
        &mut b,
        [[-3.0, -2.5, -5.0], [2.5, -3.0, -5.0], [0.3, 3.1, -5.0]],
    );
    tri(
        &mut b,
        [[0.0, 0.0, 0.0], [1e-38, 0.0, 0.0], [0.0, 1e-38, 0.0]],
    );
    let cam = Camera::new(
        DVec3::new(0.61, 0.73, 10.0),
        DVec3::new(0.61, 0.73, 0.0),
        DVec3::Y,
        Projection::Perspective { fovy_deg: 40.0 },
        0.5,
        far,
    )
    .expect("valid camera");
    shot(b, cam, w, h)
}

/// Boxes, and a floor that starts behind the eye and crosses the near plane at a grazing
/// angle (its plane passes 1e-3 below the eye), seen with the given near and far planes
/// (`far` may be infinite).
#[must_use]
pub fn grazing_near(near: f64, far: f64, w: u32, h: u32) -> Shot {
    floor_through_eye_plane(1e-3, near, far, w, h)
}

/// [`grazing_near`] with the floor's plane `below` under the eye.
///
/// # Panics
/// Never: the scene is valid by construction (a failure is a bug in testkit).
#[must_use]
pub fn floor_through_eye_plane(below: f64, near: f64, far: f64, w: u32, h: u32) -> Shot {
    let mut s = crate::scenes::interpenetrating_boxes(2, w, h);
    let eye = s.camera.eye();
    let dir = (s.camera.target() - eye).normalize();
    // A floor through a point 1e-3 below the eye, spanning from 10 units behind it to 1e3
    // ahead, nearly parallel to the view direction.
    let side = dir.cross(DVec3::Y).normalize();
    let down = side.cross(dir).normalize() * -below;
    let p = |along: f64, across: f64| (eye + down + dir * along + side * across).as_vec3();
    let mut b = SceneBuilder::new();
    for f in 0..s.scene.face_count() as u32 {
        let v: Vec<u32> = s
            .scene
            .face_vertices(f)
            .iter()
            .map(|&i| b.position(s.scene.positions()[i as usize]))
            .collect();
        b.face(&v, 0);
    }
    let floor =
        [p(-10.0, -50.0), p(1e3, -50.0), p(1e3, 50.0), p(-10.0, 50.0)].map(|q| b.position(q));
    b.face(&floor, 0);
    s.scene = b.build().expect("valid scene");
    s.camera = s.camera.with_range(near, far).expect("valid range");
    s
}

/// The boxes of [`far_near_ratio`] seen with the given near and far planes.
///
/// # Panics
/// Never: the scene is valid by construction (a failure is a bug in testkit).
#[must_use]
pub fn clip_planes(near: f64, far: f64, w: u32, h: u32) -> Shot {
    let mut s = crate::scenes::interpenetrating_boxes(2, w, h);
    s.camera = s.camera.with_range(near, far).expect("valid range");
    s
}
