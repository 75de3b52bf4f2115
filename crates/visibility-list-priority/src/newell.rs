//! Newell, Newell and Sancha's depth-sort algorithm (1972, "A solution to the hidden surface
//! problem"), exact: the polygons are sorted by their farthest depth, and the farthest, P, is
//! painted only once no other polygon Q can be hidden by it. For each Q whose depth extent
//! overlaps P's, the test sequence decides that P cannot obscure Q as soon as one test
//! succeeds: (1) depth extents disjoint, (2) x extents disjoint, (3) y extents disjoint,
//! (4) P entirely on the far side of Q's plane from the eye, (5) Q entirely on the eye's side
//! of P's plane, (6) the projections do not overlap. When every test fails, the tests are
//! tried the other way (Q behind P's plane, or P in front of Q's): if Q can go first, it is
//! marked and moved to the head of the list; if it cannot, or was marked already (a cycle),
//! a polygon is split by the other's plane, choosing a pair of the cycle where one plane cuts
//! the other polygon, and the pieces go back into the sorted list.
//!
//! Work in view space, after back faces are culled where that is exact and every polygon is
//! clipped at the near plane (what a projection needs); the 2D tests are on the clipped screen
//! polygons the painter fills, at the rasterizer's fixed-point precision, so "no overlap" is
//! exact: extents and the separating-axis test on 14-bit sub-pixel coordinates with i128
//! arithmetic (an edge that does not have the whole of its polygon on one side after snapping
//! is not used as an axis, which keeps the test conservative). Plane sides are the
//! error-bounded predicate of [`crate::order`]. Candidates Q come from a uniform grid over the
//! image instead of a scan of the list (only polygons whose boxes share a cell with P's can
//! fail tests 2 and 3), in list order. Pieces keep their face id; the cracks between pieces of
//! one polygon are closed before painting ([`crate::order::close_t_junctions`]).
//!
//! Cost: O(n log n) for the sort plus the pairs whose boxes and depth extents overlap, each
//! O(m) for m vertices, repeated after every reorder; O(n^2) at worst. Termination: each
//! polygon is moved at most once while marked, and splits are capped (4 per polygon plus 256):
//! past the cap, or if a cycle shows no plane cutting a polygon of it (only possible with
//! degenerate input), the polygons left are ordered by a BSP tree built from them (exact by
//! construction) and the `fallback` counter says so. Ties and degenerate input: polygons
//! edge-on to the eye cover no pixel centre and are left out; coplanar polygons pass test 4.

use std::cmp::Reverse;
use std::collections::BTreeSet;

use glam::I64Vec2;
use rayon::prelude::*;

use raster_core::raster::snap_point;
use raster_core::{ClipScratch, HiddenSurface, Plane, Rendered, Report, ScreenPolygon, Side, View};

use crate::bsp::{BspParams, BspTree};
use crate::order::{Class, Eye, PolygonPiece, close_t_junctions, ord_key};
use crate::paint::{Paint, paint};

/// Newell, Newell and Sancha's exact depth sort.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Newell {
    /// Painting strategy.
    pub paint: Paint,
}

/// Counters of one sort.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct NewellCounts {
    /// Polygons after culling and near-plane clipping.
    pub polygons: u64,
    /// Back faces culled.
    pub backfaces_culled: u64,
    /// Pairs that reached each test, in order: depth extents, x extents, y extents, P behind
    /// Q's plane, Q in front of P's plane, projections overlap.
    pub reached: [u64; 6],
    /// Pairs where P may obscure Q (every test failed).
    pub conflicts: u64,
    /// Polygons moved to the head of the list.
    pub reorders: u64,
    /// Polygons split.
    pub splits: u64,
    /// Cycles met (a marked polygon in conflict again).
    pub cycles: u64,
    /// Splits made to break a cycle.
    pub cycles_broken: u64,
    /// 1 when the rest of the list was ordered by a BSP tree (split cap or a degenerate cycle).
    pub fallback: u64,
    /// Polygons painted.
    pub painted: u64,
}

#[derive(Debug, Clone)]
struct Item {
    frag: PolygonPiece,
    snapped: Vec<I64Vec2>,
    bbox: [i64; 4],
    dmin: f64,
    dmax: f64,
    marked: bool,
    alive: bool,
    stack_pos: Option<usize>,
}

struct Sort<'a> {
    view: &'a View<'a>,
    planes: Vec<Plane>,
    eye_side: Vec<Side>,
    items: Vec<Item>,
    sorted: BTreeSet<(Reverse<u64>, u32)>,
    stack: Vec<u32>,
    grid: Grid,
    stamp: Vec<u32>,
    round: u32,
    c: NewellCounts,
}

/// A uniform grid of item boxes over the image.
struct Grid {
    nx: i64,
    ny: i64,
    cell_w: i64,
    cell_h: i64,
    cells: Vec<Vec<u32>>,
}

impl Grid {
    fn new(width: u32, height: u32, n: usize) -> Grid {
        let one = 1i64 << raster_core::SUBPIXEL_BITS;
        let side = ((n as f64).sqrt().ceil() as i64).clamp(1, 512);
        let (w, h) = (i64::from(width) * one, i64::from(height) * one);
        let cell_w = (w + side - 1) / side;
        let cell_h = (h + side - 1) / side;
        Grid {
            nx: side,
            ny: side,
            cell_w: cell_w.max(1),
            cell_h: cell_h.max(1),
            cells: vec![Vec::new(); (side * side) as usize],
        }
    }
    fn range(&self, bbox: &[i64; 4]) -> (i64, i64, i64, i64) {
        let cx = |x: i64| (x.div_euclid(self.cell_w)).clamp(0, self.nx - 1);
        let cy = |y: i64| (y.div_euclid(self.cell_h)).clamp(0, self.ny - 1);
        (cx(bbox[0]), cy(bbox[1]), cx(bbox[2]), cy(bbox[3]))
    }
    fn insert(&mut self, id: u32, bbox: &[i64; 4]) {
        let (x0, y0, x1, y1) = self.range(bbox);
        for y in y0..=y1 {
            for x in x0..=x1 {
                self.cells[(y * self.nx + x) as usize].push(id);
            }
        }
    }
}

/// The sign of the cross product `(b - a) x (c - a)`, exactly.
fn orient(a: I64Vec2, b: I64Vec2, c: I64Vec2) -> i8 {
    let v = i128::from(b.x - a.x) * i128::from(c.y - a.y)
        - i128::from(b.y - a.y) * i128::from(c.x - a.x);
    v.signum() as i8
}

/// True when an edge of `a` is a separating axis of `a` and `b` (every vertex of `a` on one
/// side of it, every vertex of `b` on the other side or on it).
fn separated_by_edges(a: &[I64Vec2], b: &[I64Vec2]) -> bool {
    let n = a.len();
    'edges: for i in 0..n {
        let (u, v) = (a[i], a[(i + 1) % n]);
        if u == v {
            continue;
        }
        let mut side = 0i8;
        for &w in a {
            let o = orient(u, v, w);
            if o != 0 {
                if side == 0 {
                    side = o;
                } else if o != side {
                    continue 'edges;
                }
            }
        }
        if side != 0 && b.iter().all(|&w| orient(u, v, w) != side) {
            return true;
        }
    }
    false
}

/// True when the interiors of (nearly) convex fixed-point polygons `a` and `b` may overlap.
#[must_use]
pub fn projections_overlap(a: &[I64Vec2], b: &[I64Vec2]) -> bool {
    !(separated_by_edges(a, b) || separated_by_edges(b, a))
}

impl<'a> Sort<'a> {
    fn new(view: &'a View<'a>) -> Sort<'a> {
        let polys = view.polygons();
        let cull = view.backface_cullable();
        let faces = view.scene().faces();
        let near_plane = Plane::axis(2, -view.camera().near());
        let mut c = NewellCounts::default();
        let mut planes = Vec::new();
        let mut eye_side = Vec::new();
        let mut frags = Vec::new();
        for p in polys {
            let Some(plane) = p.plane() else { continue };
            let side = view.anchor_facing(plane.anchor);
            if side == Side::On {
                continue;
            }
            if side == Side::Back && cull[faces[p.face as usize].object as usize] {
                c.backfaces_culled += 1;
                continue;
            }
            let src = planes.len() as u32;
            planes.push(plane);
            eye_side.push(side);
            let frag = PolygonPiece {
                scale: p.scale(),
                thickness: plane.thickness,
                poly: p,
                source: src,
            };
            // Keep what lies at or beyond the near plane (z <= -near).
            match frag.classify(&near_plane) {
                Class::Front => {}
                Class::Back | Class::On => frags.push(frag),
                Class::Spanning => frags.extend(frag.split(&near_plane).1),
            }
        }
        let mut sort = Sort {
            view,
            planes,
            eye_side,
            items: Vec::new(),
            sorted: BTreeSet::new(),
            stack: Vec::new(),
            grid: Grid::new(view.width(), view.height(), frags.len()),
            stamp: Vec::new(),
            round: 0,
            c,
        };
        let items: Vec<Option<Item>> = frags
            .into_par_iter()
            .map_init(ClipScratch::default, |s, f| sort.item(f, s))
            .collect();
        for it in items.into_iter().flatten() {
            sort.add(it);
        }
        sort.c.polygons = sort.items.len() as u64;
        sort
    }

    /// The item of a view-space fragment, or None when nothing of it is in the view.
    fn item(&self, frag: PolygonPiece, scratch: &mut ClipScratch) -> Option<Item> {
        let sp = self.view.screen_polygon(&frag.poly, scratch)?;
        let snapped: Vec<I64Vec2> = sp.screen.iter().map(|&p| snap_point(p)).collect();
        let mut bbox = [i64::MAX, i64::MAX, i64::MIN, i64::MIN];
        for p in &snapped {
            bbox = [
                bbox[0].min(p.x),
                bbox[1].min(p.y),
                bbox[2].max(p.x),
                bbox[3].max(p.y),
            ];
        }
        let (dmin, dmax) = frag
            .poly
            .points
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), p| {
                (a.min(-p.z), b.max(-p.z))
            });
        Some(Item {
            frag,
            snapped,
            bbox,
            dmin,
            dmax,
            marked: false,
            alive: true,
            stack_pos: None,
        })
    }

    fn add(&mut self, it: Item) {
        let id = self.items.len() as u32;
        self.grid.insert(id, &it.bbox);
        self.sorted.insert((Reverse(ord_key(it.dmax)), id));
        self.items.push(it);
        self.stamp.push(0);
    }

    /// Removes item `i` from the list (stack or sorted set). Every polygon moved to the head
    /// after `i` was moved because of a conflict with `i` or with one moved after it: those go
    /// back into the sorted list, unmarked, so that the moved polygons always form a chain in
    /// which each was moved for a conflict with the one before (a cycle found on it is real).
    fn remove(&mut self, i: u32) {
        let it = &mut self.items[i as usize];
        it.alive = false;
        if let Some(pos) = it.stack_pos.take() {
            for k in pos + 1..self.stack.len() {
                let j = self.stack[k];
                let jt = &mut self.items[j as usize];
                jt.stack_pos = None;
                jt.marked = false;
                self.sorted.insert((Reverse(ord_key(jt.dmax)), j));
            }
            self.stack.truncate(pos);
        } else {
            self.sorted
                .remove(&(Reverse(ord_key(self.items[i as usize].dmax)), i));
        }
    }

    /// No vertex of `x` on side `avoid` of `y`'s plane.
    fn none_on(&self, x: u32, y: u32, avoid: Side) -> bool {
        let (fx, fy) = (&self.items[x as usize].frag, &self.items[y as usize].frag);
        let plane = &self.planes[fy.source as usize];
        let slack = fx.slack();
        fx.poly
            .points
            .iter()
            .all(|&p| plane.side_within(p, slack) != avoid)
    }

    /// Every vertex of `x` on the far side of `y`'s plane (from the eye) or on it.
    fn behind(&self, x: u32, y: u32) -> bool {
        let eye = self.eye_side[self.items[y as usize].frag.source as usize];
        self.none_on(x, y, eye)
    }

    /// Every vertex of `x` on the eye's side of `y`'s plane or on it.
    fn in_front(&self, x: u32, y: u32) -> bool {
        let eye = self.eye_side[self.items[y as usize].frag.source as usize];
        self.none_on(x, y, eye.flip())
    }

    /// True when `y`'s plane cuts `x`.
    fn spans(&self, x: u32, y: u32) -> bool {
        let (fx, fy) = (&self.items[x as usize].frag, &self.items[y as usize].frag);
        fx.classify(&self.planes[fy.source as usize]) == Class::Spanning
    }

    /// The test sequence: true when `p` may obscure `q` (every test failed).
    fn may_obscure(&mut self, p: u32, q: u32) -> bool {
        let (a, b) = (&self.items[p as usize], &self.items[q as usize]);
        self.c.reached[0] += 1;
        if a.dmin >= b.dmax {
            return false;
        }
        self.c.reached[1] += 1;
        if a.bbox[2] <= b.bbox[0] || b.bbox[2] <= a.bbox[0] {
            return false;
        }
        self.c.reached[2] += 1;
        if a.bbox[3] <= b.bbox[1] || b.bbox[3] <= a.bbox[1] {
            return false;
        }
        self.c.reached[3] += 1;
        if self.behind(p, q) {
            return false;
        }
        self.c.reached[4] += 1;
        if self.in_front(q, p) {
            return false;
        }
        self.c.reached[5] += 1;
        let (a, b) = (&self.items[p as usize], &self.items[q as usize]);
        if !projections_overlap(&a.snapped, &b.snapped) {
            return false;
        }
        self.c.conflicts += 1;
        true
    }

    /// The live items whose grid cells meet `p`'s, in list order.
    fn candidates(&mut self, p: u32) -> Vec<u32> {
        self.round = self.round.wrapping_add(1);
        if self.round == 0 {
            self.stamp.iter_mut().for_each(|s| *s = 0);
            self.round = 1;
        }
        let (x0, y0, x1, y1) = self.grid.range(&self.items[p as usize].bbox);
        let mut out = Vec::new();
        for y in y0..=y1 {
            for x in x0..=x1 {
                for &q in &self.grid.cells[(y * self.grid.nx + x) as usize] {
                    if q != p
                        && self.items[q as usize].alive
                        && self.stamp[q as usize] != self.round
                    {
                        self.stamp[q as usize] = self.round;
                        out.push(q);
                    }
                }
            }
        }
        let items = &self.items;
        out.sort_by_key(|&q| {
            let it = &items[q as usize];
            match it.stack_pos {
                Some(pos) => (0, Reverse(pos as u64), 0, q),
                None => (1, Reverse(0), u64::MAX - ord_key(it.dmax), q),
            }
        });
        out
    }

    /// Splits item `x` by the plane of item `by`; the pieces go into the sorted list.
    fn split(&mut self, x: u32, by: u32) {
        let plane = self.planes[self.items[by as usize].frag.source as usize];
        let frag = self.items[x as usize].frag.clone();
        self.remove(x);
        self.c.splits += 1;
        let (f, b) = frag.split(&plane);
        let mut scratch = ClipScratch::default();
        for piece in [f, b].into_iter().flatten() {
            if let Some(it) = self.item(piece, &mut scratch) {
                self.add(it);
            }
        }
    }

    /// The split that breaks the conflict of `p` with `q`: a polygon of the pair, or of the
    /// chain of marked polygons from `q` to the head when `q` is marked (a cycle: each may
    /// obscure the next, and `p` may obscure `q`), that another's plane cuts; None when no
    /// plane cuts any of them (a cycle of convex polygons without one is impossible: a conflict
    /// where neither plane cuts the other polygon is a definite occlusion, and polygons that no
    /// plane of the set cuts have a BSP order without splits).
    fn choose_split(&self, p: u32, q: u32) -> Option<(u32, u32)> {
        if self.spans(q, p) {
            return Some((q, p));
        }
        if self.spans(p, q) {
            return Some((p, q));
        }
        let pos = self.items[q as usize].stack_pos?;
        let chain: Vec<u32> = self.stack[pos..].to_vec();
        // Consecutive pairs first (the conflicts of the cycle), then any pair of it.
        let mut pairs: Vec<(u32, u32)> = chain.windows(2).map(|w| (w[0], w[1])).collect();
        for (i, &a) in chain.iter().enumerate() {
            for &b in chain.iter().skip(i + 2) {
                pairs.push((a, b));
            }
        }
        pairs.into_iter().find_map(|(a, b)| {
            if self.spans(b, a) {
                Some((b, a))
            } else if self.spans(a, b) {
                Some((a, b))
            } else {
                None
            }
        })
    }

    /// Runs the sort: the fragments back to front.
    fn run(mut self) -> (Vec<PolygonPiece>, NewellCounts) {
        let n0 = self.items.len() as u64;
        let split_cap = 4 * n0 + 256;
        let step_cap = 8 * (n0 + split_cap) + 1024;
        let mut steps = 0u64;
        let mut out: Vec<PolygonPiece> = Vec::with_capacity(self.items.len());
        loop {
            let p = match self.stack.last() {
                Some(&p) => p,
                None => match self.sorted.first() {
                    Some(&(_, p)) => p,
                    None => break,
                },
            };
            steps += 1;
            if steps > step_cap || self.c.splits > split_cap {
                self.fallback(&mut out);
                break;
            }
            let cands = self.candidates(p);
            let conflict = cands.into_iter().find(|&q| self.may_obscure(p, q));
            let Some(q) = conflict else {
                self.remove(p);
                out.push(self.items[p as usize].frag.clone());
                continue;
            };
            let qi = &self.items[q as usize];
            if !qi.marked && (self.behind(q, p) || self.in_front(p, q)) {
                self.sorted.remove(&(Reverse(ord_key(qi.dmax)), q));
                let pos = self.stack.len();
                let qi = &mut self.items[q as usize];
                qi.marked = true;
                qi.stack_pos = Some(pos);
                self.stack.push(q);
                self.c.reorders += 1;
                continue;
            }
            let cycle = self.items[q as usize].marked;
            self.c.cycles += u64::from(cycle);
            match self.choose_split(p, q) {
                Some((x, by)) => {
                    self.c.cycles_broken += u64::from(cycle);
                    self.split(x, by);
                }
                None => {
                    self.fallback(&mut out);
                    break;
                }
            }
        }
        (out, self.c)
    }

    /// Orders every live item by a BSP tree of them (view space) and appends them.
    fn fallback(&mut self, out: &mut Vec<PolygonPiece>) {
        self.c.fallback = 1;
        let live: Vec<PolygonPiece> = self
            .items
            .iter()
            .filter(|it| it.alive)
            .map(|it| it.frag.clone())
            .collect();
        let tree = BspTree::build(live, &self.planes, &BspParams::default());
        let eye = Eye::view_space(self.view);
        out.extend(
            tree.order(&eye)
                .into_iter()
                .map(|i| tree.fragments()[i as usize].clone()),
        );
    }
}

impl Newell {
    /// The fragments in back-to-front order (view space) and the counters.
    #[must_use]
    pub fn order(view: &View<'_>) -> (Vec<PolygonPiece>, NewellCounts) {
        Sort::new(view).run()
    }
}

impl HiddenSurface for Newell {
    fn name(&self) -> &'static str {
        "newell"
    }

    fn render(&self, view: &View<'_>) -> Rendered {
        let (mut frags, mut c) = Newell::order(view);
        close_t_junctions(&mut frags);
        let polys: Vec<ScreenPolygon> = frags
            .par_iter()
            .map_init(ClipScratch::default, |s, f| view.screen_polygon(&f.poly, s))
            .flatten()
            .collect();
        let (visible, pc) = paint(view, &polys, self.paint);
        c.painted = pc.polygons;
        let mut report = Report::default();
        report.add("polygons", c.polygons);
        report.add("backfaces_culled", c.backfaces_culled);
        for (name, v) in [
            "reached_depth",
            "reached_x",
            "reached_y",
            "reached_p_behind_q",
            "reached_q_in_front_of_p",
            "reached_overlap",
        ]
        .into_iter()
        .zip(c.reached)
        {
            report.add(name, v);
        }
        report.add("conflicts", c.conflicts);
        report.add("reorders", c.reorders);
        report.add("splits", c.splits);
        report.add("cycles", c.cycles);
        report.add("cycles_broken", c.cycles_broken);
        report.add(Report::FALLBACK, c.fallback);
        pc.report(&mut report);
        Rendered { visible, report }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sq(x0: i64, y0: i64, s: i64) -> Vec<I64Vec2> {
        vec![
            I64Vec2::new(x0, y0),
            I64Vec2::new(x0 + s, y0),
            I64Vec2::new(x0 + s, y0 + s),
            I64Vec2::new(x0, y0 + s),
        ]
    }

    #[test]
    fn projections_overlap_exactly() {
        assert!(projections_overlap(&sq(0, 0, 10), &sq(5, 5, 10)));
        // Touching along an edge or at a corner is no overlap.
        assert!(!projections_overlap(&sq(0, 0, 10), &sq(10, 0, 10)));
        assert!(!projections_overlap(&sq(0, 0, 10), &sq(10, 10, 10)));
        // Boxes overlap, triangles do not: the diagonal separates them.
        let a = vec![I64Vec2::new(0, 0), I64Vec2::new(10, 0), I64Vec2::new(0, 10)];
        let b = vec![
            I64Vec2::new(10, 1),
            I64Vec2::new(10, 10),
            I64Vec2::new(1, 10),
        ];
        assert!(!projections_overlap(&a, &b));
        let b = vec![
            I64Vec2::new(4, 4),
            I64Vec2::new(10, 10),
            I64Vec2::new(1, 10),
        ];
        assert!(projections_overlap(&a, &b));
    }

    #[test]
    fn the_cyclic_overlap_is_broken_by_splitting() {
        let shot = testkit::scenes::cyclic_overlap(96, 96);
        let view = shot.view().unwrap();
        let (_, c) = Newell::order(&view);
        // No order of the three sticks exists: only splitting resolves them.
        assert!(c.splits >= 1 && c.reorders >= 1, "{c:?}");
        assert_eq!(c.fallback, 0, "{c:?}");
    }

    #[test]
    fn interpenetrating_faces_are_split() {
        let shot = testkit::scenes::interpenetrating_boxes(2, 96, 96);
        let view = shot.view().unwrap();
        let (_, c) = Newell::order(&view);
        assert!(c.splits > 0 && c.cycles_broken > 0, "{c:?}");
        assert_eq!(c.fallback, 0, "{c:?}");
    }
}
