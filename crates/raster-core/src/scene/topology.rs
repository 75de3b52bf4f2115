//! Mesh topology on exactly welded positions: the edge list with the faces on each side,
//! boundary and non-manifold edges, coplanar neighbours, creases and, per view, silhouettes.
//!
//! An edge is an unordered pair of welded vertices used by at least one polygon edge
//! (DESIGN.md: topology is computed on positions welded exactly, not on tobj's indices).
//! [`EdgeList::compute`] sorts every polygon edge by its vertex pair, O(E log E); edges are
//! in order of their vertex pairs, and the faces of each edge in face order. Each face use
//! records whether the face walks the edge from its smaller vertex to its larger one, so
//! orientation (an edge of two faces walked once each way) is read off directly. Coplanar
//! neighbours are decided exactly (Shewchuk's `orient3d` on the f32 positions: every vertex
//! of both faces on one plane, normals pointing the same way); creases compare the angle
//! between the faces' Newell normals with a threshold; silhouettes compare the faces' facing
//! for a view, decided exactly (`EdgeList::classify`, in the view layer). Degenerate input: edges of a
//! repeated vertex (`a == a`) are not edges; faces with no normal are never coplanar with
//! anything and make no crease.

use glam::DVec3;

use rayon::prelude::*;

use crate::geom::plane::Plane;
use crate::geom::predicates::orient3d;
use crate::geom::triangulate::newell_normal;
use crate::scene::mesh::Mesh;

/// One use of an edge by a face.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct EdgeFace {
    /// The face.
    pub face: u32,
    /// True when the face walks the edge from `vertices[0]` to `vertices[1]`.
    pub forward: bool,
}

/// An edge between two welded vertices.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct Edge {
    /// Its welded vertices, smaller index first.
    pub vertices: [u32; 2],
    first: u32,
    count: u32,
    /// Its two faces are coplanar neighbours: both faces planar on one plane (exactly),
    /// facing the same way, so the edge is invisible in a drawing of the surface.
    pub coplanar: bool,
    /// Every face using it has zero area (no plane): a segment, not the side of a surface,
    /// which no drawing draws (as every surface method skips such faces).
    pub degenerate: bool,
}

impl Edge {
    /// Number of face uses.
    #[must_use]
    pub fn face_count(&self) -> usize {
        self.count as usize
    }
    /// Used by one face only.
    #[must_use]
    pub fn is_boundary(&self) -> bool {
        self.count == 1
    }
    /// Used by three or more faces.
    #[must_use]
    pub fn is_non_manifold(&self) -> bool {
        self.count > 2
    }
}

/// How an edge looks in a view ([`EdgeList::classify`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub struct EdgeClass {
    /// Used by one face only.
    pub boundary: bool,
    /// Used by three or more faces.
    pub non_manifold: bool,
    /// Between two faces of which one faces the eye and the other faces away (a contour
    /// edge of the view).
    pub silhouette: bool,
    /// Between two faces whose normals differ by more than the crease angle.
    pub crease: bool,
    /// Between coplanar neighbours ([`Edge::coplanar`]).
    pub coplanar: bool,
    /// Every face using it has zero area ([`Edge::degenerate`]).
    pub degenerate: bool,
}

impl EdgeClass {
    /// A feature line of a drawing: boundary, silhouette or crease (non-manifold edges too).
    #[must_use]
    pub fn is_feature(&self) -> bool {
        !self.degenerate && (self.boundary || self.non_manifold || self.silhouette || self.crease)
    }
}

/// Every edge of a scene's welded mesh with the faces on each side.
#[derive(Debug, Clone, PartialEq)]
pub struct EdgeList {
    edges: Vec<Edge>,
    uses: Vec<EdgeFace>,
    /// For each face, its edges in the order of its vertices (edge `i` joins vertex `i` and
    /// vertex `i + 1`); `u32::MAX` where the two vertices are the same.
    face_edges: Vec<u32>,
    face_edge_start: Vec<u32>,
}

impl EdgeList {
    /// Computes the edge list (prefer [`Scene::edges`](crate::Scene::edges), which keeps it).
    #[must_use]
    pub fn compute(scene: &Mesh) -> Self {
        // Every polygon edge as (smaller vertex, larger vertex, face, forward, corner slot).
        let mut all: Vec<(u32, u32, u32, bool, u32)> = Vec::new();
        let mut face_edge_start = Vec::with_capacity(scene.face_count() + 1);
        let mut slot = 0u32;
        for f in 0..scene.face_count() as u32 {
            face_edge_start.push(slot);
            let v = scene.face_vertices(f);
            for i in 0..v.len() {
                let (a, b) = (v[i], v[(i + 1) % v.len()]);
                if a != b {
                    all.push((a.min(b), a.max(b), f, a < b, slot));
                }
                slot += 1;
            }
        }
        face_edge_start.push(slot);
        all.sort_unstable();
        let mut edges = Vec::new();
        let mut uses = Vec::with_capacity(all.len());
        let mut face_edges = vec![u32::MAX; slot as usize];
        let mut i = 0;
        while i < all.len() {
            let (a, b) = (all[i].0, all[i].1);
            let first = uses.len() as u32;
            let id = edges.len() as u32;
            while i < all.len() && all[i].0 == a && all[i].1 == b {
                uses.push(EdgeFace {
                    face: all[i].2,
                    forward: all[i].3,
                });
                face_edges[all[i].4 as usize] = id;
                i += 1;
            }
            edges.push(Edge {
                vertices: [a, b],
                first,
                count: uses.len() as u32 - first,
                coplanar: false,
                degenerate: false,
            });
        }
        let mut list = Self {
            edges,
            uses,
            face_edges,
            face_edge_start,
        };
        // Each face's anchor once (flat faces have none), then its exact planarity; the
        // per-edge tests in parallel (each edge's flags depend on its two faces only).
        let anchors: Vec<Option<[DVec3; 3]>> = (0..scene.face_count() as u32)
            .into_par_iter()
            .map(|f| anchor(scene, f))
            .collect();
        let planar: Vec<bool> = (0..scene.face_count() as u32)
            .into_par_iter()
            .map(|f| anchors[f as usize].is_some_and(|a| on_plane(scene, &a, f)))
            .collect();
        let flags: Vec<(bool, bool)> = (0..list.edges.len() as u32)
            .into_par_iter()
            .map(|e| {
                let faces = list.faces(e);
                let degenerate = faces.iter().all(|u| anchors[u.face as usize].is_none());
                let coplanar = faces.len() == 2 && {
                    let (f, g) = (faces[0].face, faces[1].face);
                    planar[f as usize]
                        && planar[g as usize]
                        && anchors[f as usize]
                            .is_some_and(|a| coplanar_with_anchor(scene, &a, f, g))
                };
                (coplanar, degenerate)
            })
            .collect();
        for (edge, (coplanar, degenerate)) in list.edges.iter_mut().zip(flags) {
            edge.coplanar = coplanar;
            edge.degenerate = degenerate;
        }
        list
    }

    /// Number of edges.
    #[must_use]
    pub fn len(&self) -> usize {
        self.edges.len()
    }
    /// True when there are none.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.edges.is_empty()
    }
    /// All edges, in order of their vertex pairs.
    #[must_use]
    pub fn edges(&self) -> &[Edge] {
        &self.edges
    }
    /// Edge `e`.
    #[must_use]
    pub fn get(&self, e: u32) -> &Edge {
        &self.edges[e as usize]
    }
    /// The faces using edge `e`, in face order.
    #[must_use]
    pub fn faces(&self, e: u32) -> &[EdgeFace] {
        let edge = &self.edges[e as usize];
        &self.uses[edge.first as usize..(edge.first + edge.count) as usize]
    }
    /// The edges of face `f`, one per polygon edge in vertex order (`u32::MAX` for an edge
    /// from a vertex to itself).
    #[must_use]
    pub fn face_edges(&self, f: u32) -> &[u32] {
        let (a, b) = (
            self.face_edge_start[f as usize],
            self.face_edge_start[f as usize + 1],
        );
        &self.face_edges[a as usize..b as usize]
    }
    /// Number of boundary edges.
    #[must_use]
    pub fn boundary_count(&self) -> u64 {
        self.edges.iter().filter(|e| e.is_boundary()).count() as u64
    }
    /// Number of non-manifold edges.
    #[must_use]
    pub fn non_manifold_count(&self) -> u64 {
        self.edges.iter().filter(|e| e.is_non_manifold()).count() as u64
    }
    /// True when every edge with two faces is walked once each way by them.
    #[must_use]
    pub fn oriented(&self) -> bool {
        (0..self.edges.len() as u32).all(|e| {
            let f = self.faces(e);
            f.len() != 2 || f[0].forward != f[1].forward
        })
    }

    /// Angle in radians between the normals of the two faces of edge `e` (0 for a flat
    /// continuation, up to pi for a fold back), or None when it does not have exactly two
    /// faces or one has no normal. `normals` are unit face normals ([`crate::face_normals`]).
    #[must_use]
    pub fn dihedral_angle(&self, e: u32, normals: &[DVec3]) -> Option<f64> {
        let f = self.faces(e);
        if f.len() != 2 {
            return None;
        }
        let (a, b) = (normals[f[0].face as usize], normals[f[1].face as usize]);
        if a == DVec3::ZERO || b == DVec3::ZERO {
            return None;
        }
        // The faces of an oriented edge wind it opposite ways; if they wind it the same way
        // one of them is flipped, and its normal is turned for the comparison.
        let b = if f[0].forward == f[1].forward { -b } else { b };
        Some(a.angle_between(b))
    }
}

/// Three vertices of face `f` spanning its plane (the largest fan triangle along the
/// Newell normal), or None for a degenerate face.
fn anchor(scene: &Mesh, f: u32) -> Option<[DVec3; 3]> {
    Plane::from_points(&scene.face_points(f)).map(|pl| pl.anchor)
}

/// Every vertex of face `g` on the plane of anchor `a`, exactly. A vertex at one of the
/// anchor's own points is on it without a test (`orient3d` would return exactly 0 there,
/// after its slow adaptive stage: the fast estimate of a zero determinant never decides).
fn on_plane(scene: &Mesh, a: &[DVec3; 3], g: u32) -> bool {
    scene.face_vertices(g).iter().all(|&i| {
        let p = scene.position(i);
        a.contains(&p) || orient3d(a[0], a[1], a[2], p) == 0.0
    })
}

/// Faces `f` and `g` (each exactly planar) lie on one plane and face the same way.
pub(crate) fn coplanar_pair(scene: &Mesh, f: u32, g: u32) -> bool {
    anchor(scene, f).is_some_and(|a| coplanar_with_anchor(scene, &a, f, g))
}

/// [`coplanar_pair`] with the anchor `a` of `f` already found.
fn coplanar_with_anchor(scene: &Mesh, a: &[DVec3; 3], f: u32, g: u32) -> bool {
    let on = on_plane(scene, a, g);
    let pf: Vec<DVec3> = scene
        .face_vertices(f)
        .iter()
        .map(|&i| scene.position(i))
        .collect();
    let pg: Vec<DVec3> = scene
        .face_vertices(g)
        .iter()
        .map(|&i| scene.position(i))
        .collect();
    on && newell_normal(&pf).dot(newell_normal(&pg)) > 0.0
}
