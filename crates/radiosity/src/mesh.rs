//! Patches: every face of a scene meshed into triangles of at most a given area, each
//! keeping its face id. Each face's boundary is first split along the welded mesh edges at
//! the same points for both faces of an edge (so neighbouring faces share their boundary
//! vertices and the mesh is connected where the scene is welded), then triangulated by
//! spade's constrained Delaunay triangulation and refined (Ruppert/Chew: a maximum area and
//! a minimum angle away from the boundary; the boundary is kept as split). Quads may instead
//! be subdivided regularly into a grid. Cost O(p log p) per face for p patches.
//!
//! Degenerate input: faces with no plane (zero area) get no patches and are counted;
//! boundaries spade cannot take (crossing constraints of a self-intersecting face, or
//! coordinates it refuses) fall back to the face's own triangles (counted). Positions are
//! shared exactly by their f64 bits, so the display can weld them.

use std::collections::HashMap;

use glam::DVec3;
use raster_core::{BuildPreset, Bvh, Scene, TriangleSet};
use spade::{
    AngleLimit, ConstrainedDelaunayTriangulation, Point2, RefinementParameters, Triangulation,
};

/// How faces are cut into patches.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MeshOptions {
    /// Largest patch area, in scene units squared.
    pub max_area: f64,
    /// Smallest angle of refined triangles, degrees (away from the split boundary).
    pub min_angle_deg: f64,
    /// Subdivide four-sided faces into a regular grid of quads' halves instead.
    pub regular_quads: bool,
}

impl Default for MeshOptions {
    fn default() -> Self {
        Self {
            max_area: f64::INFINITY,
            min_angle_deg: 25.0,
            regular_quads: false,
        }
    }
}

/// A triangular patch.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Patch {
    /// Its corners, indices into [`Mesh::positions`], counter-clockwise seen from the front.
    pub vertices: [u32; 3],
    /// The scene face it belongs to.
    pub face: u32,
    /// Area.
    pub area: f64,
    /// Unit normal: the face's (Newell) normal, the side it faces.
    pub normal: DVec3,
    /// Centroid.
    pub centroid: DVec3,
}

/// The patches of a scene.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Mesh {
    /// Every patch corner, shared exactly between patches (and between faces along welded
    /// edges).
    pub positions: Vec<DVec3>,
    /// The patches, face by face.
    pub patches: Vec<Patch>,
    /// Faces with no plane (no patches).
    pub degenerate_faces: u32,
    /// Faces spade could not mesh, cut into their own triangles instead.
    pub fallback_faces: u32,
}

impl Mesh {
    /// Meshes every face of `scene`.
    #[must_use]
    pub fn new(scene: &Scene, options: &MeshOptions) -> Self {
        let mut mesh = Mesh::default();
        let mut index: HashMap<[u64; 3], u32> = HashMap::new();
        // Side of an equilateral triangle of the largest area: the boundary spacing.
        let h = if options.max_area.is_finite() && options.max_area > 0.0 {
            (4.0 * options.max_area / 3f64.sqrt()).sqrt()
        } else {
            f64::INFINITY
        };
        for f in 0..scene.face_count() as u32 {
            let vs = scene.face_vertices(f);
            let pts: Vec<DVec3> = vs.iter().map(|&i| scene.position(i)).collect();
            let n = newell(&pts);
            if n == DVec3::ZERO {
                mesh.degenerate_faces += 1;
                continue;
            }
            // The boundary, split per welded edge from its smaller vertex.
            let mut ring: Vec<DVec3> = Vec::new();
            for k in 0..vs.len() {
                let (a, b) = (vs[k], vs[(k + 1) % vs.len()]);
                let (pa, pb) = (scene.position(a), scene.position(b));
                let len = (pb - pa).length();
                let m = if h.is_finite() {
                    ((len / h).ceil() as usize).clamp(1, 1 << 16)
                } else {
                    1
                };
                for j in 0..m {
                    ring.push(if a < b {
                        pa + (pb - pa) * (j as f64 / m as f64)
                    } else {
                        pb + (pa - pb) * ((m - j) as f64 / m as f64)
                    });
                }
            }
            let tris = if options.regular_quads && vs.len() == 4 {
                Some(regular_quad(&pts, h))
            } else {
                cdt(&ring, n, options)
            };
            let tris = match tris {
                Some(t) => t,
                None => {
                    mesh.fallback_faces += 1;
                    face_triangles(scene, f)
                }
            };
            for t in tris {
                let area = (t[1] - t[0]).cross(t[2] - t[0]).dot(n) / 2.0;
                if area.is_nan() || area <= 0.0 {
                    continue;
                }
                let mut ids = [0u32; 3];
                for (k, p) in t.iter().enumerate() {
                    let key = [p.x.to_bits(), p.y.to_bits(), p.z.to_bits()];
                    ids[k] = *index.entry(key).or_insert_with(|| {
                        mesh.positions.push(*p);
                        (mesh.positions.len() - 1) as u32
                    });
                }
                mesh.patches.push(Patch {
                    vertices: ids,
                    face: f,
                    area,
                    normal: n,
                    centroid: (t[0] + t[1] + t[2]) / 3.0,
                });
            }
        }
        mesh
    }

    /// The three corners of patch `p`.
    #[must_use]
    pub fn corners(&self, p: usize) -> [DVec3; 3] {
        self.patches[p].vertices.map(|i| self.positions[i as usize])
    }

    /// The BVH of the patches (triangle `p` of face id `p`), for shadow rays and ray-cast
    /// form factors: the one build every ray query of the solver shares the preset of.
    #[must_use]
    pub fn patch_bvh(&self) -> Bvh {
        let n = self.patches.len();
        let set = TriangleSet {
            vertices: (0..n).map(|p| self.corners(p)).collect(),
            faces: (0..n as u32).collect(),
        };
        Bvh::build(&set, BuildPreset::Medium)
    }

    /// Total area.
    #[must_use]
    pub fn area(&self) -> f64 {
        self.patches.iter().map(|p| p.area).sum()
    }
}

fn newell(p: &[DVec3]) -> DVec3 {
    let mut n = DVec3::ZERO;
    for i in 0..p.len() {
        let (a, b) = (p[i], p[(i + 1) % p.len()]);
        n += DVec3::new(
            (a.y - b.y) * (a.z + b.z),
            (a.z - b.z) * (a.x + b.x),
            (a.x - b.x) * (a.y + b.y),
        );
    }
    n.normalize_or_zero()
}

/// The face's own triangles (the scene's triangulation), in world space.
fn face_triangles(scene: &Scene, f: u32) -> Vec<[DVec3; 3]> {
    scene
        .triangles()
        .iter()
        .zip(scene.triangle_faces())
        .filter(|(_, tf)| **tf == f)
        .map(|(t, _)| t.map(|i| scene.position(i)))
        .collect()
}

/// A quad `p` cut into an n x m grid (n, m from the spacing `h` along its sides), two
/// triangles per cell, corners bilinear in the quad's own corners.
fn regular_quad(p: &[DVec3], h: f64) -> Vec<[DVec3; 3]> {
    let steps = |a: DVec3, b: DVec3| {
        if h.is_finite() {
            (((b - a).length() / h).ceil() as usize).clamp(1, 4096)
        } else {
            1
        }
    };
    let n = steps(p[0], p[1]).max(steps(p[3], p[2]));
    let m = steps(p[0], p[3]).max(steps(p[1], p[2]));
    let at = |i: usize, j: usize| {
        let (u, v) = (i as f64 / n as f64, j as f64 / m as f64);
        let bottom = p[0] + (p[1] - p[0]) * u;
        let top = p[3] + (p[2] - p[3]) * u;
        bottom + (top - bottom) * v
    };
    let mut out = Vec::with_capacity(2 * n * m);
    for j in 0..m {
        for i in 0..n {
            let (a, b, c, d) = (at(i, j), at(i + 1, j), at(i + 1, j + 1), at(i, j + 1));
            out.push([a, b, c]);
            out.push([a, c, d]);
        }
    }
    out
}

/// The constrained Delaunay refinement of the polygon `ring` (in 3D, on the plane of unit
/// normal `n`), or None when spade cannot take it.
fn cdt(ring: &[DVec3], n: DVec3, options: &MeshOptions) -> Option<Vec<[DVec3; 3]>> {
    let origin = ring[0];
    let (u, v) = {
        let (a, b) = n.any_orthonormal_pair();
        // Right-handed: u x v = n, so counter-clockwise in (u, v) is the front.
        if a.cross(b).dot(n) > 0.0 {
            (a, b)
        } else {
            (b, a)
        }
    };
    let to2 = |p: DVec3| Point2::new((p - origin).dot(u), (p - origin).dot(v));
    let mut t: ConstrainedDelaunayTriangulation<Point2<f64>> =
        ConstrainedDelaunayTriangulation::new();
    let mut handles = Vec::with_capacity(ring.len());
    let mut lift: HashMap<usize, DVec3> = HashMap::new();
    for &p in ring {
        let hd = t.insert(to2(p)).ok()?;
        lift.entry(hd.index()).or_insert(p);
        handles.push(hd);
    }
    for k in 0..handles.len() {
        let (a, b) = (handles[k], handles[(k + 1) % handles.len()]);
        if a == b {
            continue;
        }
        if !t.can_add_constraint(a, b) {
            return None;
        }
        t.add_constraint(a, b);
    }
    let mut params = RefinementParameters::<f64>::new()
        .exclude_outer_faces(true)
        .keep_constraint_edges()
        .with_angle_limit(AngleLimit::from_deg(options.min_angle_deg))
        .with_max_additional_vertices(1 << 20);
    if options.max_area.is_finite() {
        params = params.with_max_allowed_area(options.max_area);
    }
    let result = t.refine(params);
    let excluded: std::collections::HashSet<_> = result.excluded_faces.iter().copied().collect();
    let lifted = |h: spade::handles::FixedVertexHandle, p: Point2<f64>| {
        lift.get(&h.index())
            .copied()
            .unwrap_or_else(|| origin + u * p.x + v * p.y)
    };
    let mut out = Vec::new();
    for f in t.inner_faces() {
        if excluded.contains(&f.fix()) {
            continue;
        }
        let vs = f.vertices();
        let c = vs.map(|h| lifted(h.fix(), h.position()));
        out.push(c);
    }
    Some(out)
}
