//! A closed-form oracle for the visible set of a boolean operation of two convex polyhedra,
//! sharing no code with the methods it checks (`obuffer-csg`, `raycast-csg`).
//!
//! Per pixel centre, the ray of CONVENTIONS.md is made here from the camera's parameters
//! (eye, target, up, projection), not by the view. Each operand is a closed convex mesh
//! whose faces give outward half-spaces; the ray's interval inside it is found by clipping
//! the ray against every face plane (Cyrus & Beck, "Generalized two- and three-dimensional
//! clipping", Computers & Graphics 3, 1978; the slab form of Kay & Kajiya 1986): the
//! entering parameter is the largest over the planes the ray enters, the exiting one the
//! smallest over the planes it leaves, and the face of the plane that set each is the face
//! seen there. The two operands' interval lists are combined by the operation as in Roth,
//! "Ray casting for modeling solids" (Computer Graphics and Image Processing 18, 1982):
//! union merges overlapping intervals, intersection keeps the overlaps, difference cuts
//! each interval of the first by those of the second (a cut's boundary is the second
//! operand's surface: the inner wall of a bore). The visible face is the start of the
//! first resulting interval at a depth in `[near, far]`, or the nearest face of the other
//! objects (planar polygons, hit by their own plane and crossing-number test), whichever is
//! nearer.
//!
//! Nothing here uses the view, its triangles or BVH, the rasterizers, `CsgOp::apply` or
//! the facing of triangles: the planes come from the scene's faces themselves (Newell's
//! normal, oriented away from the operand's centroid, so the winding is not trusted
//! either), so each plane carries its face id. An operand that is not closed or not convex
//! (a vertex beyond a face plane by more than a millionth of its size), a face that is not
//! planar, or a scene without a boolean operation is refused with an [`OracleError`]. The
//! answer is exact up to f64 rounding and to the f32 positions' own non-planarity, both far
//! inside the tie band of CONVENTIONS.md, so a comparison with it allows ties only.
//!
//! ```
//! let shot = realism_testkit::scenes::csg_bore(64, 48);
//! let oracle = realism_testkit::csg_oracle::visible_set(&shot).unwrap();
//! assert!(oracle.covered() > 0);
//! ```

use std::collections::HashMap;
use std::fmt;

use glam::DVec3;
use raster_core::{BACKGROUND, Buffer, Camera, CsgOp, Projection, Scene, Shot, VisibleSet};

/// Why the oracle refuses a scene.
#[derive(Debug, Clone, PartialEq)]
pub enum OracleError {
    /// The scene has no boolean operation.
    NoCsg,
    /// An operand names an object the scene does not have, or both operands are one object.
    BadOperands {
        /// First operand.
        a: u32,
        /// Second operand.
        b: u32,
    },
    /// An operand has no faces, or its faces enclose no volume.
    NotSolid {
        /// The object.
        object: u32,
    },
    /// An operand's faces do not close it: an edge is not shared by exactly two faces.
    NotClosed {
        /// The object.
        object: u32,
        /// The number of faces on the first such edge.
        faces_on_edge: u32,
    },
    /// A vertex of an operand lies outside the plane of one of its faces.
    NotConvex {
        /// The object.
        object: u32,
        /// The face whose plane the vertex is outside.
        face: u32,
        /// How far outside, world units.
        distance: f64,
        /// The tolerance it exceeds.
        tolerance: f64,
    },
    /// A face's vertices do not lie in one plane.
    NonPlanar {
        /// The face.
        face: u32,
    },
    /// The image size is zero.
    EmptyImage,
}

impl fmt::Display for OracleError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::NoCsg => write!(f, "csg oracle: the scene has no boolean operation"),
            Self::BadOperands { a, b } => {
                write!(
                    f,
                    "csg oracle: operands {a} and {b} are not two objects of the scene"
                )
            }
            Self::NotSolid { object } => {
                write!(f, "csg oracle: object {object} encloses no volume")
            }
            Self::NotClosed {
                object,
                faces_on_edge,
            } => write!(
                f,
                "csg oracle: object {object} is not closed (an edge with {faces_on_edge} faces)"
            ),
            Self::NotConvex {
                object,
                face,
                distance,
                tolerance,
            } => write!(
                f,
                "csg oracle: object {object} is not convex (a vertex {distance:e} outside the plane of face {face}, tolerance {tolerance:e})"
            ),
            Self::NonPlanar { face } => write!(f, "csg oracle: face {face} is not planar"),
            Self::EmptyImage => write!(f, "csg oracle: the image has no pixels"),
        }
    }
}

impl std::error::Error for OracleError {}

/// Relative tolerance of the convexity and planarity checks (of an object's or a face's
/// size): f32 positions of a rotated box are coplanar to about 1e-7 of it.
const RELATIVE_TOLERANCE: f64 = 1e-6;

/// A face's plane: points `x` with `normal . (x - anchor) <= 0` are inside (unit normal).
#[derive(Debug, Clone, Copy)]
struct FacePlane {
    normal: DVec3,
    anchor: DVec3,
    face: u32,
}

impl FacePlane {
    /// Signed distance of `p` (positive outside).
    fn distance(&self, p: DVec3) -> f64 {
        self.normal.dot(p - self.anchor)
    }
}

/// The vertices of face `id` in f64.
fn face_points(scene: &Scene, id: u32) -> Vec<DVec3> {
    let pos = scene.positions();
    scene
        .face_vertices(id)
        .iter()
        .map(|&i| pos[i as usize].as_dvec3())
        .collect()
}

/// Newell's normal of a polygon (unnormalised; zero for a degenerate one) and the mean of
/// its vertices.
fn newell(points: &[DVec3]) -> (DVec3, DVec3) {
    let n = points.len();
    let mean = points.iter().copied().sum::<DVec3>() / n as f64;
    let mut normal = DVec3::ZERO;
    for i in 0..n {
        let (p, q) = (points[i] - mean, points[(i + 1) % n] - mean);
        normal += p.cross(q);
    }
    (normal, mean)
}

/// A closed convex operand: its outward face planes and a bounding sphere.
#[derive(Debug, Clone)]
struct Convex {
    planes: Vec<FacePlane>,
    centre: DVec3,
    radius: f64,
}

/// The stretch of a ray inside a solid, `[t0, t1]`, with the faces that bound it
/// (BACKGROUND where unbounded).
#[derive(Debug, Clone, Copy, PartialEq)]
struct Span {
    t0: f64,
    f0: u32,
    t1: f64,
    f1: u32,
}

impl Convex {
    /// The operand of object `object`, checked closed and convex.
    fn new(scene: &Scene, object: u32) -> Result<Self, OracleError> {
        let obj = &scene.objects()[object as usize];
        let faces = obj.first_face..obj.first_face + obj.face_count;
        if faces.is_empty() {
            return Err(OracleError::NotSolid { object });
        }
        // Closed: every edge (on welded positions) is shared by exactly two faces.
        let mut edges: HashMap<(u32, u32), u32> = HashMap::new();
        let mut vertices: Vec<u32> = Vec::new();
        for id in faces.clone() {
            let v = scene.face_vertices(id);
            for i in 0..v.len() {
                let (p, q) = (v[i], v[(i + 1) % v.len()]);
                *edges.entry((p.min(q), p.max(q))).or_default() += 1;
            }
            vertices.extend_from_slice(v);
        }
        if let Some(&n) = edges.values().find(|&&n| n != 2) {
            return Err(OracleError::NotClosed {
                object,
                faces_on_edge: n,
            });
        }
        vertices.sort_unstable();
        vertices.dedup();
        let points: Vec<DVec3> = vertices
            .iter()
            .map(|&i| scene.positions()[i as usize].as_dvec3())
            .collect();
        let centre = points.iter().copied().sum::<DVec3>() / points.len() as f64;
        let radius = points
            .iter()
            .map(|p| (*p - centre).length())
            .fold(0.0, f64::max);
        let tolerance = RELATIVE_TOLERANCE * radius;
        if !(radius > 0.0 && radius.is_finite()) {
            return Err(OracleError::NotSolid { object });
        }
        // One outward plane per face that has an area; the centroid must be inside each.
        let mut planes = Vec::with_capacity(faces.len());
        for id in faces {
            let (n, anchor) = newell(&face_points(scene, id));
            let Some(normal) = n.try_normalize() else {
                continue;
            };
            let mut plane = FacePlane {
                normal,
                anchor,
                face: id,
            };
            let c = plane.distance(centre);
            if c.abs() <= tolerance {
                return Err(OracleError::NotSolid { object });
            }
            if c > 0.0 {
                plane.normal = -plane.normal;
            }
            for &p in &points {
                let d = plane.distance(p);
                if d > tolerance {
                    return Err(OracleError::NotConvex {
                        object,
                        face: id,
                        distance: d,
                        tolerance,
                    });
                }
            }
            if face_points(scene, id)
                .iter()
                .any(|&p| plane.distance(p).abs() > tolerance)
            {
                return Err(OracleError::NonPlanar { face: id });
            }
            planes.push(plane);
        }
        if planes.len() < 4 {
            return Err(OracleError::NotSolid { object });
        }
        Ok(Self {
            planes,
            centre,
            radius: radius * (1.0 + 1e-9) + tolerance,
        })
    }

    /// The ray's span inside the operand (Cyrus–Beck), or None where it misses.
    fn clip(&self, o: DVec3, d: DVec3) -> Option<Span> {
        // The bounding sphere first: a ray that misses it misses the operand.
        let oc = o - self.centre;
        let dd = d.length_squared();
        let along = oc.dot(d) / dd;
        if (oc - d * along).length_squared() > self.radius * self.radius {
            return None;
        }
        let mut s = Span {
            t0: f64::NEG_INFINITY,
            f0: BACKGROUND,
            t1: f64::INFINITY,
            f1: BACKGROUND,
        };
        for p in &self.planes {
            // Inside where distance(o) + t (n . d) <= 0.
            let dist = p.distance(o);
            let rate = p.normal.dot(d);
            if rate < 0.0 {
                let t = -dist / rate;
                if t > s.t0 {
                    s.t0 = t;
                    s.f0 = p.face;
                }
            } else if rate > 0.0 {
                let t = -dist / rate;
                if t < s.t1 {
                    s.t1 = t;
                    s.f1 = p.face;
                }
            } else if dist > 0.0 {
                return None;
            }
            if s.t0 >= s.t1 {
                return None;
            }
        }
        Some(s)
    }
}

/// Union of two sorted lists of disjoint spans (Roth): all spans by start, overlapping or
/// touching ones merged.
fn union(a: &[Span], b: &[Span]) -> Vec<Span> {
    let mut all: Vec<Span> = a.iter().chain(b).copied().collect();
    all.sort_by(|p, q| p.t0.total_cmp(&q.t0));
    let mut out: Vec<Span> = Vec::with_capacity(all.len());
    for s in all {
        match out.last_mut() {
            Some(last) if s.t0 <= last.t1 => {
                if s.t1 > last.t1 {
                    last.t1 = s.t1;
                    last.f1 = s.f1;
                }
            }
            _ => out.push(s),
        }
    }
    out
}

/// Intersection of two sorted lists of disjoint spans (Roth): every non-empty overlap,
/// bounded by the later start and the earlier end.
fn intersection(a: &[Span], b: &[Span]) -> Vec<Span> {
    let mut out = Vec::new();
    let (mut i, mut j) = (0, 0);
    while i < a.len() && j < b.len() {
        let (p, q) = (a[i], b[j]);
        let (t0, f0) = if p.t0 >= q.t0 {
            (p.t0, p.f0)
        } else {
            (q.t0, q.f0)
        };
        let (t1, f1) = if p.t1 <= q.t1 {
            (p.t1, p.f1)
        } else {
            (q.t1, q.f1)
        };
        if t0 < t1 {
            out.push(Span { t0, f0, t1, f1 });
        }
        if p.t1 <= q.t1 {
            i += 1;
        } else {
            j += 1;
        }
    }
    out
}

/// Difference of two sorted lists of disjoint spans (Roth): each span of `a` with every
/// span of `b` cut out of it; a cut begins where `b` ends (on `b`'s exit face) and ends
/// where `b` begins (on `b`'s entry face).
fn difference(a: &[Span], b: &[Span]) -> Vec<Span> {
    let mut out = Vec::new();
    for p in a {
        let (mut t, mut f) = (p.t0, p.f0);
        for q in b.iter().filter(|q| q.t1 > p.t0 && q.t0 < p.t1) {
            if q.t0 > t {
                out.push(Span {
                    t0: t,
                    f0: f,
                    t1: q.t0,
                    f1: q.f0,
                });
            }
            if q.t1 > t {
                t = q.t1;
                f = q.f1;
            }
        }
        if t < p.t1 {
            out.push(Span {
                t0: t,
                f0: f,
                t1: p.t1,
                f1: p.f1,
            });
        }
    }
    out
}

/// A planar polygon of the objects outside the operation.
#[derive(Debug, Clone)]
struct Flat {
    plane: FacePlane,
    /// Its vertices projected to the two axes other than the normal's largest.
    points: Vec<[f64; 2]>,
    drop_axis: usize,
}

impl Flat {
    /// The ray parameter where the ray crosses the polygon, or None.
    fn hit(&self, o: DVec3, d: DVec3) -> Option<f64> {
        let rate = self.plane.normal.dot(d);
        if rate == 0.0 {
            return None;
        }
        let t = -self.plane.distance(o) / rate;
        let p = o + d * t;
        let (u, v) = match self.drop_axis {
            0 => (p.y, p.z),
            1 => (p.z, p.x),
            _ => (p.x, p.y),
        };
        // Crossing number: a horizontal ray from (u, v) towards +u.
        let mut inside = false;
        let n = self.points.len();
        for i in 0..n {
            let (a, b) = (self.points[i], self.points[(i + 1) % n]);
            if (a[1] > v) != (b[1] > v) {
                let x = a[0] + (v - a[1]) / (b[1] - a[1]) * (b[0] - a[0]);
                if x > u {
                    inside = !inside;
                }
            }
        }
        inside.then_some(t)
    }
}

/// The faces of the objects outside the boolean operation, as planar polygons.
fn flats(scene: &Scene, operands: [u32; 2]) -> Result<Vec<Flat>, OracleError> {
    let mut out = Vec::new();
    for (id, face) in scene.faces().iter().enumerate() {
        if operands.contains(&face.object) {
            continue;
        }
        let id = id as u32;
        let points = face_points(scene, id);
        let (n, anchor) = newell(&points);
        let Some(normal) = n.try_normalize() else {
            // No area: it covers no pixel centre.
            continue;
        };
        let plane = FacePlane {
            normal,
            anchor,
            face: id,
        };
        let size = points
            .iter()
            .map(|p| (*p - anchor).length())
            .fold(0.0, f64::max);
        if points
            .iter()
            .any(|&p| plane.distance(p).abs() > RELATIVE_TOLERANCE * size)
        {
            return Err(OracleError::NonPlanar { face: id });
        }
        let a = normal.abs();
        let drop_axis = if a.x >= a.y && a.x >= a.z {
            0
        } else if a.y >= a.z {
            1
        } else {
            2
        };
        let points = points
            .iter()
            .map(|p| match drop_axis {
                0 => [p.y, p.z],
                1 => [p.z, p.x],
                _ => [p.x, p.y],
            })
            .collect();
        out.push(Flat {
            plane,
            points,
            drop_axis,
        });
    }
    Ok(out)
}

/// The ray of CONVENTIONS.md through the centre of pixel `(x, y)`, from the camera's
/// parameters alone: a gluLookAt frame (`f` towards the target, `s = f x up`, `u = s x f`),
/// NDC `x_ndc = 2 (x + 0.5) / width - 1`, `y_ndc = 1 - 2 (y + 0.5) / height`; the direction's
/// component along `f` is 1, so the ray parameter is the view depth.
#[derive(Debug, Clone, Copy)]
struct PixelRays {
    eye: DVec3,
    f: DVec3,
    s: DVec3,
    u: DVec3,
    half_w: f64,
    half_h: f64,
    perspective: bool,
    width: f64,
    height: f64,
}

impl PixelRays {
    fn new(camera: &Camera, width: u32, height: u32) -> Self {
        let eye = camera.eye();
        let f = (camera.target() - eye).normalize();
        let s = f.cross(camera.up().normalize()).normalize();
        let u = s.cross(f);
        let aspect = f64::from(width) / f64::from(height);
        let (half_h, perspective) = match camera.projection() {
            Projection::Perspective { fovy_deg } => ((fovy_deg.to_radians() / 2.0).tan(), true),
            Projection::Orthographic { height } => (height / 2.0, false),
        };
        Self {
            eye,
            f,
            s,
            u,
            half_w: half_h * aspect,
            half_h,
            perspective,
            width: f64::from(width),
            height: f64::from(height),
        }
    }

    fn ray(&self, x: u32, y: u32) -> (DVec3, DVec3) {
        let xn = 2.0 * (f64::from(x) + 0.5) / self.width - 1.0;
        let yn = 1.0 - 2.0 * (f64::from(y) + 0.5) / self.height;
        let side = self.s * (xn * self.half_w) + self.u * (yn * self.half_h);
        if self.perspective {
            (self.eye, self.f + side)
        } else {
            (self.eye + side, self.f)
        }
    }
}

/// The oracle of one scene: its two operands, the operation and the other faces.
#[derive(Debug, Clone)]
pub struct CsgOracle {
    op: CsgOp,
    a: Convex,
    b: Convex,
    flats: Vec<Flat>,
}

impl CsgOracle {
    /// The oracle of `scene`'s boolean operation.
    ///
    /// # Errors
    /// [`OracleError`]: no boolean operation, operands that are not two objects of the scene,
    /// an operand that is not a closed convex solid, or a face that is not planar.
    pub fn new(scene: &Scene) -> Result<Self, OracleError> {
        let csg = scene.csg().ok_or(OracleError::NoCsg)?;
        let n = scene.objects().len() as u32;
        if csg.a == csg.b || csg.a >= n || csg.b >= n {
            return Err(OracleError::BadOperands { a: csg.a, b: csg.b });
        }
        Ok(Self {
            op: csg.op,
            a: Convex::new(scene, csg.a)?,
            b: Convex::new(scene, csg.b)?,
            flats: flats(scene, [csg.a, csg.b])?,
        })
    }

    /// The visible face along the ray `o + t d` for `t` in `[near, far]`, and its `t`.
    fn first(&self, o: DVec3, d: DVec3, near: f64, far: f64) -> Option<(u32, f64)> {
        let a: Vec<Span> = self.a.clip(o, d).into_iter().collect();
        let b: Vec<Span> = self.b.clip(o, d).into_iter().collect();
        let spans = match self.op {
            CsgOp::Union => union(&a, &b),
            CsgOp::Intersection => intersection(&a, &b),
            CsgOp::Difference => difference(&a, &b),
        };
        // A span that begins before the near plane is entered before it: its surface there
        // is clipped away, and the next span's start is the next surface.
        let solid = spans
            .iter()
            .find(|s| s.t0 >= near && s.t0 <= far && s.f0 != BACKGROUND)
            .map(|s| (s.f0, s.t0));
        let other = self
            .flats
            .iter()
            .filter_map(|f| f.hit(o, d).map(|t| (f.plane.face, t)))
            .filter(|&(_, t)| t >= near && t <= far)
            .min_by(|p, q| p.1.total_cmp(&q.1));
        match (solid, other) {
            (Some(s), Some(f)) => Some(if f.1 < s.1 { f } else { s }),
            (s, f) => s.or(f),
        }
    }

    /// The visible set of the operation through `camera` at `width` x `height`: face id and
    /// view depth per pixel centre.
    ///
    /// # Errors
    /// [`OracleError::EmptyImage`] for a zero size.
    pub fn visible_set(
        &self,
        camera: &Camera,
        width: u32,
        height: u32,
    ) -> Result<VisibleSet, OracleError> {
        if width == 0 || height == 0 {
            return Err(OracleError::EmptyImage);
        }
        let rays = PixelRays::new(camera, width, height);
        let (near, far) = (camera.near(), camera.far());
        let n = width as usize * height as usize;
        let (mut ids, mut depth) = (Vec::with_capacity(n), Vec::with_capacity(n));
        for y in 0..height {
            for x in 0..width {
                let (o, d) = rays.ray(x, y);
                let hit = self.first(o, d, near, far);
                ids.push(hit.map_or(BACKGROUND, |h| h.0));
                depth.push(hit.map_or(f32::INFINITY, |h| h.1 as f32));
            }
        }
        let ids = Buffer::from_vec(width, height, ids).ok_or(OracleError::EmptyImage)?;
        let depth = Buffer::from_vec(width, height, depth).ok_or(OracleError::EmptyImage)?;
        VisibleSet::from_parts(ids, depth).ok_or(OracleError::EmptyImage)
    }
}

/// The oracle's visible set of `shot` ([`CsgOracle::new`], [`CsgOracle::visible_set`]).
///
/// # Errors
/// [`OracleError`] where the scene is outside the oracle's domain.
pub fn visible_set(shot: &Shot) -> Result<VisibleSet, OracleError> {
    CsgOracle::new(&shot.scene)?.visible_set(&shot.camera, shot.width, shot.height)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn span(t0: f64, t1: f64, f: u32) -> Span {
        Span {
            t0,
            f0: f,
            t1,
            f1: f + 100,
        }
    }

    /// The three operations on interval lists, case by case: overlapping, nested,
    /// disjoint, a cut through the middle (the bore), a cut at either end.
    #[test]
    fn interval_operations() {
        let a = [span(1.0, 4.0, 0)];
        let mid = [span(2.0, 3.0, 1)];
        let over = [span(3.0, 5.0, 2)];
        let far = [span(6.0, 7.0, 3)];
        let before = [span(0.0, 2.0, 4)];
        let cases: [(CsgOp, &[Span], Vec<Span>); 8] = [
            (
                CsgOp::Union,
                &over,
                vec![Span {
                    t0: 1.0,
                    f0: 0,
                    t1: 5.0,
                    f1: 102,
                }],
            ),
            (CsgOp::Union, &far, vec![a[0], far[0]]),
            (CsgOp::Union, &mid, vec![a[0]]),
            (
                CsgOp::Intersection,
                &over,
                vec![Span {
                    t0: 3.0,
                    f0: 2,
                    t1: 4.0,
                    f1: 100,
                }],
            ),
            (CsgOp::Intersection, &far, vec![]),
            (
                CsgOp::Difference,
                &mid,
                vec![
                    Span {
                        t0: 1.0,
                        f0: 0,
                        t1: 2.0,
                        f1: 1,
                    },
                    Span {
                        t0: 3.0,
                        f0: 101,
                        t1: 4.0,
                        f1: 100,
                    },
                ],
            ),
            (
                CsgOp::Difference,
                &before,
                vec![Span {
                    t0: 2.0,
                    f0: 104,
                    t1: 4.0,
                    f1: 100,
                }],
            ),
            (CsgOp::Difference, &[span(0.0, 5.0, 5)], vec![]),
        ];
        for (op, b, want) in cases {
            let got = match op {
                CsgOp::Union => union(&a, b),
                CsgOp::Intersection => intersection(&a, b),
                CsgOp::Difference => difference(&a, b),
            };
            assert_eq!(got, want, "{op:?} {b:?}");
        }
    }

    /// A unit cube: a ray along +z through its middle enters at z = -1 on the -z face and
    /// leaves at z = 1 on the +z face; a ray beside it misses.
    #[test]
    fn a_ray_through_a_cube_enters_and_leaves_on_the_right_faces() {
        let mut b = raster_core::SceneBuilder::new();
        b.object("cube");
        crate::meshes::add_box(&mut b, glam::Vec3::splat(-1.0), glam::Vec3::ONE, 0);
        let scene = b.build().unwrap();
        let c = Convex::new(&scene, 0).unwrap();
        let s = c
            .clip(DVec3::new(0.1, 0.2, -5.0), DVec3::new(0.0, 0.0, 1.0))
            .unwrap();
        // add_box's faces: -z, +z, -y, +y, -x, +x.
        assert_eq!((s.t0, s.f0, s.t1, s.f1), (4.0, 0, 6.0, 1));
        assert!(c.clip(DVec3::new(1.5, 0.0, -5.0), DVec3::Z).is_none());
        let oblique = c.clip(DVec3::new(-5.0, 0.0, 0.5), DVec3::new(1.0, 0.0, 0.0));
        assert_eq!(oblique.map(|s| (s.f0, s.f1)), Some((4, 5)));
    }

    /// Refusals: a scene without an operation, an open operand, a non-convex operand.
    #[test]
    fn operands_outside_the_domain_are_errors() {
        let shot = crate::scenes::cornell_box(8, 8);
        assert_eq!(CsgOracle::new(&shot.scene).unwrap_err(), OracleError::NoCsg);

        // An open box: five sides.
        let mut b = raster_core::SceneBuilder::new();
        b.object("open");
        let c: Vec<u32> = (0..8)
            .map(|i| {
                b.position(glam::Vec3::new(
                    (i & 1) as f32,
                    ((i >> 1) & 1) as f32,
                    ((i >> 2) & 1) as f32,
                ))
            })
            .collect();
        for q in [
            [0, 2, 3, 1],
            [4, 5, 7, 6],
            [0, 1, 5, 4],
            [2, 6, 7, 3],
            [0, 4, 6, 2],
        ] {
            b.face(&q.map(|i| c[i]), 0);
        }
        b.object("cube");
        crate::meshes::add_box(&mut b, glam::Vec3::splat(2.0), glam::Vec3::splat(3.0), 0);
        b.csg(raster_core::Csg {
            op: CsgOp::Union,
            a: 0,
            b: 1,
        });
        let open = b.build().unwrap();
        assert!(matches!(
            CsgOracle::new(&open).unwrap_err(),
            OracleError::NotClosed { object: 0, .. }
        ));

        // A non-convex operand: a cube with one corner pushed in.
        let mut b = raster_core::SceneBuilder::new();
        b.object("dented");
        crate::meshes::add_grid_cube(&mut b, 2, 0, |p| {
            if p == glam::Vec3::new(0.0, 0.0, 1.0) {
                p * 0.5
            } else {
                p
            }
        });
        b.object("cube");
        crate::meshes::add_box(&mut b, glam::Vec3::splat(2.0), glam::Vec3::splat(3.0), 0);
        b.csg(raster_core::Csg {
            op: CsgOp::Difference,
            a: 0,
            b: 1,
        });
        let dented = b.build().unwrap();
        let e = CsgOracle::new(&dented).unwrap_err();
        assert!(matches!(e, OracleError::NotConvex { object: 0, .. }), "{e}");
        assert!(e.to_string().starts_with("csg oracle: "), "{e}");
    }
}
