//! The output of hidden-line methods: 2D segments in pixel coordinates with the edge and
//! faces they come from, each visible or hidden, and the [`HiddenLine`] trait.
//!
//! A method cuts every drawn edge (and every intersection line of interpenetrating faces)
//! at the points where its visibility changes and reports the pieces as [`LineSegment`]s.
//! [`VisibleLines::polylines`] joins pieces that meet end to end (bit-identical end points,
//! same visibility) into maximal polylines for drawing, O(s log s) for s segments, greedily
//! in segment order, so the result is deterministic.

use std::collections::HashMap;
use std::fmt;

use glam::DVec2;

use crate::method::contract::{Domain, DomainError, Report};
use crate::method::visible::{VisibleSet, depth_tie, face_depth};
use crate::raster::framebuffer::Buffer;
use crate::scene::topology::coplanar_pair;
use crate::view::space::View;

/// Which edges of the welded mesh a line drawing draws (intersection lines are always drawn).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum EdgeSelection {
    /// Every edge but those between coplanar faces (and those of zero-area faces only).
    All,
    /// Silhouettes, boundaries and non-manifold edges, and creases whose dihedral angle
    /// exceeds `crease_deg`.
    Feature {
        /// Crease angle in degrees.
        crease_deg: f64,
    },
}

impl Default for EdgeSelection {
    fn default() -> Self {
        EdgeSelection::Feature { crease_deg: 30.0 }
    }
}

impl EdgeSelection {
    /// Per edge of the scene's [`crate::EdgeList`], whether this selection draws it in `view`.
    #[must_use]
    pub fn drawn(&self, view: &View<'_>) -> Vec<bool> {
        let crease = match *self {
            EdgeSelection::All => 180.0,
            EdgeSelection::Feature { crease_deg } => crease_deg,
        };
        view.scene()
            .edges()
            .classify(view, crease)
            .iter()
            .map(|c| match self {
                EdgeSelection::All => !c.coplanar && !c.degenerate,
                EdgeSelection::Feature { .. } => c.is_feature(),
            })
            .collect()
    }
}

/// What a line is.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum LineKind {
    /// An edge of the welded mesh ([`crate::EdgeList`]).
    Edge,
    /// Where two faces interpenetrate.
    Intersection,
}

/// A piece of a line, drawn between two points of the image.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LineSegment {
    /// Start, in pixel coordinates (y down).
    pub a: DVec2,
    /// End.
    pub b: DVec2,
    /// View depth at `a` and at `b` (in between, `1 / depth` is affine in the image for a
    /// perspective view, the depth itself for an orthographic one).
    pub depth: [f64; 2],
    /// Edge index in [`crate::Scene::edges`] (for [`LineKind::Edge`]), or `u32::MAX`.
    pub edge: u32,
    /// The faces on each side (an edge's first two faces; the two faces of an intersection
    /// line); [`crate::scene::mesh::BACKGROUND`] where there is none.
    pub faces: [u32; 2],
    /// Edge or intersection line.
    pub kind: LineKind,
    /// Visible, or hidden behind some face.
    pub visible: bool,
}

impl LineSegment {
    /// Length in pixels.
    #[must_use]
    pub fn length(&self) -> f64 {
        (self.b - self.a).length()
    }

    /// The image point and view depth at fraction `s` of the way from `a` to `b` in the
    /// image.
    #[must_use]
    pub fn at(&self, s: f64, perspective: bool) -> (DVec2, f64) {
        let p = self.a + (self.b - self.a) * s;
        let [d0, d1] = self.depth;
        let d = if perspective {
            1.0 / ((1.0 - s) / d0 + s / d1)
        } else {
            d0 + (d1 - d0) * s
        };
        (p, d)
    }
}

/// The result of a hidden-line method over an image.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct VisibleLines {
    /// Image width the coordinates refer to.
    pub width: u32,
    /// Image height.
    pub height: u32,
    /// Every piece, visible and hidden.
    pub segments: Vec<LineSegment>,
}

impl VisibleLines {
    /// No lines, for an image of `width` x `height`.
    #[must_use]
    pub fn new(width: u32, height: u32) -> Self {
        Self {
            width,
            height,
            segments: Vec::new(),
        }
    }

    /// Total length of the visible (or hidden) pieces, in pixels.
    #[must_use]
    pub fn length(&self, visible: bool) -> f64 {
        self.segments
            .iter()
            .filter(|s| s.visible == visible)
            .map(LineSegment::length)
            .sum()
    }

    /// The visible (or hidden) pieces joined into maximal polylines: pieces whose end points
    /// are bit-identical are chained, walking forward from each unused piece in order.
    ///
    /// # Panics
    /// Never: the chaining only follows pieces it has found (an internal invariant).
    #[must_use]
    pub fn polylines(&self, visible: bool) -> Vec<Vec<DVec2>> {
        let segs: Vec<&LineSegment> = self
            .segments
            .iter()
            .filter(|s| s.visible == visible && s.a != s.b)
            .collect();
        let key = |p: DVec2| (p.x.to_bits(), p.y.to_bits());
        let mut at: HashMap<(u64, u64), Vec<usize>> = HashMap::new();
        for (i, s) in segs.iter().enumerate() {
            at.entry(key(s.a)).or_default().push(i);
            at.entry(key(s.b)).or_default().push(i);
        }
        let mut used = vec![false; segs.len()];
        let mut out = Vec::new();
        let extend = |line: &mut Vec<DVec2>, used: &mut Vec<bool>| {
            loop {
                let end = *line.last().expect("non-empty");
                let next = at
                    .get(&key(end))
                    .and_then(|c| c.iter().copied().find(|&j| !used[j]));
                let Some(j) = next else { break };
                used[j] = true;
                let s = segs[j];
                line.push(if s.a == end { s.b } else { s.a });
            }
        };
        for i in 0..segs.len() {
            if used[i] {
                continue;
            }
            used[i] = true;
            let mut line = vec![segs[i].a, segs[i].b];
            extend(&mut line, &mut used);
            line.reverse();
            extend(&mut line, &mut used);
            out.push(line);
        }
        out
    }
}

impl VisibleLines {
    /// The drawing as an image (linear RGB): black visible pieces one pixel wide on white,
    /// and with `hidden` the hidden pieces dashed in grey (3 px on, 2 off) beneath them.
    /// Each pixel takes the coverage of a one-pixel-wide stroke at its centre (distance to
    /// the segment), so lines are antialiased. O(sum of segment lengths).
    #[must_use]
    pub fn raster(&self, hidden: bool) -> Buffer<[f32; 3]> {
        let (w, h) = (self.width, self.height);
        let mut img = Buffer::new(w, h, [1.0f32; 3]);
        let mut draw = |s: &LineSegment, ink: f32, dashed: bool| {
            let ab = s.b - s.a;
            let l2 = ab.length_squared();
            if l2 == 0.0 {
                return;
            }
            let len = l2.sqrt();
            let lo = (s.a.min(s.b) - DVec2::splat(1.5)).max(DVec2::ZERO);
            let hi = (s.a.max(s.b) + DVec2::splat(1.5)).min(DVec2::new(f64::from(w), f64::from(h)));
            if lo.x >= hi.x || lo.y >= hi.y {
                return;
            }
            for y in lo.y as u32..(hi.y.ceil() as u32).min(h) {
                for x in lo.x as u32..(hi.x.ceil() as u32).min(w) {
                    let c = DVec2::new(f64::from(x) + 0.5, f64::from(y) + 0.5);
                    let t = ((c - s.a).dot(ab) / l2).clamp(0.0, 1.0);
                    if dashed && (t * len).rem_euclid(5.0) > 3.0 {
                        continue;
                    }
                    let d = (s.a + ab * t - c).length();
                    let cover = (1.0 - (d - 0.5).max(0.0)).clamp(0.0, 1.0) as f32;
                    if cover > 0.0 {
                        let px = &mut img.as_mut_slice()[(y * w + x) as usize];
                        for ch in px.iter_mut() {
                            *ch = ch.min(1.0 - cover * (1.0 - ink));
                        }
                    }
                }
            }
        };
        if hidden {
            for s in self.segments.iter().filter(|s| !s.visible) {
                draw(s, 0.55, true);
            }
        }
        for s in self.segments.iter().filter(|s| s.visible) {
            draw(s, 0.0, false);
        }
        img
    }
}

/// Lines and the report of the render that made them.
#[derive(Debug, Clone, PartialEq)]
pub struct RenderedLines {
    /// The result.
    pub lines: VisibleLines,
    /// Counters.
    pub report: Report,
}

/// A hidden-line method.
pub trait HiddenLine: Send + Sync {
    /// Stable name (DESIGN.md "Method names").
    fn name(&self) -> &'static str;
    /// Computes the visible and hidden pieces of the lines of `view`. Only exact inside
    /// [`HiddenLine::domain`].
    fn render(&self, view: &View<'_>) -> RenderedLines;
    /// Where the method is exact (default: everywhere).
    fn domain(&self) -> Domain {
        Domain::ANY
    }
    /// [`HiddenLine::render`] after checking the domain.
    ///
    /// # Errors
    /// [`DomainError`] naming the requirement the view's scene breaks (nothing is drawn).
    fn render_checked(&self, view: &View<'_>) -> Result<RenderedLines, DomainError> {
        match self.domain().violation_in(view) {
            Some(requirement) => Err(DomainError {
                method: self.name(),
                requirement,
            }),
            None => Ok(self.render(view)),
        }
    }
}

/// How a line drawing agrees with a visible set of the same view ([`check_lines`]).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct LineCheck {
    /// Points sampled along visible pieces (every half pixel, inside the image).
    pub visible_samples: u64,
    /// Of those, the ones within 1 px of a boundary between two ids of the visible set (or
    /// of the image's border).
    pub on_boundary: u64,
    /// Of those, the ones off every boundary where the one face seen within 1 px is one of
    /// the line's own or lies behind the point: pieces of faces too thin to cover a pixel
    /// centre, which an id map cannot show (left out of soundness; a piece drawn over a
    /// nearer face is never left out).
    pub sub_pixel: u64,
    /// Points sampled along hidden pieces.
    pub hidden_samples: u64,
    /// Of those, the ones with a nearer surface within 1 px in the visible set.
    pub behind: u64,
    /// Pixel boundaries between two ids that a drawing must draw (not between faces in one
    /// plane, which no drawn edge separates).
    pub boundaries: u64,
    /// Of those, the ones within 1 px of a visible piece.
    pub covered: u64,
    /// Boundaries left out because they are depth ties (the other face lies within the depth
    /// tie band at the pixel: z-fighting of overlapping faces, which no line draws).
    pub tie_boundaries: u64,
    /// The longest stretch of one visible piece (px) whose samples are neither near a
    /// boundary nor left out as sub-pixel: a piece drawn where no edge is seen.
    pub longest_unsound_px: f64,
    /// The longest stretch of one hidden piece (px) with no nearer surface within 1 px: a
    /// piece called hidden where nothing hides it.
    pub longest_unhidden_px: f64,
    /// The largest connected set of boundaries (pixel edges, neighbours within 1 px) that no
    /// visible piece covers: an edge seen in the id map that the drawing leaves out.
    pub longest_uncovered_px: u64,
}

impl LineCheck {
    /// Fraction of visible samples on an id boundary, of those not left out as sub-pixel
    /// (1 when there are none).
    #[must_use]
    pub fn soundness(&self) -> f64 {
        ratio(self.on_boundary, self.visible_samples - self.sub_pixel)
    }
    /// Fraction of hidden samples behind a nearer surface.
    #[must_use]
    pub fn hidden_soundness(&self) -> f64 {
        ratio(self.behind, self.hidden_samples)
    }
    /// Fraction of id boundaries near a visible piece.
    #[must_use]
    pub fn completeness(&self) -> f64 {
        ratio(self.covered, self.boundaries)
    }
}

fn ratio(a: u64, b: u64) -> f64 {
    if b == 0 { 1.0 } else { a as f64 / b as f64 }
}

impl LineCheck {
    /// The least soundness, hidden soundness and completeness a drawing must reach.
    pub const THRESHOLD: f64 = 0.999;
    /// The longest stretch (px) of a drawing that may be wrong in one place: unsound,
    /// unhidden or uncovered. At the check's resolution ([`line_check_size`]: the median face
    /// at least [`MIN_FACE_PX`] across) a piece dropped, shifted by 2 px or drawn with the
    /// wrong visibility is wrong over most of its length, several pixels; what a right
    /// drawing leaves is a pixel or two where pieces meet at sharp corners.
    pub const RUN_LIMIT_PX: f64 = 3.0;

    /// Why the drawing fails the check, if it does: each fraction below [`Self::THRESHOLD`]
    /// and each stretch longer than [`Self::RUN_LIMIT_PX`], named.
    #[must_use]
    pub fn failures(&self) -> Vec<String> {
        let mut f: Vec<String> = [
            ("soundness", self.soundness()),
            ("hidden", self.hidden_soundness()),
            ("completeness", self.completeness()),
        ]
        .iter()
        .filter(|(_, v)| *v < Self::THRESHOLD)
        .map(|(n, v)| format!("{n} {v:.5} below {}", Self::THRESHOLD))
        .collect();
        for (n, v) in [
            ("unsound", self.longest_unsound_px),
            ("unhidden", self.longest_unhidden_px),
            ("uncovered", self.longest_uncovered_px as f64),
        ] {
            if v > Self::RUN_LIMIT_PX {
                f.push(format!(
                    "{n} over {v:.1} px (limit {} px)",
                    Self::RUN_LIMIT_PX
                ));
            }
        }
        f
    }
}

/// The least median size (square root of the projected area, px) of the faces in the image
/// at which [`check_lines`] is meaningful: its tolerance of about 1.5 px is then under a fifth
/// of a face, so a piece in the wrong place is off every boundary.
pub const MIN_FACE_PX: f64 = 8.0;

/// The most pixels [`line_check_size`] asks for.
pub const LINE_CHECK_MAX_PIXELS: u64 = 4096 * 4096;

/// The median size (square root of the projected area, px) of the faces of `view` that lie
/// in front of the eye and reach the image, or None where there is none.
#[must_use]
pub fn median_face_px(view: &View<'_>) -> Option<f64> {
    let scene = view.scene();
    let mut area = vec![0.0f64; scene.face_count()];
    let mut seen = vec![false; scene.face_count()];
    let (w, h) = (f64::from(view.width()), f64::from(view.height()));
    let near = view.camera().near();
    for (t, &f) in scene.triangle_faces().iter().enumerate() {
        let v = view.triangle(t as u32);
        if v.iter().any(|p| -p.z < near) {
            continue;
        }
        let [a, b, c] = v.map(|p| view.project(p));
        let (lo, hi) = (a.min(b).min(c), a.max(b).max(c));
        if hi.x < 0.0 || hi.y < 0.0 || lo.x > w || lo.y > h {
            continue;
        }
        area[f as usize] += 0.5 * (b - a).perp_dot(c - a).abs();
        seen[f as usize] = true;
    }
    let mut sizes: Vec<f64> = area
        .iter()
        .zip(&seen)
        .filter(|&(&a, &s)| s && a > 0.0)
        .map(|(a, _)| a.sqrt())
        .collect();
    if sizes.is_empty() {
        return None;
    }
    let mid = sizes.len() / 2;
    let (_, m, _) = sizes.select_nth_unstable_by(mid, f64::total_cmp);
    Some(*m)
}

/// The image size at which to check a line drawing of `view` ([`check_lines`]): `view`'s own
/// size times the least integer factor that makes the median face ([`median_face_px`]) at
/// least [`MIN_FACE_PX`] across, within [`LINE_CHECK_MAX_PIXELS`] and
/// [`crate::view::MAX_DIMENSION`] (the factor is smaller where those caps bind; the median
/// reached is then `factor * median_face_px`).
#[must_use]
pub fn line_check_size(view: &View<'_>) -> (u32, u32) {
    let (w, h) = (view.width(), view.height());
    let Some(m) = median_face_px(view) else {
        return (w, h);
    };
    let want = (MIN_FACE_PX / m).ceil().max(1.0);
    let px = (u64::from(w) * u64::from(h)) as f64;
    let cap_pixels = (LINE_CHECK_MAX_PIXELS as f64 / px).sqrt().floor();
    let cap_dim = f64::from(crate::view::space::MAX_DIMENSION / w.max(h));
    let k = want.min(cap_pixels).min(cap_dim).max(1.0) as u32;
    (w * k, h * k)
}

/// Checks `lines` against `visible`, both of `view` (independently of how either was made):
/// soundness (points along visible pieces lie within 1 px of a boundary between two face
/// ids, a face and the background, or the image's border; points in front of every surface
/// within 1 px, on faces too thin for the id map, are counted apart; points along hidden
/// pieces have a nearer surface
/// within 1 px) and completeness (every boundary between two ids in the image lies within
/// 1 px of a visible piece, except boundaries between faces in one plane, and boundaries
/// that are depth ties, counted apart), with the longest wrong stretch of each kind (one
/// piece drawn where no edge is seen, called hidden where nothing hides it, or an edge seen
/// that nothing draws), which [`LineCheck::failures`] bounds by [`LineCheck::RUN_LIMIT_PX`]:
/// fractions alone pass a drawing that is wrong in one place. Its tolerance is about 1.5 px,
/// so run it where faces are several times larger ([`line_check_size`]). Meaningful for
/// drawings of every edge ([`EdgeSelection::All`]); a drawing of feature edges is sound but
/// not complete. O(samples + pixels) with a grid of the visible pieces.
#[must_use]
pub fn check_lines(view: &View<'_>, lines: &VisibleLines, visible: &VisibleSet) -> LineCheck {
    let (w, h) = (visible.width(), visible.height());
    let ids = visible.ids();
    let depth = visible.depth();
    let perspective = view.camera().is_perspective();
    let nf = view.scene().face_count() as u32;
    let mut c = LineCheck::default();
    let inside = |p: DVec2| p.x >= 0.0 && p.y >= 0.0 && p.x < f64::from(w) && p.y < f64::from(h);
    // Pixels whose centres lie within 1.5 px of p (1 px of tolerance around the pixel a
    // point falls in).
    let near = |p: DVec2, f: &mut dyn FnMut(u32, u32)| {
        let (x0, x1) = (
            (p.x - 2.0).floor().max(0.0),
            (p.x + 1.0).ceil().min(f64::from(w) - 1.0),
        );
        let (y0, y1) = (
            (p.y - 2.0).floor().max(0.0),
            (p.y + 1.0).ceil().min(f64::from(h) - 1.0),
        );
        let mut y = y0;
        while y <= y1 {
            let mut x = x0;
            while x <= x1 {
                let cx = DVec2::new(x + 0.5, y + 0.5);
                if (cx - p).length() <= 1.5 {
                    f(x as u32, y as u32);
                }
                x += 1.0;
            }
            y += 1.0;
        }
    };
    for s in &lines.segments {
        let n = (s.length() / 0.5).ceil().max(1.0) as u32;
        let step = s.length() / f64::from(n);
        // Consecutive wrong samples of this piece (unsound where visible, unhidden where
        // hidden).
        let mut run = 0u32;
        for k in 0..n {
            let (p, d) = s.at((f64::from(k) + 0.5) / f64::from(n), perspective);
            if !inside(p) {
                run = 0;
                continue;
            }
            if s.visible {
                c.visible_samples += 1;
                let mut first: Option<u32> = None;
                // The image's own border is a boundary (with what lies outside it, which no
                // id map shows): a pixel centre within 1.5 px that falls outside the image.
                let mut boundary = false;
                {
                    let (mut y, y1) = ((p.y - 2.0).floor(), (p.y + 1.0).ceil());
                    while y <= y1 && !boundary {
                        let mut x = (p.x - 2.0).floor();
                        while x <= (p.x + 1.0).ceil() {
                            let off = x < 0.0 || y < 0.0 || x >= f64::from(w) || y >= f64::from(h);
                            if off && (DVec2::new(x + 0.5, y + 0.5) - p).length() <= 1.5 {
                                boundary = true;
                                break;
                            }
                            x += 1.0;
                        }
                        y += 1.0;
                    }
                }
                near(p, &mut |x, y| {
                    let id = ids.as_slice()[(y * w + x) as usize];
                    match first {
                        None => first = Some(id),
                        Some(f) if f != id => boundary = true,
                        Some(_) => {}
                    }
                });
                let mut wrong = false;
                if boundary {
                    c.on_boundary += 1;
                } else if first.is_some_and(|f| {
                    // One face seen around it, one of the line's own (the other side too
                    // thin for a pixel centre), or in front of it at the point itself
                    // (exact depth of its triangles there): the line's faces are too thin
                    // to cover a pixel centre (slivers, sharp corners, tiny pieces).
                    f >= nf || s.faces.contains(&f) || face_depth(view, f, p) > d * (1.0 + 1e-6)
                }) {
                    c.sub_pixel += 1;
                } else {
                    wrong = true;
                }
                run = if wrong { run + 1 } else { 0 };
                c.longest_unsound_px = c.longest_unsound_px.max(f64::from(run) * step);
            } else {
                c.hidden_samples += 1;
                let mut nearer = false;
                near(p, &mut |x, y| {
                    let z = f64::from(depth.as_slice()[(y * w + x) as usize]);
                    nearer |= z < d * (1.0 - 1e-6);
                });
                c.behind += u64::from(nearer);
                run = if nearer { 0 } else { run + 1 };
                c.longest_unhidden_px = c.longest_unhidden_px.max(f64::from(run) * step);
            }
        }
    }
    // Faces in one plane (neighbours or not, exactly): no drawn edge separates them.
    let scene = view.scene();
    let mut coplanar: std::collections::HashMap<(u32, u32), bool> =
        std::collections::HashMap::new();
    let mut same_plane = |f: u32, g: u32| -> bool {
        if f >= nf || g >= nf {
            return false;
        }
        let key = (f.min(g), f.max(g));
        *coplanar
            .entry(key)
            .or_insert_with(|| coplanar_pair(scene, key.0, key.1))
    };
    // A grid of visible pieces, cells of 4 px.
    let cell = 4.0;
    let (gw, gh) = (w.div_ceil(4) as usize, h.div_ceil(4) as usize);
    let mut grid: Vec<Vec<u32>> = vec![Vec::new(); gw * gh];
    for (i, s) in lines.segments.iter().enumerate() {
        if !s.visible {
            continue;
        }
        let lo = s.a.min(s.b) - DVec2::splat(1.0);
        let hi = s.a.max(s.b) + DVec2::splat(1.0);
        let gx = |v: f64| ((v / cell).floor().max(0.0) as usize).min(gw - 1);
        let gy = |v: f64| ((v / cell).floor().max(0.0) as usize).min(gh - 1);
        if hi.x < 0.0 || hi.y < 0.0 || lo.x > f64::from(w) || lo.y > f64::from(h) {
            continue;
        }
        for y in gy(lo.y)..=gy(hi.y) {
            for x in gx(lo.x)..=gx(hi.x) {
                grid[y * gw + x].push(i as u32);
            }
        }
    }
    let mut uncovered: Vec<(u32, u32)> = Vec::new();
    let close = |m: DVec2| {
        let (x, y) = (
            ((m.x / cell) as usize).min(gw - 1),
            ((m.y / cell) as usize).min(gh - 1),
        );
        grid[y * gw + x].iter().any(|&i| {
            let s = &lines.segments[i as usize];
            let ab = s.b - s.a;
            let t = ((m - s.a).dot(ab) / ab.length_squared()).clamp(0.0, 1.0);
            (s.a + ab * t - m).length() <= 1.0
        })
    };
    for y in 0..h {
        for x in 0..w {
            let id = ids.as_slice()[(y * w + x) as usize];
            for (nx, ny) in [(x + 1, y), (x, y + 1)] {
                if nx >= w || ny >= h {
                    continue;
                }
                let other = ids.as_slice()[(ny * w + nx) as usize];
                if other == id || same_plane(id, other) {
                    continue;
                }
                let m = DVec2::new(
                    (f64::from(x) + f64::from(nx)) / 2.0 + 0.5,
                    (f64::from(y) + f64::from(ny)) / 2.0 + 0.5,
                );
                if close(m) {
                    c.boundaries += 1;
                    c.covered += 1;
                    continue;
                }
                // A boundary only because two faces tie in depth at one of the pixels?
                let tie = |px: u32, py: u32, f: u32| {
                    let d = f64::from(depth.as_slice()[(py * w + px) as usize]);
                    let centre = DVec2::new(f64::from(px) + 0.5, f64::from(py) + 0.5);
                    f < nf && depth_tie(d, face_depth(view, f, centre))
                };
                if tie(x, y, other) || tie(nx, ny, id) {
                    c.tie_boundaries += 1;
                } else {
                    c.boundaries += 1;
                    // Twice the midpoint: integer.
                    uncovered.push((x + nx + 1, y + ny + 1));
                }
            }
        }
    }
    c.longest_uncovered_px = largest_cluster(&uncovered);
    c
}

/// The size of the largest set of `points` (twice the midpoints of pixel edges, so integer)
/// connected by steps of at most 1 px (2 in these units). O(p) with a hash of the points.
fn largest_cluster(points: &[(u32, u32)]) -> u64 {
    let index: HashMap<(u32, u32), usize> =
        points.iter().enumerate().map(|(i, &p)| (p, i)).collect();
    let mut parent: Vec<usize> = (0..points.len()).collect();
    fn root(parent: &mut [usize], mut i: usize) -> usize {
        while parent[i] != i {
            parent[i] = parent[parent[i]];
            i = parent[i];
        }
        i
    }
    for (i, &(x, y)) in points.iter().enumerate() {
        for (dx, dy) in [(1i64, 1i64), (2, 0), (0, 2), (1, -1)] {
            let (qx, qy) = (i64::from(x) + dx, i64::from(y) + dy);
            let (Ok(qx), Ok(qy)) = (u32::try_from(qx), u32::try_from(qy)) else {
                continue;
            };
            if let Some(&j) = index.get(&(qx, qy)) {
                let (a, b) = (root(&mut parent, i), root(&mut parent, j));
                parent[a.max(b)] = a.min(b);
            }
        }
    }
    let mut size = vec![0u64; points.len()];
    let mut best = 0;
    for i in 0..points.len() {
        let r = root(&mut parent, i);
        size[r] += 1;
        best = best.max(size[r]);
    }
    best
}

impl fmt::Display for VisibleLines {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "{} segments, {:.1} px visible, {:.1} px hidden",
            self.segments.len(),
            self.length(true),
            self.length(false)
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn seg(a: (f64, f64), b: (f64, f64), visible: bool) -> LineSegment {
        LineSegment {
            a: DVec2::new(a.0, a.1),
            b: DVec2::new(b.0, b.1),
            depth: [1.0, 1.0],
            edge: 0,
            faces: [0, crate::scene::mesh::BACKGROUND],
            kind: LineKind::Edge,
            visible,
        }
    }

    #[test]
    fn pieces_join_into_maximal_polylines() {
        let lines = VisibleLines {
            width: 10,
            height: 10,
            segments: vec![
                seg((1.0, 1.0), (2.0, 1.0), true),
                seg((3.0, 1.0), (2.0, 1.0), true), // reversed piece of the same chain
                seg((0.0, 1.0), (1.0, 1.0), true),
                seg((3.0, 1.0), (4.0, 1.0), false), // hidden: another chain
                seg((7.0, 7.0), (8.0, 8.0), true),
            ],
        };
        let vis = lines.polylines(true);
        assert_eq!(vis.len(), 2);
        let long = vis
            .iter()
            .find(|l| l.len() == 4)
            .expect("chain of 3 pieces");
        let xs: Vec<f64> = long.iter().map(|p| p.x).collect();
        assert!(
            xs == [0.0, 1.0, 2.0, 3.0] || xs == [3.0, 2.0, 1.0, 0.0],
            "{xs:?}"
        );
        assert_eq!(lines.polylines(false).len(), 1);
        assert!((lines.length(true) - (3.0 + 2f64.sqrt())).abs() < 1e-12);
    }
}
