//! The local illumination model, applied to a visible set.
//!
//! This first part is flat Lambert shading (Lambert 1760; Bouknight 1970 for its use in
//! rendering): one normal per face, ambient plus a diffuse `N . L` term per light with the
//! attenuation of CONVENTIONS.md, plus the emission `Ke`. Faces are two-sided: the normal is
//! turned toward the viewer. Cost: O(pixels x lights). The specular term, Gouraud and Phong
//! interpolation are later parts of this crate.
//!
//! ```
//! use raster_core::HiddenSurface;
//! let shot = testkit::scenes::cornell_box(32, 32);
//! let view = shot.view()?;
//! let vis = visibility_image::ZBuffer::default().render(&view).visible;
//! let img = shading_local::flat(&view, &vis);
//! assert_eq!(img.as_slice().len(), 32 * 32);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

use glam::{DVec2, Vec3};
use raster_core::{BACKGROUND, Buffer, Framebuffer, Light, View, VisibleSet, face_normals};

/// Flat-shades `visible` (which must be a visible set of `view`): linear RGB per pixel,
/// black where BACKGROUND.
#[must_use]
pub fn flat(view: &View<'_>, visible: &VisibleSet) -> Buffer<[f32; 3]> {
    let scene = view.scene();
    let normals = face_normals(scene);
    let cam = view.camera();
    let eye = cam.eye();
    Buffer::par_from_fn(visible.width(), visible.height(), |x, y| {
        let id = visible.ids().get(x, y);
        if id == BACKGROUND {
            return [0.0; 3];
        }
        let m = scene.face_material(id);
        let t = f64::from(visible.depth().get(x, y));
        let p = DVec2::new(f64::from(x) + 0.5, f64::from(y) + 0.5);
        let (o, d) = view.ray_through(p.x, p.y);
        let world = eye + cam.dir_to_world(o + d * t);
        let to_eye = (eye + cam.dir_to_world(o) - world).normalize_or_zero();
        let mut n = normals[id as usize];
        if n.dot(to_eye) < 0.0 {
            n = -n;
        }
        let mut c = m.ka * scene.ambient() + m.ke;
        for l in scene.lights() {
            let (dir, att, ip) = match *l {
                Light::Point {
                    position,
                    intensity,
                    attenuation,
                } => {
                    let v = position.as_dvec3() - world;
                    let dist = v.length();
                    let a = attenuation.as_dvec3();
                    let f = (1.0 / (a.x + a.y * dist + a.z * dist * dist)).min(1.0);
                    (v / dist, if f.is_finite() { f } else { 1.0 }, intensity)
                }
                Light::Directional {
                    direction,
                    intensity,
                } => (-direction.as_dvec3().normalize_or_zero(), 1.0, intensity),
            };
            let ndl = n.dot(dir).max(0.0);
            c += m.kd * ip * (ndl * att) as f32;
        }
        let c: Vec3 = c;
        c.to_array()
    })
}
