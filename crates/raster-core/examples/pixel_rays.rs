//! Ray queries from scratch: build a scene of two triangles in code, prepare a view, and ask
//! which face each pixel centre of a small image sees (printed as ASCII).
//!
//! `cargo run -p raster-core --example pixel_rays`

use glam::{DVec3, Vec3};
use raster_core::{Camera, Projection, SceneBuilder, View};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut b = SceneBuilder::new();
    let p = [
        [-1.0, -1.0, 0.0],
        [1.0, -1.0, 0.0],
        [1.0, 1.0, 0.0],
        [-1.0, 1.0, 0.0],
    ]
    .map(|v| b.position(Vec3::from(v)));
    b.face(&[p[0], p[1], p[2]], 0);
    b.face(&[p[0], p[2], p[3]], 0);
    let scene = b.build()?;
    let camera = Camera::new(
        DVec3::new(0.0, 0.0, 4.0),
        DVec3::ZERO,
        DVec3::Y,
        Projection::Perspective { fovy_deg: 45.0 },
        1.0,
        10.0,
    )?;
    let view = View::new(&scene, &camera, 32, 16)?;
    for y in 0..view.height() {
        let row: String = (0..view.width())
            .map(|x| {
                let (o, d) = view.pixel_ray(x, y);
                match view.bvh().closest_hit(o, d, 1.0, 10.0) {
                    Some(h) => char::from(b'0' + h.face as u8),
                    None => '.',
                }
            })
            .collect();
        println!("{row}");
    }
    Ok(())
}
