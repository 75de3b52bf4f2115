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

/// Two parallel quads, tilted, `gap` apart along the view axis (relative to `far - near`),
/// the front one with id 1. Returns the shot and the front face id.
#[must_use]
pub fn coplanar_pair(gap_rel: f64, w: u32, h: u32) -> (Shot, u32) {
    let (near, far) = (1.0, 10.0);
    let gap = (gap_rel * (far - near)) as f32;
    let mut b = SceneBuilder::new();
    let quad = |b: &mut SceneBuilder, dz: f32| {
        [
            [-1.0, -1.0, 0.3],
            [1.0, -1.0, -0.3],
            [1.0, 1.0, -0.1],
            [-1.0, 1.0, 0.5],
        ]
        .map(|v| b.position(Vec3::new(v[0], v[1], v[2] + dz)))
    };
    let back = quad(&mut b, 0.0);
    let front = quad(&mut b, gap);
    b.face(&back, 0);
    b.face(&front, 0);
    (shot(b, camera(near, far), w, h), 1)
}

/// The Cornell-box-like layout of boxes seen with `far / near = ratio`: far stays, near moves.
#[must_use]
pub fn far_near_ratio(ratio: f64, w: u32, h: u32) -> Shot {
    let mut s = crate::scenes::interpenetrating_boxes(2, w, h);
    let far = 8.0;
    s.camera = s.camera.with_range(far / ratio, far).expect("valid range");
    s
}
