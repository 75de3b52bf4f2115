//! Exact 2D polygon clipping on the rasterizer's fixed-point grid: intersection, difference
//! and union of regions bounded by any polygons — concave, several contours, holes — for
//! Weiler–Atherton hidden-surface removal and whoever else needs inside and outside parts.
//!
//! Regions live on the grid of [`crate::raster::snap`] (1/16384 pixel), the grid every
//! rasterizer snaps to, so a clipped piece is filled by [`crate::RasterPolygon`] with no
//! further rounding. The boolean operations are iOverlay's (Sharipov, the engine `geo` uses;
//! a sweep in the manner of Vatti 1992) in integer arithmetic: every predicate is exact, and
//! the only rounding is of crossing points to grid points near them (the engine snaps a
//! crossing to a nearby segment end within a radius of a few grid steps, 1/16384 pixel
//! each: far inside the 1e-3 pixel edge tie band of CONVENTIONS.md). Shared
//! edges, shared vertices, collinear overlaps and self-intersections are handled by the
//! engine's exact splitting, not by tolerances. Cost O((n + k) log n) for n edges and k
//! crossings. Inputs are read by the even-odd rule; outputs are normalised (no
//! self-intersections, outer contours one way round and holes the other, collinear vertices
//! removed). Coordinates are limited to [`crate::raster::MAX_FIXED`] - 1.
//!
//! The `wide_` operations run the same engine on 64-bit integers, for regions on a grid finer
//! than the rasterizer's ([`Region::scaled_up`]: `bits` more bits per coordinate, up to
//! [`WIDE_LIMIT`]), where the rounding of crossing points must stay far below any area that
//! matters (Weiler–Atherton's fragments, checked to 1e-9 of the image area).

use glam::I64Vec2;
use i_overlay::core::fill_rule::FillRule;
use i_overlay::core::overlay::Overlay;
use i_overlay::core::overlay_rule::OverlayRule;
use i_overlay::i_float::int::point::IntPoint;

use crate::raster::fixed::{MAX_FIXED, SUBPIXEL_BITS};

/// The largest coordinate magnitude (exclusive) of the `wide_` operations (64-bit engine).
pub const WIDE_LIMIT: i64 = 1 << 60;

/// A region of the image plane: closed contours of fixed-point vertices, inside by the
/// even-odd rule.
#[derive(Debug, Clone, Default, PartialEq, Eq, Hash)]
pub struct Region {
    /// The contours (closed implicitly, last vertex to first).
    pub contours: Vec<Vec<I64Vec2>>,
}

/// A coordinate outside the range the clipper works in.
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
#[error("2D clipping: coordinate {value} is outside +-{limit} (fixed point)")]
pub struct RangeError {
    /// The offending coordinate.
    pub value: i64,
    /// The limit.
    pub limit: i64,
}

impl Region {
    /// The region inside one contour.
    #[must_use]
    pub fn from_contour(contour: Vec<I64Vec2>) -> Self {
        Self {
            contours: vec![contour],
        }
    }

    /// True when the region has no contour.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.contours.iter().all(|c| c.len() < 3)
    }

    /// Twice the area, in squared grid units, of a normalised region (the result of an
    /// operation here: outer contours and holes wound opposite ways).
    #[must_use]
    pub fn area2(&self) -> i128 {
        self.contours
            .iter()
            .map(|c| {
                (0..c.len())
                    .map(|i| {
                        let (a, b) = (c[i], c[(i + 1) % c.len()]);
                        i128::from(a.x) * i128::from(b.y) - i128::from(b.x) * i128::from(a.y)
                    })
                    .sum::<i128>()
            })
            .sum::<i128>()
            .abs()
    }

    /// The area in square pixels of a normalised region.
    #[must_use]
    pub fn area_px(&self) -> f64 {
        let one = (1i64 << SUBPIXEL_BITS) as f64;
        self.area2() as f64 / 2.0 / (one * one)
    }

    /// The box of every vertex, `(min, max)`; None when there is none.
    #[must_use]
    pub fn bounds(&self) -> Option<(I64Vec2, I64Vec2)> {
        let mut it = self.contours.iter().flatten();
        let first = *it.next()?;
        Some(it.fold((first, first), |(lo, hi), &p| (lo.min(p), hi.max(p))))
    }

    /// The part of the rectangle `lo..hi` (fixed point) where `a x + b y + c >= 0`, with
    /// `(x, y)` in pixels: a convex polygon (the rectangle cut by the line, in f64, its
    /// crossings snapped to the grid), for splitting regions along a line.
    #[must_use]
    pub fn half_plane(a: f64, b: f64, c: f64, lo: I64Vec2, hi: I64Vec2) -> Region {
        Self::half_plane_on(a, b, c, lo, hi, 0)
    }

    /// [`Region::half_plane`] on a grid `extra_bits` finer than the rasterizer's
    /// (`2^(SUBPIXEL_BITS + extra_bits)` steps per pixel), `lo..hi` on that grid; crossings
    /// rounded to it.
    #[must_use]
    pub fn half_plane_on(
        a: f64,
        b: f64,
        c: f64,
        lo: I64Vec2,
        hi: I64Vec2,
        extra_bits: u32,
    ) -> Region {
        // A power of two: scaling by it is exact.
        let one = (1i64 << (SUBPIXEL_BITS + extra_bits)) as f64;
        let to_px = |p: I64Vec2| glam::DVec2::new(p.x as f64, p.y as f64) / one;
        let f = |p: glam::DVec2| a * p.x + b * p.y + c;
        let corners = [
            I64Vec2::new(lo.x, lo.y),
            I64Vec2::new(hi.x, lo.y),
            I64Vec2::new(hi.x, hi.y),
            I64Vec2::new(lo.x, hi.y),
        ];
        let mut out = Vec::with_capacity(6);
        for i in 0..4 {
            let (p, q) = (corners[i], corners[(i + 1) % 4]);
            let (pp, qq) = (to_px(p), to_px(q));
            let (fp, fq) = (f(pp), f(qq));
            if fp >= 0.0 {
                out.push(p);
            }
            if (fp >= 0.0) != (fq >= 0.0) {
                let t = fp / (fp - fq);
                let x = pp + (qq - pp) * t;
                out.push(I64Vec2::new(
                    (x.x * one).round() as i64,
                    (x.y * one).round() as i64,
                ));
            }
        }
        out.dedup();
        if out.len() >= 2 && out.first() == out.last() {
            out.pop();
        }
        Region::from_contour(out)
    }

    /// This region normalised (self-intersections resolved by the even-odd rule).
    ///
    /// # Errors
    /// [`RangeError`] when a coordinate is beyond the fixed-point range of the exact overlay.
    pub fn normalized(&self) -> Result<Region, RangeError> {
        overlay(self, &Region::default(), OverlayRule::Subject)
    }

    /// The part of `self` inside `other`.
    ///
    /// # Errors
    /// [`RangeError`] when a coordinate is beyond the fixed-point range of the exact overlay.
    pub fn intersection(&self, other: &Region) -> Result<Region, RangeError> {
        overlay(self, other, OverlayRule::Intersect)
    }

    /// The part of `self` outside `other`.
    ///
    /// # Errors
    /// [`RangeError`] when a coordinate is beyond the fixed-point range of the exact overlay.
    pub fn difference(&self, other: &Region) -> Result<Region, RangeError> {
        overlay(self, other, OverlayRule::Difference)
    }

    /// Everything in `self` or `other`.
    ///
    /// # Errors
    /// [`RangeError`] when a coordinate is beyond the fixed-point range of the exact overlay.
    pub fn union(&self, other: &Region) -> Result<Region, RangeError> {
        overlay(self, other, OverlayRule::Union)
    }

    /// This region on a grid `bits` finer (every coordinate times `2^bits`, exactly).
    #[must_use]
    pub fn scaled_up(&self, bits: u32) -> Region {
        Region {
            contours: self
                .contours
                .iter()
                .map(|c| c.iter().map(|&p| p << bits as i64).collect())
                .collect(),
        }
    }

    /// This region on a grid `bits` coarser: every coordinate divided by `2^bits`, rounded to
    /// the nearest (halves upward), repeated vertices dropped and contours of fewer than
    /// three vertices removed. Rounding moves every edge by at most half a step of the
    /// coarse grid in each coordinate; it may leave the result not normalised (a sliver may
    /// fold), which an even-odd fill reads as before.
    #[must_use]
    pub fn rounded_down(&self, bits: u32) -> Region {
        let half = if bits == 0 { 0 } else { 1i64 << (bits - 1) };
        let r = |v: i64| (v + half) >> bits as i64;
        Region {
            contours: self
                .contours
                .iter()
                .filter_map(|c| {
                    let mut v: Vec<I64Vec2> =
                        c.iter().map(|p| I64Vec2::new(r(p.x), r(p.y))).collect();
                    v.dedup();
                    while v.len() > 1 && v.first() == v.last() {
                        v.pop();
                    }
                    (v.len() >= 3).then_some(v)
                })
                .collect(),
        }
    }

    /// The part of `self` inside `other`, on the 64-bit engine.
    ///
    /// # Errors
    /// [`RangeError`] when a coordinate's magnitude reaches [`WIDE_LIMIT`].
    pub fn wide_intersection(&self, other: &Region) -> Result<Region, RangeError> {
        wide_overlay(self, std::slice::from_ref(other), OverlayRule::Intersect)
    }

    /// The part of `self` outside every region of `others` (each normalised, as every
    /// result here is: they may overlap), on the 64-bit engine.
    ///
    /// # Errors
    /// [`RangeError`] when a coordinate's magnitude reaches [`WIDE_LIMIT`].
    pub fn wide_difference(&self, others: &[Region]) -> Result<Region, RangeError> {
        wide_overlay(self, others, OverlayRule::Difference)
    }

    /// The union of `regions` (each normalised: outer contours and holes wound opposite
    /// ways, as every result here is), in one overlay on the 64-bit engine.
    ///
    /// # Errors
    /// [`RangeError`] when a coordinate's magnitude reaches [`WIDE_LIMIT`].
    pub fn wide_union_all(regions: &[Region]) -> Result<Region, RangeError> {
        wide_overlay(&Region::default(), regions, OverlayRule::Union)
    }

    /// The points in exactly one of `self` and `other`, on the 64-bit engine.
    ///
    /// # Errors
    /// [`RangeError`] when a coordinate's magnitude reaches [`WIDE_LIMIT`].
    pub fn wide_xor(&self, other: &Region) -> Result<Region, RangeError> {
        wide_overlay(self, std::slice::from_ref(other), OverlayRule::Xor)
    }

    /// This region normalised, on the 64-bit engine (by the even-odd rule; a normalised
    /// region is its own normal form).
    ///
    /// # Errors
    /// [`RangeError`] when a coordinate's magnitude reaches [`WIDE_LIMIT`].
    pub fn wide_normalized(&self) -> Result<Region, RangeError> {
        let (sa, _) = wide_int(self, &[])?;
        if sa.is_empty() {
            return Ok(Region::default());
        }
        let shapes = Overlay::from_subj_and_clip_custom(
            &sa,
            &Vec::<Vec<IntPoint<i64>>>::new(),
            Default::default(),
            wide_solver(),
        )
        .overlay(OverlayRule::Subject, FillRule::EvenOdd);
        Ok(from_wide(shapes))
    }

    /// The inside and outside parts of `self` against `other` (Weiler and Atherton's two
    /// lists), in one call.
    ///
    /// # Errors
    /// [`RangeError`] when a coordinate is beyond the fixed-point range of the exact overlay.
    pub fn split_by(&self, other: &Region) -> Result<(Region, Region), RangeError> {
        Ok((self.intersection(other)?, self.difference(other)?))
    }
}

fn to_int(r: &Region) -> Result<Vec<Vec<IntPoint<i32>>>, RangeError> {
    let limit = MAX_FIXED - 1;
    r.contours
        .iter()
        .filter(|c| c.len() >= 3)
        .map(|c| {
            c.iter()
                .map(|p| {
                    for v in [p.x, p.y] {
                        if v.unsigned_abs() > limit as u64 {
                            return Err(RangeError { value: v, limit });
                        }
                    }
                    Ok(IntPoint::new(p.x as i32, p.y as i32))
                })
                .collect()
        })
        .collect()
}

fn overlay(a: &Region, b: &Region, rule: OverlayRule) -> Result<Region, RangeError> {
    let (sa, sb) = (to_int(a)?, to_int(b)?);
    if sa.is_empty() && !matches!(rule, OverlayRule::Union) {
        return Ok(Region::default());
    }
    let shapes = Overlay::from_subj_and_clip(&sa, &sb).overlay(rule, FillRule::EvenOdd);
    Ok(Region {
        contours: shapes
            .into_iter()
            .flatten()
            .map(|c| {
                c.into_iter()
                    .map(|p| I64Vec2::new(i64::from(p.x), i64::from(p.y)))
                    .collect()
            })
            .collect(),
    })
}

type WideContours = Vec<Vec<IntPoint<i64>>>;

fn wide_contours(r: &Region, out: &mut WideContours) -> Result<(), RangeError> {
    for c in r.contours.iter().filter(|c| c.len() >= 3) {
        let mut v = Vec::with_capacity(c.len());
        for p in c {
            for x in [p.x, p.y] {
                if x.unsigned_abs() >= WIDE_LIMIT as u64 {
                    return Err(RangeError {
                        value: x,
                        limit: WIDE_LIMIT - 1,
                    });
                }
            }
            v.push(IntPoint::new(p.x, p.y));
        }
        out.push(v);
    }
    Ok(())
}

fn wide_int(a: &Region, b: &[Region]) -> Result<(WideContours, WideContours), RangeError> {
    let mut sa = Vec::new();
    wide_contours(a, &mut sa)?;
    let mut sb = Vec::new();
    for r in b {
        wide_contours(r, &mut sb)?;
    }
    Ok((sa, sb))
}

fn from_wide(shapes: Vec<Vec<Vec<IntPoint<i64>>>>) -> Region {
    Region {
        contours: shapes
            .into_iter()
            .flatten()
            .map(|c| c.into_iter().map(|p| I64Vec2::new(p.x, p.y)).collect())
            .collect(),
    }
}

// Several clip regions, normalised, may overlap: the non-zero rule reads their union (outer
// contours one way round and holes the other, as the engine writes them).
fn wide_overlay(a: &Region, b: &[Region], rule: OverlayRule) -> Result<Region, RangeError> {
    let (sa, sb) = wide_int(a, b)?;
    if sa.is_empty() && !matches!(rule, OverlayRule::Union | OverlayRule::Xor) {
        return Ok(Region::default());
    }
    if sb.is_empty() && matches!(rule, OverlayRule::Difference) {
        return Ok(a.clone());
    }
    let shapes = Overlay::from_subj_and_clip_custom(&sa, &sb, Default::default(), wide_solver())
        .overlay(rule, FillRule::NonZero);
    Ok(from_wide(shapes))
}

// The 64-bit engine's solver: crossings are snapped to the grid with a radius that starts at
// one grid step and grows eightfold each round the splitting has not settled (the engine's
// default grows it by the square root of two). Nearly parallel edges (the seams between
// regions cut from one another on a grid 2^22 finer than the raster's) otherwise take tens of
// rounds, each splitting again what the last one snapped: a check of Weiler–Atherton's
// fragments on a 2k-face model took minutes, and takes 85 ms so.
fn wide_solver() -> i_overlay::core::solver::Solver {
    i_overlay::core::solver::Solver {
        precision: i_overlay::core::solver::Precision {
            start: 0,
            progression: 6,
        },
        // One thread: the same sort, whatever the machine.
        multithreading: None,
        ..Default::default()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::raster::fixed::ScreenPlane;
    use crate::raster::polygon::{FillRule as Fill, RasterPolygon};

    const ONE: i64 = 1 << SUBPIXEL_BITS;

    fn rect(x0: i64, y0: i64, x1: i64, y1: i64) -> Region {
        let q = |x: i64, y: i64| I64Vec2::new(x * ONE, y * ONE);
        Region::from_contour(vec![q(x0, y0), q(x1, y0), q(x1, y1), q(x0, y1)])
    }

    fn pixels(r: &Region, w: u32, h: u32) -> Vec<(u32, u32)> {
        let flat = ScreenPlane {
            a: 0.0,
            b: 0.0,
            c: 1.0,
        };
        let mut v = Vec::new();
        if let Some(p) = RasterPolygon::new(
            r.contours.iter().map(|c| &c[..]),
            Fill::EvenOdd,
            0,
            flat,
            w,
            h,
        ) {
            p.for_each_pixel(0, h, |x, y| v.push((x, y)));
        }
        v.sort_unstable();
        v
    }

    #[test]
    fn inside_and_outside_partition_a_concave_polygon_with_a_hole() {
        // An L shape (concave) against a frame with a hole.
        let q = |x: i64, y: i64| I64Vec2::new(x * ONE, y * ONE);
        let l = Region::from_contour(vec![
            q(1, 1),
            q(15, 1),
            q(15, 6),
            q(6, 6),
            q(6, 15),
            q(1, 15),
        ]);
        let mut frame = rect(3, 3, 12, 12);
        frame.contours.extend(rect(5, 5, 9, 9).contours);
        let (inside, outside) = l.split_by(&frame).unwrap();
        // Areas add up exactly (no crossing here leaves the grid).
        let total = l.normalized().unwrap().area2();
        assert_eq!(inside.area2() + outside.area2(), total);
        assert_eq!(total, 2 * ONE as i128 * ONE as i128 * (14 * 5 + 5 * 9));
        // Pixel by pixel: the pieces cover every centre of the L once.
        let mut both = pixels(&inside, 16, 16);
        both.extend(pixels(&outside, 16, 16));
        both.sort_unstable();
        assert_eq!(both, pixels(&l, 16, 16));
        // The hole of the frame lies in the outside part.
        assert!(pixels(&outside, 16, 16).contains(&(5, 5)));
        assert!(!pixels(&inside, 16, 16).contains(&(5, 5)));
    }

    #[test]
    fn shared_edges_and_identical_polygons() {
        let a = rect(0, 0, 4, 4);
        let b = rect(4, 0, 8, 4);
        assert!(a.intersection(&b).unwrap().is_empty());
        assert_eq!(a.union(&b).unwrap().area2(), 2 * 32 * (ONE as i128).pow(2));
        assert!(a.difference(&a).unwrap().is_empty());
        assert_eq!(
            a.intersection(&a).unwrap().area2(),
            a.normalized().unwrap().area2()
        );
        let far = Region::from_contour(vec![
            I64Vec2::ZERO,
            I64Vec2::new(MAX_FIXED, 0),
            I64Vec2::new(0, 5),
        ]);
        assert!(far.intersection(&a).is_err());
    }

    /// The 64-bit operations agree with the 32-bit ones on the raster grid, scale exactly to
    /// a finer grid and back (inside and outside areas add up exactly here), and refuse
    /// coordinates at the limit.
    #[test]
    fn wide_operations_agree_scale_and_refuse_out_of_range() {
        let l = Region::from_contour(
            [(1, 1), (15, 1), (15, 6), (6, 6), (6, 15), (1, 15)]
                .map(|(x, y)| I64Vec2::new(x * ONE, y * ONE))
                .to_vec(),
        );
        let frame = rect(3, 3, 12, 12);
        let narrow = l.intersection(&frame).unwrap().area2();
        assert_eq!(l.wide_intersection(&frame).unwrap().area2(), narrow);
        let (fine_l, fine_f) = (
            l.wide_normalized().unwrap().scaled_up(20),
            frame.scaled_up(20),
        );
        let inside = fine_l.wide_intersection(&fine_f).unwrap();
        let outside = fine_l
            .wide_difference(std::slice::from_ref(&fine_f))
            .unwrap();
        assert_eq!(inside.area2(), narrow << 40);
        assert_eq!(inside.area2() + outside.area2(), fine_l.area2());
        assert_eq!(
            inside.rounded_down(20).area2(),
            l.intersection(&frame).unwrap().area2()
        );
        let both = Region::wide_union_all(&[fine_l.clone(), fine_f.clone()]).unwrap();
        assert_eq!(both.wide_xor(&fine_f).unwrap().area2(), outside.area2());
        let far = Region::from_contour(vec![
            I64Vec2::ZERO,
            I64Vec2::new(WIDE_LIMIT, 0),
            I64Vec2::new(0, 5),
        ]);
        assert!(far.wide_intersection(&frame).is_err());
        assert!(frame.wide_difference(std::slice::from_ref(&far)).is_err());
        assert!(Region::wide_union_all(&[far]).is_err());
    }

    #[test]
    fn crossings_round_to_the_grid() {
        // Two triangles crossing at points off the grid: the pieces' areas add up to within
        // the rounding of the crossing points (half a grid step each).
        let p = |x: f64, y: f64| I64Vec2::new((x * ONE as f64) as i64, (y * ONE as f64) as i64);
        let a = Region::from_contour(vec![p(0.1, 0.2), p(9.7, 1.3), p(3.3, 8.9)]);
        let b = Region::from_contour(vec![p(2.0, 0.05), p(8.0, 7.77), p(0.3, 6.1)]);
        let (i, o) = a.split_by(&b).unwrap();
        let total = a.normalized().unwrap().area2();
        let err = (i.area2() + o.area2() - total).abs();
        // Perimeter (grid units) times one grid step bounds the difference.
        assert!(err < 200 * ONE as i128, "{err}");
    }
}
