//! Section views ("retall"): a cutting plane ([`SectionPlane`]) removes the half-space in
//! front of it, and [`Scene::sectioned`] builds the scene that is left, each closed object
//! capped where the plane cuts it.
//!
//! Sign convention: a point `x` with `normal . x + offset > 0` is in front of the plane and
//! removed; `normal . x + offset <= 0` is kept (a point on the plane is kept). The plane is
//! given in world space and need not be normalised.
//!
//! The construction is the geometric one of the section view in Foley, van Dam, Feiner and
//! Hughes (1990, clipping a solid by a half-space, then closing it): every face is clipped to
//! the kept half-space (Sutherland and Hodgman 1974, one plane), the crossing point of an
//! edge computed once from its two welded endpoints in a fixed order, so the two faces that
//! share the edge get the same point and the cut has no cracks. For every closed, outward
//! object ([`crate::SceneTraits::outward_objects`]) the cap is closed from the kept faces'
//! topology: the directed edges that only one kept face of the object walks (the cut, which
//! the plane made) are reversed and chained into loops, so each cap faces the removed side
//! (`+normal`) and the cut object is closed and outward again. Each loop winding
//! counter-clockwise about `+normal` is a cap polygon, one new face in the cap material;
//! loops winding the other way are holes ([`SectionError::CapWithHole`]: a cap with a hole
//! is not built). Open objects are cut, not capped (counted). Faces keep their order, their
//! material and their object; each object's caps follow its kept faces, in loop order, so
//! face ids are deterministic; [`Sectioned::face_of`] maps every face of the scene to its id
//! in the sectioned scene.
//!
//! Cost: O(V + F + E log E) for F faces, E edges. Ties and degenerate input: vertices are
//! classified by the sign of `normal . x + offset` evaluated in f64 on the f32 positions
//! (exact for axis-aligned planes through vertices given as integers), a vertex on the plane
//! is kept, a face lying in the plane is kept whole and makes no cap there; a clipped face
//! with fewer than three distinct points is dropped; an object wholly in front disappears,
//! wholly behind is unchanged. A chain of cut edges that does not close (a non-manifold cut)
//! is left out and counted.

use std::collections::HashMap;

use glam::{DVec3, Vec3};

use crate::geom::triangulate::newell_normal;
use crate::scene::builder::{SceneBuilder, SceneError};
use crate::scene::mesh::{BACKGROUND, Material};
use crate::scene::world::Scene;

/// A cutting plane `normal . x + offset = 0` in world space; points with
/// `normal . x + offset > 0` are in front of it and removed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SectionPlane {
    normal: DVec3,
    offset: f64,
}

/// Why a section could not be made.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SectionError {
    /// The text is not four comma-separated numbers.
    #[error("a section plane is four comma-separated numbers \"nx,ny,nz,d\", not `{0}`")]
    Syntax(String),
    /// A coefficient is NaN or infinite.
    #[error("the section plane's coefficients must be finite, not {0:?}")]
    NonFinite([f64; 4]),
    /// The normal is zero.
    #[error("the section plane's normal (nx, ny, nz) must not be zero")]
    ZeroNormal,
    /// The scene has a boolean operation (its operands would change under the cut).
    #[error("a section of a scene with a boolean operation (csg) is not supported")]
    Csg,
    /// A cap would have a hole (a loop of the cut inside another).
    #[error(
        "object {object} ({name}): its cut has a loop inside another; caps with holes are not supported"
    )]
    CapWithHole {
        /// The object.
        object: u32,
        /// Its name.
        name: String,
    },
    /// The sectioned scene could not be built (everything removed: no face left).
    #[error("the sectioned scene: {0}")]
    Scene(#[from] SceneError),
}

impl SectionPlane {
    /// The plane `normal . x + offset = 0`.
    ///
    /// # Errors
    /// [`SectionError::NonFinite`] or [`SectionError::ZeroNormal`].
    pub fn new(normal: DVec3, offset: f64) -> Result<Self, SectionError> {
        let all = [normal.x, normal.y, normal.z, offset];
        if !all.iter().all(|c| c.is_finite()) {
            return Err(SectionError::NonFinite(all));
        }
        if normal == DVec3::ZERO {
            return Err(SectionError::ZeroNormal);
        }
        Ok(Self { normal, offset })
    }

    /// Parses `"nx,ny,nz,d"` (spaces around the numbers allowed).
    ///
    /// # Errors
    /// [`SectionError`]: not four numbers, a non-finite one, or a zero normal.
    pub fn parse(s: &str) -> Result<Self, SectionError> {
        let v: Vec<f64> = s
            .split(',')
            .map(|x| x.trim().parse::<f64>())
            .collect::<Result<_, _>>()
            .map_err(|_| SectionError::Syntax(s.to_owned()))?;
        match v[..] {
            [x, y, z, d] => Self::new(DVec3::new(x, y, z), d),
            _ => Err(SectionError::Syntax(s.to_owned())),
        }
    }

    /// The normal (as given, not normalised).
    #[must_use]
    pub fn normal(&self) -> DVec3 {
        self.normal
    }

    /// The offset `d`.
    #[must_use]
    pub fn offset(&self) -> f64 {
        self.offset
    }

    /// `normal . p + offset`: positive in front (removed), zero on the plane.
    #[must_use]
    #[inline]
    pub fn value(&self, p: DVec3) -> f64 {
        self.normal.dot(p) + self.offset
    }
}

impl std::str::FromStr for SectionPlane {
    type Err = SectionError;
    fn from_str(s: &str) -> Result<Self, SectionError> {
        Self::parse(s)
    }
}

/// The default cap material: a saturated red, matte, named `section-cap`.
#[must_use]
pub fn default_cap_material() -> Material {
    Material {
        name: "section-cap".to_owned(),
        ka: Vec3::new(0.85, 0.12, 0.1),
        kd: Vec3::new(0.85, 0.12, 0.1),
        ks: Vec3::ZERO,
        ..Material::default()
    }
}

/// One cap polygon: a loop of the cut of a closed object.
#[derive(Debug, Clone, PartialEq)]
pub struct Cap {
    /// The object it closes (an index into the original scene's objects).
    pub object: u32,
    /// Its face id in the sectioned scene.
    pub face: u32,
    /// Its vertices (world space), counter-clockwise about the plane's normal.
    pub points: Vec<DVec3>,
    /// Which piece of its object the cap closes: false for the kept piece (a closed object,
    /// or an open one whose own boundary lies wholly in front of the plane), true for the
    /// removed piece (an open object whose boundary lies wholly behind it: the holes are
    /// kept, and the part cut away with the cap is closed).
    pub closes_removed: bool,
}

/// Counters of a section.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct SectionReport {
    /// The farthest a crossing point moved when rounded to the scene's f32 positions (world
    /// units): the cut of the sectioned scene lies this close to the plane's. Zero where
    /// every crossing is representable; large far from the origin (about 0.03 at 1e6).
    pub max_rounding: f64,
    /// Faces split by the plane.
    pub split_faces: u64,
    /// Faces wholly in front, removed.
    pub removed_faces: u64,
    /// Cap polygons made.
    pub caps: u64,
    /// Objects the plane cuts that get no cap: open ones whose boundary is on both sides of
    /// the plane or on it, or whose cut does not close into loops, and inward ones.
    pub uncapped_objects: u64,
    /// Open objects capped: their cut on the plane closes into loops.
    pub open_capped: u64,
    /// Chains of cut edges that did not close, left out.
    pub open_chains: u64,
}

/// A scene cut by a plane, with its caps.
#[derive(Debug)]
pub struct Sectioned {
    /// The scene that is left, capped.
    pub scene: Scene,
    /// The plane.
    pub plane: SectionPlane,
    /// Per face of the original scene: its id in [`Sectioned::scene`], or BACKGROUND when
    /// it lay wholly in front and was removed.
    pub face_of: Vec<u32>,
    /// The caps, in face id order.
    pub caps: Vec<Cap>,
    /// Counters.
    pub report: SectionReport,
}

/// The two coordinates kept when projecting along the largest component of `n`.
fn drop_axis(n: DVec3) -> impl Fn(DVec3) -> (f64, f64) {
    let a = n.abs();
    let axis = if a.x >= a.y && a.x >= a.z {
        0
    } else if a.y >= a.z {
        1
    } else {
        2
    };
    move |p: DVec3| match axis {
        0 => (p.y, p.z),
        1 => (p.z, p.x),
        _ => (p.x, p.y),
    }
}

impl Sectioned {
    /// The cap of `object` whose polygon contains the point `p` of the plane (even-odd, in
    /// the plane's projection), with `true`; or the object's first cap with `false` when
    /// none does (a point at a cap's edge, within rounding: the caller counts these); or
    /// None when the object has no cap.
    #[must_use]
    pub fn cap_at(&self, object: u32, p: DVec3) -> Option<(u32, bool)> {
        let proj = drop_axis(self.plane.normal);
        let (px, py) = proj(p);
        let mut first = None;
        for c in self.caps.iter().filter(|c| c.object == object) {
            first.get_or_insert(c.face);
            let mut inside = false;
            let n = c.points.len();
            for i in 0..n {
                let (ax, ay) = proj(c.points[i]);
                let (bx, by) = proj(c.points[(i + 1) % n]);
                if (ay > py) != (by > py) && px < ax + (py - ay) * (bx - ax) / (by - ay) {
                    inside = !inside;
                }
            }
            if inside {
                return Some((c.face, true));
            }
        }
        first.map(|f| (f, false))
    }
}

/// The bits of an f32 point, +0 and -0 alike (the builder's welding key).
fn key(p: Vec3) -> [u32; 3] {
    [p.x + 0.0, p.y + 0.0, p.z + 0.0].map(f32::to_bits)
}

impl Scene {
    /// The scene cut by `plane`: the part behind it (module doc), every closed, outward object
    /// capped in `cap` (a material added to the scene's, or the scene's own material of the
    /// same name).
    ///
    /// # Errors
    /// [`SectionError`]: a scene with a boolean operation, a cap with a hole, or nothing left.
    pub fn sectioned(
        &self,
        plane: &SectionPlane,
        cap: &Material,
    ) -> Result<Sectioned, SectionError> {
        if self.csg().is_some() {
            return Err(SectionError::Csg);
        }
        let traits = self.traits();
        let mut report = SectionReport::default();
        let mut b = SceneBuilder::new();
        for m in self.materials() {
            b.material(m.clone());
        }
        let cap_material = match self.materials().iter().position(|m| m.name == cap.name) {
            Some(i) => i as u32,
            None => b.material(cap.clone()),
        };
        for l in self.lights() {
            b.light(*l);
        }
        b.ambient(self.ambient());
        let side: Vec<f64> = (0..self.positions().len() as u32)
            .map(|i| plane.value(self.position(i)))
            .collect();
        // The crossing point of edge (i, j), the same from either face.
        let crossing = |i: u32, j: u32| -> DVec3 {
            let (i, j) = if i < j { (i, j) } else { (j, i) };
            let (si, sj) = (side[i as usize], side[j as usize]);
            let (p, q) = (self.position(i), self.position(j));
            p + (q - p) * (si / (si - sj))
        };
        let rounding = std::cell::Cell::new(0.0f64);
        // Clips the ring of welded vertices `v` (corner normals `n`) to the kept half-space.
        let clip_ring = |v: &[u32], n: Option<&[Vec3]>| -> (Vec<Vec3>, Vec<Vec3>) {
            let mut pts: Vec<Vec3> = Vec::with_capacity(v.len() + 1);
            let mut nrm: Vec<Vec3> = Vec::with_capacity(v.len() + 1);
            for k in 0..v.len() {
                let l = (k + 1) % v.len();
                let (i, j) = (v[k], v[l]);
                let (si, sj) = (side[i as usize], side[j as usize]);
                if si <= 0.0 {
                    pts.push(self.positions()[i as usize]);
                    nrm.push(n.map_or(Vec3::ZERO, |n| n[k]));
                }
                if (si < 0.0 && sj > 0.0) || (si > 0.0 && sj < 0.0) {
                    let x = crossing(i, j);
                    let r = (x - x.as_vec3().as_dvec3()).length();
                    rounding.set(rounding.get().max(r));
                    pts.push(x.as_vec3());
                    let t = (si / (si - sj)) as f32;
                    nrm.push(n.map_or(Vec3::ZERO, |n| n[k] + (n[l] - n[k]) * t));
                }
            }
            // Drop points that rounding made equal to the one before.
            dedup_ring(&pts, &nrm)
        };
        // The first scene triangle of each face (they come in face order).
        let mut tri_start = vec![0u32; self.face_count() + 1];
        for &f in self.triangle_faces() {
            tri_start[f as usize + 1] += 1;
        }
        for f in 0..self.face_count() {
            tri_start[f + 1] += tri_start[f];
        }
        // A split face of more than three corners, cut along its own triangles (so a
        // non-planar face keeps its surface): the boundary of its triangles' kept pieces and
        // the pieces as its triangles; None when the pieces do not make one polygon.
        let clip_by_triangles = |f: u32| -> Option<Ring> {
            let start = self.faces()[f as usize].start;
            let normals = self.obj_normals(f);
            let tris = tri_start[f as usize] as usize..tri_start[f as usize + 1] as usize;
            let pieces: Vec<(Vec<Vec3>, Vec<Vec3>)> = tris
                .map(|t| {
                    let corner = self.triangle_corners()[t].map(|c| (c - start) as usize);
                    let n = normals.map(|n| corner.map(|k| n[k]));
                    clip_ring(&self.triangles()[t], n.as_ref().map(<[Vec3; 3]>::as_slice))
                })
                .filter(|p| p.0.len() >= 3)
                .collect();
            let (loops, open) =
                unmatched_loops(pieces.iter().map(|p| p.0.as_slice()), false, |_, _| true);
            let [ring] = &loops[..] else { return None };
            if open > 0 {
                return None;
            }
            let at: HashMap<[u32; 3], u32> = ring
                .iter()
                .enumerate()
                .map(|(i, &p)| (key(p), i as u32))
                .collect();
            let mut nrm = vec![Vec3::ZERO; ring.len()];
            let mut out = Vec::new();
            for (pts, ns) in &pieces {
                let idx: Vec<u32> = pts
                    .iter()
                    .map(|p| at.get(&key(*p)).copied())
                    .collect::<Option<_>>()?;
                for (&i, &n) in idx.iter().zip(ns) {
                    nrm[i as usize] = n;
                }
                out.extend((1..idx.len() - 1).map(|k| [idx[0], idx[k], idx[k + 1]]));
            }
            Some((ring.clone(), nrm, out))
        };
        let mut face_of = vec![BACKGROUND; self.face_count()];
        let mut caps = Vec::new();
        let mut next_face = 0u32;
        for (o, obj) in self.objects().iter().enumerate() {
            let faces = obj.first_face..obj.first_face + obj.face_count;
            // Clip every face of the object to the kept half-space.
            let mut kept: Vec<Kept> = Vec::new();
            let mut cut = false;
            for f in faces {
                let v = self.face_vertices(f);
                let normals = self.obj_normals(f);
                let material = self.faces()[f as usize].material;
                let front = v.iter().filter(|&&i| side[i as usize] > 0.0).count();
                if front > 0 {
                    cut = true;
                }
                if front == v.len() {
                    report.removed_faces += 1;
                    continue;
                }
                let back = v.iter().filter(|&&i| side[i as usize] < 0.0).count();
                if front == 0 {
                    kept.push((
                        f,
                        v.iter().map(|&i| self.positions()[i as usize]).collect(),
                        normals.map(<[Vec3]>::to_vec),
                        material,
                        self.given_triangles(f).map(<[[u32; 3]]>::to_vec),
                    ));
                    continue;
                }
                if back > 0 {
                    report.split_faces += 1;
                }
                let by_triangles = if back > 0 && v.len() > 3 {
                    clip_by_triangles(f)
                } else {
                    None
                };
                let (pts, nrm, tris) = match by_triangles {
                    Some((p, n, t)) => (p, n, Some(t)),
                    None => {
                        let (p, n) = clip_ring(v, normals);
                        (p, n, None)
                    }
                };
                if pts.len() < 3 {
                    report.removed_faces += 1;
                    continue;
                }
                kept.push((f, pts, normals.is_some().then_some(nrm), material, tris));
            }
            if kept.is_empty() {
                continue;
            }
            b.object(obj.name.clone());
            for (f, pts, nrm, m, tris) in &kept {
                let idx: Vec<u32> = pts.iter().map(|&p| b.position(p)).collect();
                match (tris, nrm) {
                    (Some(t), n) => b.face_with_triangles(&idx, n.as_deref(), t, *m),
                    (None, Some(n)) => b.face_with_normals(&idx, n, *m),
                    (None, None) => b.face(&idx, *m),
                };
                face_of[*f as usize] = next_face;
                next_face += 1;
            }
            if !cut {
                continue;
            }
            // The cut: directed edges walked by one kept face only, reversed. A closed object's
            // are all on the plane; an open object's also run along its own boundary, so only
            // those on the plane count, and it is capped only where they all close into loops
            // that face the removed side.
            let closed = traits.outward_objects[o];
            let on_plane = |p: Vec3| {
                let q = p.as_dvec3();
                plane.value(q).abs()
                    <= 1e-6 * (plane.normal.length() * q.length() + plane.offset.abs())
            };
            // An open object's own boundary (its original faces' unmatched edges).
            let boundary: std::collections::HashSet<([u32; 3], [u32; 3])> = if closed {
                Default::default()
            } else {
                let faces: Vec<Vec<Vec3>> = (obj.first_face..obj.first_face + obj.face_count)
                    .map(|f| {
                        self.face_vertices(f)
                            .iter()
                            .map(|&i| self.positions()[i as usize])
                            .collect()
                    })
                    .collect();
                let (_, _, edges) =
                    unmatched_edges(faces.iter().map(Vec::as_slice), false, |_, _| true);
                edges.iter().map(|&(p, q)| undirected(p, q).0).collect()
            };
            // Where an open object's own boundary lies: wholly behind the plane (Some(true):
            // the removed piece and the cap close), wholly in front (Some(false): the kept
            // piece and the cap close), or across or on it (None: nothing closes).
            let boundary_side =
                |k: [u32; 3]| plane.value(Vec3::from_array(k.map(f32::from_bits)).as_dvec3());
            let behind = boundary
                .iter()
                .all(|e| boundary_side(e.0) < 0.0 && boundary_side(e.1) < 0.0);
            let ahead = boundary
                .iter()
                .all(|e| boundary_side(e.0) > 0.0 && boundary_side(e.1) > 0.0);
            let closes_removed = !closed && behind;
            let (loops, open) =
                unmatched_loops(kept.iter().map(|k| k.1.as_slice()), true, |p, q| {
                    closed
                        || (on_plane(p) && on_plane(q) && !boundary.contains(&undirected(p, q).0))
                });
            let loops: Vec<Vec<DVec3>> = loops
                .iter()
                .map(|l| l.iter().map(|p| p.as_dvec3()).collect())
                .collect();
            let area = |points: &[DVec3]| newell_normal(points).dot(plane.normal);
            if !closed {
                if !(behind || ahead)
                    || open > 0
                    || loops.is_empty()
                    || loops.iter().any(|l| area(l) <= 0.0)
                {
                    report.uncapped_objects += 1;
                    continue;
                }
                report.open_capped += 1;
            }
            report.open_chains += open;
            for points in loops {
                let area = area(&points);
                if area < 0.0 {
                    return Err(SectionError::CapWithHole {
                        object: o as u32,
                        name: obj.name.clone(),
                    });
                }
                if area == 0.0 {
                    continue;
                }
                // The points are f32 already: `as_vec3` is exact.
                let idx: Vec<u32> = points.iter().map(|p| b.position(p.as_vec3())).collect();
                b.face(&idx, cap_material);
                caps.push(Cap {
                    object: o as u32,
                    face: next_face,
                    points,
                    closes_removed,
                });
                next_face += 1;
                report.caps += 1;
            }
        }
        report.max_rounding = rounding.get();
        let scene = b.build()?;
        Ok(Sectioned {
            scene,
            plane: *plane,
            face_of,
            caps,
            report,
        })
    }
}

/// A face cut along its triangles: its points, corner normals and triangles.
type Ring = (Vec<Vec3>, Vec<Vec3>, Vec<[u32; 3]>);

/// A kept face: its id, points, corner normals where it has them, material, and its own
/// triangles where it was cut along its original triangles.
type Kept = (
    u32,
    Vec<Vec3>,
    Option<Vec<Vec3>>,
    u32,
    Option<Vec<[u32; 3]>>,
);

/// The closed loops of the directed edges of `polys` that no polygon walks the other way
/// (reversed when `reverse`), chained in the order the polygons give them, and the number
/// of chains that did not close.
fn unmatched_loops<'p>(
    polys: impl Iterator<Item = &'p [Vec3]> + Clone,
    reverse: bool,
    keep: impl Fn(Vec3, Vec3) -> bool,
) -> (Vec<Vec<Vec3>>, u64) {
    let (loops, open, _) = unmatched_edges(polys, reverse, keep);
    (loops, open)
}

/// An edge `p -> q` as the welding keys of its ends in order, and +1 where that is its
/// direction, -1 where it runs the other way.
fn undirected(p: Vec3, q: Vec3) -> (([u32; 3], [u32; 3]), i32) {
    let (kp, kq) = (key(p), key(q));
    if kp < kq {
        ((kp, kq), 1)
    } else {
        ((kq, kp), -1)
    }
}

/// [`unmatched_loops`], and the unmatched edges themselves.
#[allow(clippy::type_complexity)]
fn unmatched_edges<'p>(
    polys: impl Iterator<Item = &'p [Vec3]> + Clone,
    reverse: bool,
    keep: impl Fn(Vec3, Vec3) -> bool,
) -> (Vec<Vec<Vec3>>, u64, Vec<(Vec3, Vec3)>) {
    // Net count of each undirected edge's walks (+1 for a -> b with key a < key b).
    let mut net: HashMap<([u32; 3], [u32; 3]), i32> = HashMap::new();
    let walks = || {
        polys.clone().flat_map(|pts| {
            (0..pts.len())
                .map(move |k| (pts[k], pts[(k + 1) % pts.len()]))
                .filter(|&(p, q)| key(p) != key(q))
        })
    };
    for (p, q) in walks() {
        let (e, d) = undirected(p, q);
        *net.entry(e).or_insert(0) += d;
    }
    let mut edges: Vec<(Vec3, Vec3)> = Vec::new();
    for (p, q) in walks() {
        let (e, d) = undirected(p, q);
        let n = net.get_mut(&e).expect("counted above");
        if *n * d > 0 && keep(p, q) {
            *n -= d;
            edges.push(if reverse { (q, p) } else { (p, q) });
        }
    }
    let mut out_of: HashMap<[u32; 3], Vec<usize>> = HashMap::new();
    for (i, &(a, _)) in edges.iter().enumerate() {
        out_of.entry(key(a)).or_default().push(i);
    }
    let mut used = vec![false; edges.len()];
    let mut loops = Vec::new();
    let mut open = 0;
    for s in 0..edges.len() {
        if used[s] {
            continue;
        }
        used[s] = true;
        let start = key(edges[s].0);
        let mut chain = vec![edges[s].0];
        let mut at = edges[s].1;
        let closed = loop {
            if key(at) == start {
                break true;
            }
            chain.push(at);
            let next = out_of
                .get(&key(at))
                .and_then(|v| v.iter().copied().find(|&i| !used[i]));
            match next {
                Some(i) => {
                    used[i] = true;
                    at = edges[i].1;
                }
                None => break false,
            }
        };
        if closed && chain.len() >= 3 {
            loops.push(chain);
        } else {
            open += 1;
        }
    }
    (loops, open, edges)
}

/// The points of `pts` without those that equal (as f32) the one before.
fn dedup_ring<T: Copy>(pts: &[Vec3], extra: &[T]) -> (Vec<Vec3>, Vec<T>) {
    let n = pts.len();
    let keep = |k: usize| n == 1 || key(pts[k]) != key(pts[(k + n - 1) % n]);
    let p = (0..n).filter(|&k| keep(k)).map(|k| pts[k]).collect();
    let e = (0..extra.len())
        .filter(|&k| keep(k))
        .map(|k| extra[k])
        .collect();
    (p, e)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geom::Polygon;

    /// Cubes `[lo, lo + 2]^3`, one object each, faces outward.
    fn cubes(los: &[Vec3]) -> Scene {
        cubes_without(los, None)
    }

    /// [`cubes`], each without face `skip` (2: the bottom, y = lo.y) where given.
    fn cubes_without(los: &[Vec3], skip: Option<usize>) -> Scene {
        let mut b = SceneBuilder::new();
        for (k, &lo) in los.iter().enumerate() {
            b.object(format!("cube{k}"));
            let c: Vec<u32> = (0..8)
                .map(|i| {
                    let o = Vec3::new((i & 1) as f32, ((i >> 1) & 1) as f32, ((i >> 2) & 1) as f32);
                    b.position(lo + 2.0 * o)
                })
                .collect();
            for (k, f) in [
                [0, 4, 6, 2],
                [1, 3, 7, 5],
                [0, 1, 5, 4],
                [2, 6, 7, 3],
                [0, 2, 3, 1],
                [4, 5, 7, 6],
            ]
            .into_iter()
            .enumerate()
            {
                if skip != Some(k) {
                    b.face(&f.map(|i| c[i]), 0);
                }
            }
        }
        b.build().unwrap()
    }

    fn plane(n: [f64; 3], d: f64) -> SectionPlane {
        SectionPlane::new(DVec3::from(n), d).unwrap()
    }

    /// One case: the plane, the caps' areas, whether the kept cube is closed and outward.
    fn check(p: SectionPlane, areas: &[f64]) -> Sectioned {
        let scene = cubes(&[Vec3::ZERO]);
        let s = scene.sectioned(&p, &default_cap_material()).unwrap();
        let got: Vec<f64> = s
            .caps
            .iter()
            .map(|c| {
                Polygon {
                    face: c.face,
                    split: false,
                    points: c.points.clone(),
                }
                .area()
            })
            .collect();
        assert_eq!(got.len(), areas.len(), "{p:?}: {got:?}");
        for (g, a) in got.iter().zip(areas) {
            assert!((g - a).abs() < 1e-5 * a, "{p:?}: cap area {g}, not {a}");
        }
        let t = s.scene.traits();
        assert!(t.closed && t.outward_objects == [true], "{p:?}: {t:?}");
        for c in &s.caps {
            // Caps face the removed side.
            let n = newell_normal(&c.points);
            assert!(n.dot(p.normal()) > 0.0, "{p:?}");
            assert!(c.points.iter().all(|&q| p.value(q).abs() < 1e-6), "{p:?}");
        }
        s
    }

    #[test]
    fn a_cube_cut_by_planes_gets_caps_of_the_analytic_area() {
        // Axis plane through the middle: a 2 x 2 square; the x = 2 face is removed.
        let s = check(plane([1.0, 0.0, 0.0], -1.0), &[4.0]);
        assert_eq!((s.report.split_faces, s.report.removed_faces), (4, 1));
        assert_eq!(s.face_of[1], BACKGROUND);
        // Oblique, through the centre, normal to the diagonal: a regular hexagon, 3 sqrt 3.
        check(plane([1.0, 1.0, 1.0], -3.0), &[3.0 * 3f64.sqrt()]);
        // Through three vertices: an equilateral triangle of side 2 sqrt 2.
        check(plane([1.0, 1.0, 1.0], -2.0), &[2.0 * 3f64.sqrt()]);
        // Through two opposite edges: a 2 x 2 sqrt 2 rectangle.
        check(plane([1.0, 0.0, -1.0], 0.0), &[4.0 * 2f64.sqrt()]);
        // Scaled normal and offset: the same plane.
        check(plane([-3.0, 0.0, 0.0], 3.0), &[4.0]);
        // Crossings that are not representable: the two faces at each cut edge still share
        // one rounded point, so the kept cube and its cap close (no crack); the cap's area is
        // its shadow on z = 0 over the cosine of the plane's tilt.
        let p = plane([0.3, 0.7, 1.1], -1.9);
        let s = cubes(&[Vec3::ZERO])
            .sectioned(&p, &default_cap_material())
            .unwrap();
        assert!(s.scene.traits().closed_objects[0] && s.report.max_rounding > 0.0);
        assert_eq!((s.caps.len(), s.report.open_chains), (1, 0));
        let n = newell_normal(&s.caps[0].points);
        let cos = p.normal().normalize().z;
        assert!((n.length() / 2.0 - n.z / 2.0 / cos).abs() < 1e-6);
    }

    #[test]
    fn planes_through_a_face_or_an_edge_or_behind_leave_the_cube_whole() {
        for p in [
            plane([1.0, 0.0, 0.0], -2.0),
            plane([1.0, 1.0, 0.0], -4.0),
            plane([0.0, 0.0, 1.0], -7.0),
        ] {
            let s = check(p, &[]);
            assert_eq!(s.scene.face_count(), 6);
            assert_eq!(s.face_of, (0..6).collect::<Vec<u32>>());
            let whole = cubes(&[Vec3::ZERO]);
            for f in 0..6 {
                assert_eq!(s.scene.face_points(f), whole.face_points(f));
            }
        }
    }

    #[test]
    fn an_object_wholly_in_front_disappears() {
        let scene = cubes(&[Vec3::ZERO, Vec3::new(5.0, 0.0, 0.0)]);
        let s = scene
            .sectioned(&plane([1.0, 0.0, 0.0], -4.0), &default_cap_material())
            .unwrap();
        assert_eq!(s.scene.face_count(), 6);
        assert_eq!(s.scene.objects().len(), 1);
        assert!(s.face_of[6..].iter().all(|&f| f == BACKGROUND));
        // Everything in front: nothing left is a clear error.
        let e = scene
            .sectioned(&plane([1.0, 0.0, 0.0], 10.0), &default_cap_material())
            .unwrap_err();
        assert_eq!(e, SectionError::Scene(SceneError::Empty));
    }

    #[test]
    fn open_objects_are_cut_not_capped() {
        let mut b = SceneBuilder::new();
        let v = [
            [0.0, 0.0, 0.0],
            [2.0, 0.0, 0.0],
            [2.0, 2.0, 0.0],
            [0.0, 2.0, 0.0],
        ]
        .map(|p| b.position(Vec3::from(p)));
        b.face(&v, 0);
        let s = b
            .build()
            .unwrap()
            .sectioned(&plane([1.0, 0.0, 0.0], -1.0), &default_cap_material())
            .unwrap();
        assert_eq!((s.caps.len(), s.report.uncapped_objects), (0, 1));
        // Cut along its two triangles: the diagonal's crossing (1, 1) is a corner of the cut;
        // the pieces (a triangle and a quad) are its three triangles.
        let kept = s.scene.face_points(0);
        assert_eq!(kept.len(), 5);
        assert!(kept.contains(&DVec3::new(1.0, 1.0, 0.0)));
        assert_eq!(s.scene.face_polygon(0).area(), 2.0);
        assert_eq!(s.scene.given_triangles(0).map(<[_]>::len), Some(3));
    }

    /// A box without a bottom (the Cornell box's blocks): a cut with the open bottom wholly on
    /// one side closes into a loop and is capped; one through the bottom is cut, not capped; a
    /// plane through the bottom's own edges cuts nothing.
    #[test]
    fn an_open_box_is_capped_where_its_cut_closes() {
        let open = cubes_without(&[Vec3::ZERO], Some(2));
        assert!(!open.traits().closed_objects[0]);
        let cap = |p: SectionPlane| {
            let s = open.sectioned(&p, &default_cap_material()).unwrap();
            let areas: Vec<f64> = s
                .caps
                .iter()
                .map(|c| newell_normal(&c.points).length() / 2.0)
                .collect();
            let removed: Vec<bool> = s.caps.iter().map(|c| c.closes_removed).collect();
            (
                areas,
                s.report.uncapped_objects,
                s.report.open_capped,
                removed,
            )
        };
        // The open bottom kept: the removed top closes with the cap.
        assert_eq!(
            cap(plane([0.0, 1.0, 0.0], -1.0)),
            (vec![4.0], 0, 1, vec![true])
        );
        // The open bottom removed: the kept top closes with the cap.
        assert_eq!(
            cap(plane([0.0, -1.0, 0.0], 1.0)),
            (vec![4.0], 0, 1, vec![false])
        );
        assert_eq!(cap(plane([1.0, 0.0, 0.0], -1.0)), (vec![], 1, 0, vec![]));
        assert_eq!(cap(plane([0.0, -1.0, 0.0], 0.0)), (vec![], 0, 0, vec![]));
    }

    #[test]
    fn bad_planes_are_clear_errors() {
        for (text, want) in [
            ("1,2,3", "four comma-separated numbers"),
            ("a,b,c,d", "four comma-separated numbers"),
            ("1,0,0,0,5", "four comma-separated numbers"),
            ("", "four comma-separated numbers"),
            ("0,0,0,1", "must not be zero"),
            ("1,0,0,inf", "must be finite"),
            ("NaN,0,0,1", "must be finite"),
        ] {
            let e = SectionPlane::parse(text).unwrap_err().to_string();
            assert!(e.contains(want), "{text}: {e}");
        }
        let p: SectionPlane = " 1, 0 ,0, -2.5".parse().unwrap();
        assert_eq!((p.normal(), p.offset()), (DVec3::X, -2.5));
    }
}
