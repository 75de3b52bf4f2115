//! The visible set (face id and depth per pixel centre) and its comparison with tie
//! classification exactly as CONVENTIONS.md defines ties.
//!
//! A differing pixel is a tie when (edge) its centre lies within [`EDGE_TOLERANCE_PX`] of a
//! projected boundary edge of either face involved (polygon edges after clipping to
//! `[near, far]`, the clip edges included, triangulation diagonals excluded); (depth) both
//! faces cover the centre and their depths `d1, d2` along the centre ray differ by less than
//! [`DEPTH_TOLERANCE`]` * max(d1, d2)` ([`depth_tie`]); or (clip) one side is BACKGROUND and
//! the other face's depth `d` there is within [`DEPTH_TOLERANCE`] of the near or the far
//! plane's depth, relatively (`|d - near| < 1e-5 near`, [`clip_tie`]). Tolerances are
//! relative to the depths involved, never to `far - near`, so a distant or infinite far
//! plane widens no band; a distance or depth that is not finite (overflow, NaN) never makes
//! a tie. Everything else is a mismatch. This is the rule of CONVENTIONS.md and of
//! ../shared/peers/compare_ids.py (its default since 2026-12-15), computed independently of
//! any method: from the scene's faces, in f64.

use glam::DVec2;

use crate::geom::clip::ClipScratch;
use crate::raster::framebuffer::{Buffer, Framebuffer};
use crate::ray::WatertightRay;
use crate::scene::mesh::BACKGROUND;
use crate::view::space::View;

/// Pixels within this distance of a projected edge are ties.
pub const EDGE_TOLERANCE_PX: f64 = 1e-3;
/// Depths closer than this fraction of the larger of them are ties.
pub const DEPTH_TOLERANCE: f64 = 1e-5;

/// The edge tie: a centre `distance` pixels from a projected edge (finite only).
#[must_use]
#[inline]
pub fn edge_tie(distance: f64) -> bool {
    distance.is_finite() && distance <= EDGE_TOLERANCE_PX
}

/// The depth tie: two faces at depths `d1`, `d2` along one centre ray, both finite, closer
/// than [`DEPTH_TOLERANCE`] times the larger magnitude.
#[must_use]
#[inline]
pub fn depth_tie(d1: f64, d2: f64) -> bool {
    d1.is_finite() && d2.is_finite() && (d1 - d2).abs() < DEPTH_TOLERANCE * d1.abs().max(d2.abs())
}

/// The clip tie: a face at depth `d` (finite) against BACKGROUND, within [`DEPTH_TOLERANCE`]
/// of the near or far plane relative to that plane's depth (an infinite far plane makes no
/// tie).
#[must_use]
#[inline]
pub fn clip_tie(d: f64, near: f64, far: f64) -> bool {
    d.is_finite()
        && ((d - near).abs() < DEPTH_TOLERANCE * near
            || (far.is_finite() && (d - far).abs() < DEPTH_TOLERANCE * far))
}

/// Face id and view depth per pixel centre; optionally, for shading, the scene triangle
/// seen there and its perspective-correct barycentrics.
#[derive(Debug, Clone, PartialEq)]
pub struct VisibleSet {
    ids: Buffer<u32>,
    depth: Buffer<f32>,
    triangles: Option<Buffer<u32>>,
    barycentrics: Option<Buffer<[f32; 2]>>,
}

/// Triangle index of "no triangle" in [`VisibleSet::triangles`].
pub const NO_TRIANGLE: u32 = u32::MAX;

/// Why two visible sets may differ at a pixel.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TieKind {
    /// The centre is within the tolerance of a projected edge.
    Edge,
    /// The two faces are at nearly the same depth.
    Depth,
    /// One side is background and the face is at the near or far plane.
    Clip,
}

/// The result of [`VisibleSet::compare`].
#[derive(Debug, Clone, PartialEq)]
pub struct Comparison {
    /// Pixels with the same id.
    pub equal: u64,
    /// Differing pixels that are edge ties.
    pub ties_edge: u64,
    /// Differing pixels that are depth ties (and not edge ties).
    pub ties_depth: u64,
    /// Differing pixels that are clip ties (and neither of the above).
    pub ties_clip: u64,
    /// Differing pixels that are not ties.
    pub mismatches: u64,
    /// Where the mismatches are, row-major order.
    pub mismatch_positions: Vec<(u32, u32)>,
    classes: Buffer<u8>,
}

impl Comparison {
    /// All ties.
    #[must_use]
    pub fn ties(&self) -> u64 {
        self.ties_edge + self.ties_depth + self.ties_clip
    }
    /// A diff image over the ids of `a`: equal pixels in grey shades by face, ties yellow,
    /// mismatches red (as compare_ids.py paints them).
    #[must_use]
    pub fn diff_image(&self, a: &VisibleSet) -> Buffer<[u8; 3]> {
        let w = a.width();
        Buffer::par_from_fn(w, a.height(), |x, y| match self.classes.get(x, y) {
            1 => [255, 220, 0],
            2 => [255, 0, 0],
            _ => {
                let id = a.ids.get(x, y);
                if id == BACKGROUND {
                    [16, 16, 16]
                } else {
                    let g = 64 + ((id.wrapping_mul(2_654_435_761) >> 24) % 96) as u8;
                    [g, g, g]
                }
            }
        })
    }
}

impl VisibleSet {
    /// All background.
    #[must_use]
    pub fn new(width: u32, height: u32) -> Self {
        Self {
            ids: Buffer::new(width, height, BACKGROUND),
            depth: Buffer::new(width, height, f32::INFINITY),
            triangles: None,
            barycentrics: None,
        }
    }
    /// From an id buffer and a depth buffer of the same size.
    #[must_use]
    pub fn from_parts(ids: Buffer<u32>, depth: Buffer<f32>) -> Option<Self> {
        (ids.width() == depth.width() && ids.height() == depth.height()).then_some(Self {
            ids,
            depth,
            triangles: None,
            barycentrics: None,
        })
    }
    /// The same set, carrying the scene triangle seen at each pixel ([`NO_TRIANGLE`] where
    /// BACKGROUND), as a method that knows it provides it; None when the size differs.
    #[must_use]
    pub fn with_triangles(mut self, triangles: Buffer<u32>) -> Option<Self> {
        if (triangles.width(), triangles.height()) != (self.width(), self.height()) {
            return None;
        }
        self.triangles = Some(triangles);
        self.barycentrics = None;
        Some(self)
    }
    /// The scene triangle seen at each pixel, when the method provided it or
    /// [`VisibleSet::attach_surface`] computed it.
    #[must_use]
    pub fn triangles(&self) -> Option<&Buffer<u32>> {
        self.triangles.as_ref()
    }
    /// Perspective-correct barycentric weights `(b1, b2)` of vertices 1 and 2 of the
    /// triangle at each pixel centre (`b0 = 1 - b1 - b2`), after
    /// [`VisibleSet::attach_surface`].
    #[must_use]
    pub fn barycentrics(&self) -> Option<&Buffer<[f32; 2]>> {
        self.barycentrics.as_ref()
    }
    /// The triangle and barycentrics `[b0, b1, b2]` at pixel `(x, y)`, when attached and
    /// not BACKGROUND.
    #[must_use]
    pub fn surface_at(&self, x: u32, y: u32) -> Option<(u32, [f32; 3])> {
        let t = self.triangles.as_ref()?.get(x, y);
        let [b1, b2] = self.barycentrics.as_ref()?.get(x, y);
        (t != NO_TRIANGLE).then_some((t, [1.0 - b1 - b2, b1, b2]))
    }

    /// Attaches what shading needs at every pixel: the scene triangle of the pixel's face
    /// that the centre ray meets (kept where the method provided it; otherwise found among
    /// the face's triangles by the watertight ray test, nearest first, the closest by
    /// barycentric distance where the ray passes between them at an edge tie) and its
    /// perspective-correct barycentrics at the pixel centre ([`View::fragment`]). O(pixels x
    /// triangles per face), in parallel.
    ///
    /// # Panics
    /// When `view` is not a view of the same size as this visible set.
    pub fn attach_surface(&mut self, view: &View<'_>) {
        assert_eq!(
            (self.width(), self.height()),
            (view.width(), view.height()),
            "view size mismatch"
        );
        self.attach_surface_rows(view, 0);
    }

    /// This set where it has its triangles, else a copy with them attached
    /// ([`VisibleSet::attach_surface`]): what a pass that reads triangles and barycentrics
    /// takes.
    ///
    /// # Panics
    /// When `view` is not a view of the same size as this visible set.
    #[must_use]
    pub fn with_surface(&self, view: &View<'_>) -> std::borrow::Cow<'_, VisibleSet> {
        if self.triangles().is_some() {
            std::borrow::Cow::Borrowed(self)
        } else {
            let mut v = self.clone();
            v.attach_surface(view);
            std::borrow::Cow::Owned(v)
        }
    }

    /// [`VisibleSet::attach_surface`] for a band of `view`: this set's row 0 is the view's
    /// row `y0` (the bands of a streaming method such as the scanline z-buffer).
    ///
    /// # Panics
    /// When the band does not lie in `view` (another width, or rows below its last).
    pub fn attach_surface_rows(&mut self, view: &View<'_>, y0: u32) {
        let (w, h) = (self.width(), self.height());
        assert!(
            w == view.width() && u64::from(y0) + u64::from(h) <= u64::from(view.height()),
            "band outside the view"
        );
        if self.triangles.is_none() {
            let ids = &self.ids;
            self.triangles = Some(Buffer::par_from_fn(w, h, |x, y| {
                let f = ids.get(x, y);
                if f == BACKGROUND {
                    NO_TRIANGLE
                } else {
                    triangle_under(view, f, x, y0 + y)
                }
            }));
        }
        let tris = self.triangles.as_ref().expect("set above");
        self.barycentrics = Some(Buffer::par_from_fn(w, h, |x, y| {
            let t = tris.get(x, y);
            if t == NO_TRIANGLE {
                return [0.0; 2];
            }
            let p = (f64::from(x) + 0.5, f64::from(y0 + y) + 0.5);
            view.fragment(t, p.0, p.1)
                .map_or([0.0; 2], |f| [f.bary[1] as f32, f.bary[2] as f32])
        }));
    }
    /// Width.
    #[must_use]
    pub fn width(&self) -> u32 {
        self.ids.width()
    }
    /// Height.
    #[must_use]
    pub fn height(&self) -> u32 {
        self.ids.height()
    }
    /// Face ids (BACKGROUND where nothing is hit).
    #[must_use]
    pub fn ids(&self) -> &Buffer<u32> {
        &self.ids
    }
    /// View depths (+inf where BACKGROUND).
    #[must_use]
    pub fn depth(&self) -> &Buffer<f32> {
        &self.depth
    }
    /// Number of pixels showing a face.
    #[must_use]
    pub fn covered(&self) -> u64 {
        self.ids
            .as_slice()
            .iter()
            .filter(|&&i| i != BACKGROUND)
            .count() as u64
    }

    /// Compares with `other` (same size) pixel by pixel, classifying differences by the tie
    /// rule of CONVENTIONS.md over `view`'s geometry.
    ///
    /// # Panics
    /// When the sizes differ from each other or from the view.
    #[must_use]
    pub fn compare(&self, other: &VisibleSet, view: &View<'_>) -> Comparison {
        assert_eq!(
            (self.width(), self.height()),
            (other.width(), other.height()),
            "size mismatch"
        );
        let w = self.width();
        assert_eq!(
            (w, self.height()),
            (view.width(), view.height()),
            "view size mismatch"
        );
        let mut classes = Buffer::new(w, self.height(), 0u8);
        let mut cmp = Comparison {
            equal: 0,
            ties_edge: 0,
            ties_depth: 0,
            ties_clip: 0,
            mismatches: 0,
            mismatch_positions: Vec::new(),
            classes: Buffer::new(1, 1, 0),
        };
        for y in 0..self.height() {
            for x in 0..w {
                let (a, b) = (self.ids.get(x, y), other.ids.get(x, y));
                if a == b {
                    cmp.equal += 1;
                    continue;
                }
                match classify_difference(view, x, y, a, b) {
                    Some(TieKind::Edge) => cmp.ties_edge += 1,
                    Some(TieKind::Depth) => cmp.ties_depth += 1,
                    Some(TieKind::Clip) => cmp.ties_clip += 1,
                    None => {
                        cmp.mismatches += 1;
                        cmp.mismatch_positions.push((x, y));
                        classes.set(x, y, 2);
                        continue;
                    }
                }
                classes.set(x, y, 1);
            }
        }
        cmp.classes = classes;
        cmp
    }
}

/// Distance in pixels from `p` to the projected boundary of face `face`, clipped to
/// `[near, far]` (clip edges included); infinity when nothing of the face is in range.
#[must_use]
pub fn edge_distance(view: &View<'_>, face: u32, p: DVec2) -> f64 {
    let vp = view.view_positions();
    let mut scratch = ClipScratch::default();
    let points = view
        .scene()
        .face_vertices(face)
        .iter()
        .map(|&i| vp[i as usize]);
    let Some(poly) = view.clip_polygon(points, false, &mut scratch) else {
        return f64::INFINITY;
    };
    let s: Vec<DVec2> = poly.iter().map(|&c| view.clip_to_screen(c)).collect();
    (0..s.len())
        .map(|i| segment_distance(p, s[i], s[(i + 1) % s.len()]))
        .fold(f64::INFINITY, f64::min)
}

fn segment_distance(p: DVec2, a: DVec2, b: DVec2) -> f64 {
    let ab = b - a;
    let l2 = ab.length_squared();
    let t = if l2 > 0.0 {
        ((p - a).dot(ab) / l2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    (a + ab * t - p).length()
}

/// Depth of face `face` along the ray through image point `p` (nearest of its triangles,
/// within `[near, far]` as compare_ids.py takes it), or infinity where the face does not
/// cover the point there.
#[must_use]
pub fn face_depth(view: &View<'_>, face: u32, p: DVec2) -> f64 {
    let (o, d) = view.ray_through(p.x, p.y);
    let r = WatertightRay::new(o, d);
    let scene = view.scene();
    let (near, far) = (view.camera().near(), view.camera().far());
    // Triangles of a face are consecutive in the shared triangulation.
    let tf = scene.triangle_faces();
    let first = tf.partition_point(|&f| f < face);
    let mut best = f64::INFINITY;
    for t in first..tf.len() {
        if tf[t] != face {
            break;
        }
        let v = view.triangle(t as u32);
        if let Some(h) = r.intersect(v[0], v[1], v[2], near, far) {
            best = best.min(h.t);
        }
    }
    best
}

/// The triangle of face `face` under the centre of pixel `(x, y)` (see
/// [`VisibleSet::attach_surface`]).
fn triangle_under(view: &View<'_>, face: u32, x: u32, y: u32) -> u32 {
    let (o, d) = view.pixel_ray(x, y);
    let r = WatertightRay::new(o, d);
    let tf = view.scene().triangle_faces();
    let first = tf.partition_point(|&f| f < face);
    let mut best: Option<(f64, u32)> = None;
    let mut closest: Option<(f64, u32)> = None;
    for t in first..tf.len() {
        if tf[t] != face {
            break;
        }
        let v = view.triangle(t as u32);
        if let Some(h) = r.intersect(v[0], v[1], v[2], f64::MIN_POSITIVE, f64::INFINITY)
            && best.is_none_or(|b| h.t < b.0)
        {
            best = Some((h.t, t as u32));
        }
        let p = (f64::from(x) + 0.5, f64::from(y) + 0.5);
        if let Some(f) = view.fragment(t as u32, p.0, p.1) {
            let inside = f.bary.iter().copied().fold(f64::INFINITY, f64::min);
            if closest.is_none_or(|c| inside > c.0) {
                closest = Some((inside, t as u32));
            }
        }
    }
    best.or(closest).map_or(first as u32, |b| b.1)
}

/// Classifies a pixel where one visible set has face `a` and another face `b` (either may
/// be BACKGROUND): the kind of tie, or None for a mismatch.
#[must_use]
pub fn classify_difference(view: &View<'_>, x: u32, y: u32, a: u32, b: u32) -> Option<TieKind> {
    let p = DVec2::new(f64::from(x) + 0.5, f64::from(y) + 0.5);
    let nf = view.scene().face_count() as u32;
    let valid = |f: u32| f == BACKGROUND || f < nf;
    if !valid(a) || !valid(b) {
        return None;
    }
    let faces = [a, b];
    let real = || faces.iter().copied().filter(|&f| f != BACKGROUND);
    if real().any(|f| edge_tie(edge_distance(view, f, p))) {
        return Some(TieKind::Edge);
    }
    let depth = |f: u32| {
        if f == BACKGROUND {
            f64::INFINITY
        } else {
            face_depth(view, f, p)
        }
    };
    let (da, db) = (depth(a), depth(b));
    if depth_tie(da, db) {
        return Some(TieKind::Depth);
    }
    if (a == BACKGROUND) != (b == BACKGROUND) {
        let d = if a == BACKGROUND { db } else { da };
        if clip_tie(d, view.camera().near(), view.camera().far()) {
            return Some(TieKind::Clip);
        }
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::builder::SceneBuilder;
    use crate::scene::world::Scene;
    use crate::view::camera::{Camera, Projection};
    use glam::{DVec3, Vec3};

    /// An orthographic camera with one world unit per pixel over a 16 x 16 image: face 0 a
    /// square from x 2..10, y 2..10 (pixels) at depth 2; face 1 the same at depth 2 + gap.
    fn setup(gap: f32) -> (Scene, Camera) {
        let mut b = SceneBuilder::new();
        // World (x, y) = (px - 8, 8 - py).
        for z in [-2.0, -2.0 - gap] {
            let q = [[-6.0, 6.0], [2.0, 6.0], [2.0, -2.0], [-6.0, -2.0]]
                .map(|p| b.position(Vec3::new(p[0], p[1], z)));
            b.face(&q, 0);
        }
        let cam = Camera::new(
            DVec3::ZERO,
            DVec3::NEG_Z,
            DVec3::Y,
            Projection::Orthographic { height: 16.0 },
            1.0,
            11.0,
        )
        .unwrap();
        (b.build().unwrap(), cam)
    }

    #[test]
    fn ties_follow_the_conventions() {
        let (scene, cam) = setup(0.5);
        let view = View::new(&scene, &cam, 16, 16).unwrap();
        // Inside both squares, away from edges: 0 and 1 differ by 0.5 in depth (at 2): a
        // mismatch.
        assert_eq!(classify_difference(&view, 5, 5, 0, 1), None);
        // Face against background inside the square: a mismatch.
        assert_eq!(classify_difference(&view, 5, 5, 0, BACKGROUND), None);
        // Invalid ids are mismatches.
        assert_eq!(classify_difference(&view, 5, 5, 0, 7), None);
        // Outside every face, a face id against background is a mismatch too.
        assert_eq!(classify_difference(&view, 14, 14, 0, BACKGROUND), None);
        // The square's left edge is at x = 2 px: the centre of pixel (2, 5) is 0.5 px away.
        let p = DVec2::new(2.5, 5.5);
        assert!((edge_distance(&view, 0, p) - 0.5).abs() < 1e-12);
        // Depth of the faces along a centre ray.
        assert!((face_depth(&view, 0, DVec2::new(5.5, 5.5)) - 2.0).abs() < 1e-12);
        assert!(face_depth(&view, 0, DVec2::new(14.5, 14.5)).is_infinite());
        // Nearly coplanar faces (gap 1e-5 of depth 2 = 2e-5 > gap 1e-5): a depth tie; a
        // gap of 4e-5 is not.
        let (scene, cam) = setup(1e-5);
        let view = View::new(&scene, &cam, 16, 16).unwrap();
        assert_eq!(classify_difference(&view, 5, 5, 0, 1), Some(TieKind::Depth));
        let (scene, cam) = setup(4e-5);
        let view = View::new(&scene, &cam, 16, 16).unwrap();
        assert_eq!(classify_difference(&view, 5, 5, 0, 1), None);
        // A square with an edge through a row of centres: x = 2.5 px.
        let mut b = SceneBuilder::new();
        let q = [[-5.5, 6.0], [2.0, 6.0], [2.0, -2.0], [-5.5, -2.0]]
            .map(|p| b.position(Vec3::new(p[0], p[1], -2.0)));
        b.face(&q, 0);
        let s = b.build().unwrap();
        let view = View::new(&s, &cam, 16, 16).unwrap();
        assert_eq!(
            classify_difference(&view, 2, 5, 0, BACKGROUND),
            Some(TieKind::Edge)
        );
        assert_eq!(classify_difference(&view, 3, 5, 0, BACKGROUND), None);
    }

    #[test]
    fn tie_predicates_are_relative_and_never_tie_on_non_finite_values() {
        // Depth ties scale with the depths, not with any far plane.
        assert!(depth_tie(2.0, 2.0 + 1.9e-5));
        assert!(!depth_tie(2.0, 2.0 + 2.1e-5));
        assert!(depth_tie(1e30, 1e30 * (1.0 + 9e-6)));
        assert!(!depth_tie(1e30, 1e30 * (1.0 + 2e-5)));
        assert!(depth_tie(1e-30, 1e-30 * (1.0 + 9e-6)));
        // Clip ties: relative to the plane's depth; an infinite far plane makes none.
        assert!(clip_tie(1.0 + 9e-6, 1.0, 10.0));
        assert!(!clip_tie(1.0 + 2e-5, 1.0, 10.0));
        assert!(clip_tie(1e30 * (1.0 - 9e-6), 1.0, 1e30));
        assert!(
            !clip_tie(1e29, 1.0, 1e30),
            "a 1e30 far plane widens no band"
        );
        assert!(!clip_tie(1e300, 1.0, f64::INFINITY));
        assert!(!clip_tie(5.0, 1.0, f64::INFINITY));
        // Not finite: never a tie.
        for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            assert!(!depth_tie(bad, 2.0) && !depth_tie(2.0, bad) && !depth_tie(bad, bad));
            assert!(!clip_tie(bad, 1.0, 10.0));
            assert!(!edge_tie(bad));
        }
        assert!(edge_tie(0.0) && edge_tie(1e-3) && !edge_tie(1.1e-3));
    }

    #[test]
    fn far_planes_widen_no_band() {
        // Faces at depth 2 and 2.5: a mismatch whatever the far plane, even infinite.
        for far in [11.0, 1e30, f64::INFINITY] {
            let (scene, _) = setup(0.5);
            let cam = Camera::new(
                DVec3::ZERO,
                DVec3::NEG_Z,
                DVec3::Y,
                Projection::Perspective { fovy_deg: 60.0 },
                1.0,
                far,
            )
            .unwrap();
            let view = View::new(&scene, &cam, 16, 16).unwrap();
            let c = DVec2::new(8.5, 8.5);
            assert!((face_depth(&view, 0, c) - 2.0).abs() < 0.1);
            assert!((face_depth(&view, 1, c) - 2.5).abs() < 0.1);
            assert_eq!(classify_difference(&view, 8, 8, 0, 1), None, "far {far}");
            assert_eq!(
                classify_difference(&view, 8, 8, 0, BACKGROUND),
                None,
                "far {far}"
            );
        }
    }

    #[test]
    fn compare_counts_and_diff_image() {
        let (scene, cam) = setup(0.5);
        let view = View::new(&scene, &cam, 16, 16).unwrap();
        let mut a = Buffer::new(16, 16, BACKGROUND);
        for y in 2..10 {
            for x in 2..10 {
                a.set(x, y, 0);
            }
        }
        let mut b = a.clone();
        b.set(5, 5, 1); // a mismatch
        let depth = Buffer::new(16, 16, 1.0f32);
        let va = VisibleSet::from_parts(a, depth.clone()).unwrap();
        let vb = VisibleSet::from_parts(b, depth).unwrap();
        let c = va.compare(&vb, &view);
        assert_eq!((c.equal, c.ties(), c.mismatches), (255, 0, 1));
        assert_eq!(c.mismatch_positions, vec![(5, 5)]);
        let img = c.diff_image(&va);
        assert_eq!(img.get(5, 5), [255, 0, 0]);
        assert_eq!(img.get(0, 0), [16, 16, 16]);
    }
}
