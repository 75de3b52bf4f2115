//! Which objects of a scene are convex: every vertex of the object on or behind the plane
//! of each of its faces, within [`CONVEX_TOLERANCE`] of the object's bounding diagonal.
//!
//! O(faces x vertices) per object. Degenerate input: faces with no plane are skipped; an
//! open object is not convex.

use glam::DVec3;

use crate::geom::plane::Plane;
use crate::scene::mesh::Mesh;

/// How far (relative to an object's bounding diagonal) a vertex may lie in front of a face's
/// plane in a convex object ([`convex_objects`]).
pub const CONVEX_TOLERANCE: f64 = 1e-6;

/// Per object, whether it is convex: every vertex of the object on or behind the plane of
/// each of its faces, to within `CONVEX_TOLERANCE` of the object's size (faces that are
/// planar only to f32 rounding, a dodecahedron's pentagons, bend their triangles by about
/// 1e-7 of the size; an image of the object 10^4 pixels across moves by 1e-3 pixel). An
/// object whose faces point inward counts as convex only if it is flat. Stops at the first
/// vertex in front of a face.
#[must_use]
pub fn convex_objects(scene: &Mesh) -> Vec<bool> {
    use rayon::prelude::*;
    scene
        .objects()
        .par_iter()
        .map(|o| {
            let faces = o.first_face..o.first_face + o.face_count;
            let mut verts: Vec<u32> = faces
                .clone()
                .flat_map(|f| scene.face_vertices(f).iter().copied())
                .collect();
            verts.sort_unstable();
            verts.dedup();
            let (lo, hi) =
                verts
                    .iter()
                    .fold((DVec3::INFINITY, DVec3::NEG_INFINITY), |(l, h), &v| {
                        let p = scene.position(v);
                        (l.min(p), h.max(p))
                    });
            let tol = CONVEX_TOLERANCE * (hi - lo).length();
            faces.into_iter().all(|f| {
                let pts: Vec<DVec3> = scene
                    .face_vertices(f)
                    .iter()
                    .map(|&i| scene.position(i))
                    .collect();
                let Some(plane) = Plane::from_points(&pts) else {
                    return true;
                };
                verts.iter().all(|&v| {
                    let p = scene.position(v);
                    plane.distance(p) <= tol + plane.distance_error(p)
                })
            })
        })
        .collect()
}
