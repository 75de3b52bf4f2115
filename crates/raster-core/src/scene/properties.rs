//! Scene traits, computed once per mesh: topology on exactly welded positions (closed,
//! consistently oriented), degenerate, non-planar and concave faces, material classes.
//! Whether faces intersect is computed on demand apart
//! ([`crate::scene::Intersections`]).
//!
//! Topology comes from the mesh's edge list on welded vertices ([`crate::EdgeList`]):
//! closed means every edge has exactly two faces, oriented means each such edge is walked
//! once each way. O(E log E). Degenerate input: a face with a repeated vertex or a zero
//! Newell normal counts as degenerate; a closed object's shells count as outward only when
//! each encloses a positive signed volume.

use std::collections::HashMap;

use glam::DVec3;

use crate::geom::triangulate::newell_normal;
use crate::scene::mesh::{Material, Mesh};
use crate::scene::topology::EdgeList;

/// Traits of a scene that decide what a method may skip and where it is exact.
#[derive(Debug, Clone, PartialEq)]
pub struct SceneTraits {
    /// Every polygon edge is shared by exactly two faces.
    pub closed: bool,
    /// No edge shared by two faces is walked the same way by both.
    pub oriented: bool,
    /// Edges used by one face only.
    pub boundary_edges: u64,
    /// Edges used by three or more faces.
    pub non_manifold_edges: u64,
    /// Per object: closed and oriented on its own.
    pub closed_objects: Vec<bool>,
    /// Per object: closed, oriented, and every connected shell encloses positive volume
    /// (faces wind counter-clockwise seen from outside): back faces of such an object are
    /// never the nearest surface for a ray that starts outside it.
    pub outward_objects: Vec<bool>,
    /// Faces with zero area or a repeated vertex.
    pub degenerate_faces: u64,
    /// Faces whose vertices leave their plane by more than 1e-6 of their size.
    pub non_planar_faces: u64,
    /// Faces the fan could not triangulate (ear-clipped).
    pub concave_faces: u64,
    /// Some material that a face uses has a specular term (the material classes below count
    /// only materials in use).
    pub any_specular: bool,
    /// Some material is mirror-like.
    pub any_reflective: bool,
    /// Some material transmits light.
    pub any_transmissive: bool,
    /// Some material emits light.
    pub any_emissive: bool,
}

impl SceneTraits {
    /// Computes the traits of a mesh with its edge list (prefer `Scene::traits`, which keeps
    /// them).
    #[must_use]
    pub fn of_mesh(scene: &Mesh, edges: &EdgeList) -> Self {
        let objects = scene.objects().len();
        let object_of = |f: u32| scene.faces()[f as usize].object as usize;
        // An object is closed when each of its edges has exactly two of its faces, walking
        // it opposite ways.
        let mut closed_objects = vec![true; objects];
        let mut per_object: Vec<(usize, u32, i32)> = Vec::new();
        for e in 0..edges.len() as u32 {
            per_object.clear();
            for u in edges.faces(e) {
                let o = object_of(u.face);
                let dir = if u.forward { 1 } else { -1 };
                match per_object.iter_mut().find(|x| x.0 == o) {
                    Some(x) => {
                        x.1 += 1;
                        x.2 += dir;
                    }
                    None => per_object.push((o, 1, dir)),
                }
            }
            for &(o, n, d) in &per_object {
                if n != 2 || d != 0 {
                    closed_objects[o] = false;
                }
            }
        }
        let mut degenerate = 0;
        let mut non_planar = 0;
        for f in 0..scene.face_count() as u32 {
            let v = scene.face_vertices(f);
            let p: Vec<DVec3> = v.iter().map(|&i| scene.position(i)).collect();
            let n = newell_normal(&p);
            let repeated = (0..v.len()).any(|i| v[i] == v[(i + 1) % v.len()]);
            if repeated || n == DVec3::ZERO {
                degenerate += 1;
            } else if p.len() > 3 {
                let n = n.normalize();
                let c = p.iter().copied().sum::<DVec3>() / p.len() as f64;
                let (lo, hi) = p
                    .iter()
                    .fold((p[0], p[0]), |(l, h), &q| (l.min(q), h.max(q)));
                let size = (hi - lo).length();
                let off = p.iter().map(|&q| (q - c).dot(n).abs()).fold(0.0, f64::max);
                if off > 1e-6 * size {
                    non_planar += 1;
                }
            }
        }
        let outward_objects = scene
            .objects()
            .iter()
            .zip(&closed_objects)
            .map(|(obj, &closed)| closed && shells_outward(scene, obj.first_face, obj.face_count))
            .collect();
        let boundary_edges = edges.boundary_count();
        let non_manifold_edges = edges.non_manifold_count();
        // Material classes over the materials some face uses (a material that no face uses
        // must not switch a skip off).
        let mut used = vec![false; scene.materials().len()];
        for f in scene.faces() {
            used[f.material as usize] = true;
        }
        let m: Vec<&Material> = scene
            .materials()
            .iter()
            .zip(&used)
            .filter_map(|(m, &u)| u.then_some(m))
            .collect();
        Self {
            closed: boundary_edges == 0 && non_manifold_edges == 0,
            oriented: edges.oriented(),
            boundary_edges,
            non_manifold_edges,
            closed_objects,
            outward_objects,
            degenerate_faces: degenerate,
            non_planar_faces: non_planar,
            concave_faces: scene.concave_face_count() as u64,
            any_specular: m.iter().any(|m| m.is_specular()),
            any_reflective: m.iter().any(|m| m.is_reflective()),
            any_transmissive: m.iter().any(|m| m.is_transmissive()),
            any_emissive: m.iter().any(|m| m.is_emissive()),
        }
    }
}

/// True when every connected shell (faces linked by shared welded vertices) of faces
/// `first..first + count` encloses a positive signed volume (divergence theorem over the
/// shared triangulation, in f64).
fn shells_outward(scene: &Mesh, first: u32, count: u32) -> bool {
    if count == 0 {
        return false;
    }
    // Union-find over vertices, joined by faces.
    let mut parent: HashMap<u32, u32> = HashMap::new();
    fn find(p: &mut HashMap<u32, u32>, x: u32) -> u32 {
        let mut r = x;
        while let Some(&q) = p.get(&r) {
            if q == r {
                break;
            }
            r = q;
        }
        p.insert(x, r);
        r
    }
    for f in first..first + count {
        let v = scene.face_vertices(f);
        let a = find(&mut parent, v[0]);
        for &w in &v[1..] {
            let b = find(&mut parent, w);
            if a != b {
                parent.insert(b, a);
            }
        }
    }
    let mut volume: HashMap<u32, f64> = HashMap::new();
    let tf = scene.triangle_faces();
    let start = tf.partition_point(|&f| f < first);
    for t in start..tf.len() {
        if tf[t] >= first + count {
            break;
        }
        let tri = scene.triangles()[t];
        let [a, b, c] = tri.map(|i| scene.position(i));
        let root = find(&mut parent, tri[0]);
        *volume.entry(root).or_insert(0.0) += a.dot(b.cross(c)) / 6.0;
    }
    volume.values().all(|&v| v > 0.0)
}
