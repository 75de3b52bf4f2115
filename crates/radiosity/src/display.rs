//! Display of a radiosity solution from any view: patch radiosities moved to the patch
//! corners (area-weighted means over the patches that meet at a position, across faces,
//! but only over patches whose faces' normals lie within a crease angle of the corner's own,
//! so creases keep their discontinuity), then interpolated over each visible patch by its
//! perspective-correct barycentrics (Gouraud 1971). The visible patches come from
//! visibility-image's z-buffer over a scene whose faces are the patches. O(patches +
//! pixels) per view; the solution is not touched, so every further view costs one pass.

use std::collections::HashMap;

use glam::{DVec3, Vec3};
use raster_core::{Buffer, Camera, HiddenSurface, Material, Scene, SceneBuilder, View};

use crate::mesh::Mesh;

/// A scene with one triangular face per patch (face id = patch index), its positions in
/// f32, for z-buffer visibility of patches (the hemicube, the display).
///
/// # Errors
/// When there are no patches, or a corner does not fit f32 (a scene's own positions always
/// do; a saved solution's may not).
pub fn patch_scene(
    positions: &[DVec3],
    patches: &[[u32; 3]],
) -> Result<Scene, raster_core::SceneError> {
    let mut b = SceneBuilder::new();
    let m = b.material(Material::default());
    let ids: Vec<u32> = positions.iter().map(|p| b.position(p.as_vec3())).collect();
    for t in patches {
        b.face(&t.map(|i| ids[i as usize]), m);
    }
    b.build()
}

/// Why a display cannot be made.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum DisplayError {
    /// The patches do not make a scene.
    #[error("the patches: {0}")]
    Patches(#[from] raster_core::SceneError),
    /// The view cannot be made.
    #[error("{0}")]
    View(#[from] raster_core::ViewError),
}

/// Renders patches (corners `positions`, triangles `patches`, display values `corners`)
/// seen by `camera`: [`patch_scene`] then [`render`]; black where no patch is seen.
///
/// # Errors
/// When there are no patches, a corner does not fit f32, or the view cannot be made.
pub fn render_patches(
    positions: &[DVec3],
    patches: &[[u32; 3]],
    corners: &[[[f32; 3]; 3]],
    camera: &Camera,
    width: u32,
    height: u32,
) -> Result<Buffer<[f32; 3]>, DisplayError> {
    let scene = patch_scene(positions, patches)?;
    Ok(render(&scene, corners, camera, width, height)?)
}

/// The value at every patch corner (`corner[p][k]` for corner `k` of patch `p`): the
/// area-weighted mean of `value` over the patches at that position whose normals are within
/// `crease_deg` of patch `p`'s.
#[must_use]
pub fn corner_values(mesh: &Mesh, value: &[[f32; 3]], crease_deg: f64) -> Vec<[[f32; 3]; 3]> {
    let mut at: HashMap<u32, Vec<u32>> = HashMap::new();
    for (p, patch) in mesh.patches.iter().enumerate() {
        for &v in &patch.vertices {
            at.entry(v).or_default().push(p as u32);
        }
    }
    let cos = crease_deg.to_radians().cos();
    mesh.patches
        .iter()
        .map(|patch| {
            patch.vertices.map(|v| {
                let mut sum = DVec3::ZERO;
                let mut w = 0.0;
                for &q in &at[&v] {
                    let other = &mesh.patches[q as usize];
                    if other.normal.dot(patch.normal) >= cos - 1e-12 {
                        sum += Vec3::from(value[q as usize]).as_dvec3() * other.area;
                        w += other.area;
                    }
                }
                if w > 0.0 {
                    (sum / w).as_vec3().to_array()
                } else {
                    [0.0; 3]
                }
            })
        })
        .collect()
}

/// Renders the corner values of `scene`'s patches (from [`patch_scene`]) seen by `camera`
/// at `width` x `height`: linear RGB, black where no patch is seen.
///
/// # Errors
/// When the view cannot be made (an image size out of range).
pub fn render(
    scene: &Scene,
    corners: &[[[f32; 3]; 3]],
    camera: &Camera,
    width: u32,
    height: u32,
) -> Result<Buffer<[f32; 3]>, raster_core::ViewError> {
    let view = View::new(scene, camera, width, height)?;
    let mut vis = visibility_image::ZBuffer::default().render(&view).visible;
    vis.attach_surface(&view);
    Ok(Buffer::par_from_fn(width, height, |x, y| {
        let Some((t, b)) = vis.surface_at(x, y) else {
            return [0.0; 3];
        };
        let face = scene.triangle_faces()[t as usize] as usize;
        // The scene's triangle of a one-triangle face: its corners in the face's order.
        let order = scene.triangle_corners()[t as usize];
        let start = scene.faces()[face].start;
        let c = &corners[face];
        let mut out = [0.0f32; 3];
        for k in 0..3 {
            let corner = &c[(order[k] - start) as usize];
            for ch in 0..3 {
                out[ch] += b[k] * corner[ch];
            }
        }
        out
    }))
}
