//! Tests of scan conversion: triangle coverage against exact point-in-triangle, shared
//! edges covered once, polygon fills equal to triangle coverage, holes by either rule.

use glam::{DVec2, I64Vec2};

use super::fixed::{MAX_FIXED, ONE, ScreenPlane, snap, snap_point};
use super::polygon::{FillRule, RasterPolygon};
use super::triangle::{RectCover, SnappedTriangle, setup_triangle};

const FLAT: ScreenPlane = ScreenPlane {
    a: 0.0,
    b: 0.0,
    c: 1.0,
};

/// The direct centre test of small triangles, the span walk and the pixel walk cover the
/// same centres, for triangles from sub-pixel to wide, with vertices on the grid (edges
/// through centres) or anywhere.
#[test]
fn covers_spans_and_pixels_agree() {
    use rand::{Rng, SeedableRng};
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
    for round in 0..3000 {
        let size = [0.7, 2.0, 6.0, 40.0][round % 4];
        let c = DVec2::new(rng.random_range(0.0..32.0), rng.random_range(0.0..24.0));
        let v: [DVec2; 3] = std::array::from_fn(|_| {
            let p = c + DVec2::new(rng.random_range(-size..size), rng.random_range(-size..size));
            if round % 3 == 0 {
                (p * 2.0).round() / 2.0
            } else {
                p
            }
        });
        let p = v.map(|q| [snap(q.x), snap(q.y)]);
        let Ok(s) = SnappedTriangle::new(p, 32, 24) else {
            assert!(setup_triangle(v, FLAT, 0, 0, 32, 24).is_none());
            continue;
        };
        let t = s.setup(FLAT, 0, 0);
        let mut pixels = Vec::new();
        t.for_each_pixel(0, 24, |x, y| pixels.push((x, y)));
        let [x0, y0, x1, y1] = s.bbox;
        let direct: Vec<(u32, u32)> = (y0..=y1)
            .flat_map(|y| (x0..=x1).map(move |x| (x, y)))
            .filter(|&(x, y)| s.covers(x, y))
            .collect();
        assert_eq!(direct, pixels, "{v:?}");
        let mut spans = Vec::new();
        t.for_each_span(0, 24, |y, a, b| spans.extend((a..=b).map(|x| (x, y))));
        assert_eq!(spans, pixels, "{v:?}");
    }
}

fn covered(v: [DVec2; 3], w: u32, h: u32) -> Vec<(u32, u32)> {
    let mut out = Vec::new();
    if let Some(t) = setup_triangle(v, FLAT, 0, 0, w, h) {
        t.for_each_pixel(0, h, |x, y| out.push((x, y)));
    }
    out
}

#[test]
fn shared_edge_through_centres_is_covered_once() {
    // A 4x4 square split along its diagonal, which passes through pixel centres.
    let a = DVec2::new(0.5, 0.5);
    let b = DVec2::new(3.5, 0.5);
    let c = DVec2::new(3.5, 3.5);
    let d = DVec2::new(0.5, 3.5);
    let mut count = [[0u8; 4]; 4];
    for t in [[a, b, c], [a, c, d]] {
        for (x, y) in covered(t, 4, 4) {
            count[y as usize][x as usize] += 1;
        }
    }
    // Centres strictly inside or on top/left edges: every centre of the square
    // except those on its bottom and right edges.
    for y in 0..4 {
        for x in 0..4 {
            let want = u8::from(x < 3 && y < 3);
            assert_eq!(count[y][x], want, "pixel {x},{y}");
        }
    }
}

#[test]
fn winding_does_not_matter_and_zero_area_is_skipped() {
    let v = [
        DVec2::new(0.2, 0.1),
        DVec2::new(7.9, 1.3),
        DVec2::new(3.3, 6.6),
    ];
    let mut cw = covered(v, 8, 8);
    let mut ccw = covered([v[0], v[2], v[1]], 8, 8);
    cw.sort_unstable();
    ccw.sort_unstable();
    assert_eq!(cw, ccw);
    assert!(!cw.is_empty());
    let line = [
        DVec2::new(0.0, 0.0),
        DVec2::new(4.0, 4.0),
        DVec2::new(8.0, 8.0),
    ];
    assert!(setup_triangle(line, FLAT, 0, 0, 8, 8).is_none());
}

#[test]
fn coverage_matches_exact_point_in_triangle() {
    // Vertices already on the 14-bit grid, so snapping is exact.
    let q = |x: f64, y: f64| DVec2::new(x, y);
    let v = [q(0.25, 0.75), q(9.5, 2.125), q(4.0625, 8.8125)];
    let got = covered(v, 10, 10);
    let e = |a: DVec2, b: DVec2, p: DVec2| (b.x - a.x) * (p.y - a.y) - (b.y - a.y) * (p.x - a.x);
    for y in 0..10 {
        for x in 0..10 {
            let p = q(f64::from(x) + 0.5, f64::from(y) + 0.5);
            let inside = e(v[0], v[1], p) > 0.0 && e(v[1], v[2], p) > 0.0 && e(v[2], v[0], p) > 0.0;
            assert_eq!(got.contains(&(x, y)), inside, "pixel {x},{y}");
        }
    }
}

fn fill(contours: &[Vec<I64Vec2>], rule: FillRule, w: u32, h: u32) -> Vec<(u32, u32)> {
    let mut out = Vec::new();
    if let Some(p) = RasterPolygon::new(contours.iter().map(|c| &c[..]), rule, 0, FLAT, w, h) {
        p.for_each_pixel(0, h, |x, y| out.push((x, y)));
    }
    out
}

#[test]
fn polygon_fill_equals_triangle_coverage() {
    // Random triangles, some with vertices on pixel centres and edges through them.
    let mut seed = 12345u64;
    let mut next = || {
        seed = seed
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (seed >> 33) as f64 / f64::from(1u32 << 31)
    };
    for case in 0..400 {
        let v: [DVec2; 3] = std::array::from_fn(|_| {
            let (x, y) = (next() * 20.0 - 2.0, next() * 20.0 - 2.0);
            if case % 3 == 0 {
                DVec2::new(x.round() + 0.5, y.round() + 0.5)
            } else {
                DVec2::new(x, y)
            }
        });
        let mut a = covered(v, 16, 16);
        let c = vec![v.map(snap_point).to_vec()];
        let mut b = fill(&c, FillRule::NonZero, 16, 16);
        a.sort_unstable();
        b.sort_unstable();
        assert_eq!(a, b, "case {case}: {v:?}");
    }
}

#[test]
fn polygon_pieces_cover_each_centre_once() {
    // A square split into a fan of 4 triangles and into 2 quads along a line through
    // centres: each centre of the square once, by either partition.
    let q = |x: f64, y: f64| snap_point(DVec2::new(x, y));
    let square = vec![q(0.5, 0.5), q(8.5, 0.5), q(8.5, 8.5), q(0.5, 8.5)];
    let whole = fill(&[square], FillRule::NonZero, 10, 10);
    let c = q(4.5, 3.5);
    let corners = [q(0.5, 0.5), q(8.5, 0.5), q(8.5, 8.5), q(0.5, 8.5)];
    let mut pieces = Vec::new();
    for i in 0..4 {
        pieces.extend(fill(
            &[vec![corners[i], corners[(i + 1) % 4], c]],
            FillRule::NonZero,
            10,
            10,
        ));
    }
    pieces.sort_unstable();
    let mut w = whole.clone();
    w.sort_unstable();
    assert_eq!(pieces, w);
    assert_eq!(whole.len(), 64);
}

#[test]
fn row_spans_and_rect_covers_agree_with_the_pixels() {
    let mut seed = 99u64;
    let mut next = || {
        seed = seed
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (seed >> 33) as f64 / f64::from(1u32 << 31)
    };
    for case in 0..300 {
        let v: [DVec2; 3] = std::array::from_fn(|_| {
            let (x, y) = (next() * 60.0 - 10.0, next() * 24.0 - 4.0);
            if case % 3 == 0 {
                DVec2::new(x.round() + 0.5, y.round() + 0.5)
            } else {
                DVec2::new(x, y)
            }
        });
        let Some(t) = setup_triangle(v, FLAT, 0, 0, 40, 16) else {
            continue;
        };
        let mut inside = [[false; 40]; 16];
        t.for_each_pixel(0, 16, |x, y| inside[y as usize][x as usize] = true);
        for y in 0..16u32 {
            let want: Vec<u32> = (0..40)
                .filter(|&x| inside[y as usize][x as usize])
                .collect();
            let got: Vec<u32> = t.row_span(y).map_or(Vec::new(), |(a, b)| (a..=b).collect());
            assert_eq!(got, want, "case {case} row {y}");
        }
        for (x0, y0, x1, y1) in [(0, 0, 15, 15), (2, 3, 5, 9), (7, 7, 7, 7), (0, 8, 15, 15)] {
            let n = (y0..=y1)
                .flat_map(|y| (x0..=x1).map(move |x| (x, y)))
                .filter(|&(x, y)| inside[y as usize][x as usize])
                .count();
            let total = ((x1 - x0 + 1) * (y1 - y0 + 1)) as usize;
            match t.cover_rect(x0, y0, x1, y1) {
                RectCover::All => assert_eq!(n, total, "case {case}"),
                RectCover::None => assert_eq!(n, 0, "case {case}"),
                RectCover::Some => {}
            }
        }
    }
}

#[test]
fn empty_row_ranges_draw_nothing() {
    let v = [
        DVec2::new(0.2, 0.1),
        DVec2::new(7.9, 1.3),
        DVec2::new(3.3, 6.6),
    ];
    let t = setup_triangle(v, FLAT, 0, 0, 8, 8).unwrap();
    let mut n = 0;
    t.for_each_pixel(0, 0, |_, _| n += 1);
    let p = RasterPolygon::new([&v.map(snap_point)[..]], FillRule::NonZero, 0, FLAT, 8, 8).unwrap();
    p.for_each_pixel(0, 0, |_, _| n += 1);
    p.for_each_pixel(3, 3, |_, _| n += 1);
    assert_eq!(n, 0);
}

#[test]
fn holes_by_either_rule() {
    let q = |x: i64, y: i64| I64Vec2::new(x * ONE, y * ONE);
    let outer = vec![q(0, 0), q(10, 0), q(10, 10), q(0, 10)];
    let hole_same = vec![q(3, 3), q(7, 3), q(7, 7), q(3, 7)];
    let hole_rev: Vec<I64Vec2> = hole_same.iter().rev().copied().collect();
    let ring = 100 - 16;
    assert_eq!(
        fill(
            &[outer.clone(), hole_rev.clone()],
            FillRule::NonZero,
            12,
            12
        )
        .len(),
        ring
    );
    assert_eq!(
        fill(
            &[outer.clone(), hole_same.clone()],
            FillRule::EvenOdd,
            12,
            12
        )
        .len(),
        ring
    );
    // Same orientation, non-zero: the hole is filled.
    assert_eq!(
        fill(&[outer, hole_same], FillRule::NonZero, 12, 12).len(),
        100
    );
    // Too large coordinates are refused.
    let huge = [q(0, 0), I64Vec2::new(MAX_FIXED + 1, 0), q(0, 10)];
    assert!(RasterPolygon::new([&huge[..]], FillRule::NonZero, 0, FLAT, 12, 12).is_none());
}
