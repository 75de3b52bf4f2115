//! Cross-crate tests of the realism workspace live in `tests/`; this library holds the
//! helpers they share.

use raster_core::{Framebuffer, View};

/// Per pixel, how many front-facing and back-facing raster triangles of `view` cover its
/// centre (front: the triangle's winding as given faces the eye).
#[must_use]
pub fn coverage_counts(view: &View<'_>) -> (raster_core::Buffer<u8>, raster_core::Buffer<u8>) {
    let (w, h) = (view.width(), view.height());
    let mut front = raster_core::Buffer::new(w, h, 0u8);
    let mut back = raster_core::Buffer::new(w, h, 0u8);
    let (tris, _) = view.raster_triangles();
    for t in &tris {
        let v = view.triangle(t.triangle);
        let n = (v[1] - v[0]).cross(v[2] - v[0]);
        let facing = if view.camera().is_perspective() {
            n.dot(v[0]) < 0.0
        } else {
            n.z > 0.0
        };
        let buf = if facing { &mut front } else { &mut back };
        t.for_each_pixel(0, h, |x, y| {
            let c = buf.get(x, y);
            buf.set(x, y, c + 1);
        });
    }
    (front, back)
}
