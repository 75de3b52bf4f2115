//! Binary space-partitioning trees (Fuchs, Kedem and Naylor 1980, "On visible surface
//! generation by a priori tree structures"): built once from the scene's polygons, traversed
//! back to front or front to back from any viewpoint.
//!
//! Each node holds a splitting plane, the polygons lying in it, and the subtrees of what is
//! in front of it and behind it; a polygon that spans the plane is split in two
//! ([`raster_core::Polygon::split`], canonical crossing points), its pieces keeping their face
//! id. The splitter of each node comes from [`BspParams`]: the first polygon, a seeded random
//! one, or the best of a sample of candidates by fewest splits, fewest splits with balance as
//! tie-break (as Quake's `qbsp` does) or a weighted sum of splits and imbalance. Traversal
//! from an eye visits the subtree on the far side of each plane, then the plane's polygons,
//! then the near side: a valid priority order for every viewpoint, so painting it is exact.
//! Cost: building is O(k n) per level for k candidates (O(k n log n) for balanced trees,
//! O(k n^2) at worst), traversal O(m) for m fragments. Ties and degenerate input: sides are
//! decided with the error-bounded predicate of [`crate::order`] (a vertex within the rounding
//! of split points is on the plane); an eye on a node's plane sees its polygons edge-on, and
//! either order of its subtrees is valid; zero-area polygons are not in the scene's polygon
//! list and zero-area pieces are dropped. Build and traversal are iterative (no recursion
//! depth limit), and the build is deterministic whatever the thread count.

use std::time::{Duration, Instant};

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;

use raster_core::{HiddenSurface, Plane, Rendered, Side, View};

use crate::order::{
    Class, Eye, PolygonPiece, Sources, bounds, classify, close_t_junctions, paint_world,
};
use crate::paint::Paint;

/// How a node's splitting plane is chosen.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Splitter {
    /// The first polygon of the node's list (Fuchs, Kedem and Naylor's simplest choice).
    First,
    /// A polygon drawn at random, seeded (the same tree for the same seed).
    Random {
        /// Seed.
        seed: u64,
    },
    /// The candidate whose plane splits the fewest polygons.
    FewestSplits,
    /// Fewest splits, ties broken by the smaller difference of the two sides' sizes (Quake's
    /// `qbsp` heuristic).
    FewestSplitsBalanced,
    /// The candidate minimising `split_weight * splits + balance_weight * |front - back|`.
    Weighted {
        /// Weight of a split.
        split_weight: f64,
        /// Weight of one polygon of imbalance.
        balance_weight: f64,
    },
}

/// Parameters of a BSP build.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BspParams {
    /// The splitter heuristic.
    pub splitter: Splitter,
    /// Candidates scored per node by the scoring heuristics (all of the node's polygons
    /// when it has no more; an even sample of them otherwise).
    pub candidates: usize,
    /// Polygons each candidate is scored against (all of the node's when it has no more; an
    /// even sample otherwise): the score is an estimate on large nodes, exact on small ones.
    pub sample: usize,
}

impl Default for BspParams {
    fn default() -> Self {
        BspParams::BALANCE_WEIGHTED
    }
}

impl BspParams {
    /// The first polygon.
    pub const FIRST: BspParams = BspParams {
        splitter: Splitter::First,
        candidates: 1,
        sample: 1,
    };
    /// A seeded random polygon (seed 1).
    pub const RANDOM: BspParams = BspParams {
        splitter: Splitter::Random { seed: 1 },
        candidates: 1,
        sample: 1,
    };
    /// Fewest splits among 16 candidates.
    pub const FEWEST_SPLITS: BspParams = BspParams {
        splitter: Splitter::FewestSplits,
        candidates: 16,
        sample: 256,
    };
    /// Fewest splits, balance as tie-break, among 16 candidates.
    pub const FEWEST_SPLITS_BALANCED: BspParams = BspParams {
        splitter: Splitter::FewestSplitsBalanced,
        candidates: 16,
        sample: 256,
    };
    /// `8 splits + |front - back|` among 16 candidates (the default: the fewest fragments and
    /// the shallowest trees of the scoring presets on meshes).
    pub const BALANCE_WEIGHTED: BspParams = BspParams {
        splitter: Splitter::Weighted {
            split_weight: 8.0,
            balance_weight: 1.0,
        },
        candidates: 16,
        sample: 256,
    };

    /// Every preset with its name.
    pub const PRESETS: [(&'static str, BspParams); 5] = [
        ("first", BspParams::FIRST),
        ("random", BspParams::RANDOM),
        ("fewest-splits", BspParams::FEWEST_SPLITS),
        ("fewest-splits-balanced", BspParams::FEWEST_SPLITS_BALANCED),
        ("balance-weighted", BspParams::BALANCE_WEIGHTED),
    ];
}

/// Statistics of a built tree.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct BspStats {
    /// Polygons the tree was built from.
    pub polygons: u64,
    /// Nodes.
    pub nodes: u64,
    /// Largest depth of a node (the root has depth 1).
    pub depth: u64,
    /// Polygons stored in the tree (pieces included).
    pub fragments: u64,
    /// Polygons split.
    pub splits: u64,
    /// Build time.
    pub build_time: Duration,
}

impl BspStats {
    /// Splits per input polygon.
    #[must_use]
    pub fn splits_per_polygon(&self) -> f64 {
        self.splits as f64 / (self.polygons.max(1)) as f64
    }
}

const NONE: u32 = u32::MAX;

#[derive(Debug, Clone)]
struct Node {
    plane: Plane,
    /// Fragments in the plane: `fragments[on.0..on.1]`.
    on: (u32, u32),
    front: u32,
    back: u32,
}

/// A BSP tree of fragments.
#[derive(Debug, Clone)]
pub struct BspTree {
    nodes: Vec<Node>,
    pub(crate) fragments: Vec<PolygonPiece>,
    stats: BspStats,
}

/// A node whose contents break the tree's invariant ([`BspTree::validate`]).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error(
    "BSP node {node}: fragment {fragment} (face {face}) is {found:?} of its plane, expected {expected}"
)]
pub struct BspInvalid {
    /// Node index.
    pub node: usize,
    /// PolygonPiece index.
    pub fragment: usize,
    /// Its face.
    pub face: u32,
    /// Where it lies.
    pub found: Class,
    /// Where it should lie.
    pub expected: &'static str,
}

struct Task {
    frags: Vec<PolygonPiece>,
    parent: u32,
    is_front: bool,
    depth: u64,
    path: u64,
}

/// A subtree built on its own (node and fragment indices local to it).
struct Subtree {
    nodes: Vec<Node>,
    fragments: Vec<PolygonPiece>,
    splits: u64,
    depth: u64,
}

/// Subtrees with more polygons than this on both sides are built in parallel.
const PARALLEL_SUBTREE: usize = 2048;

struct BuildCtx<'a> {
    planes: &'a [Plane],
    params: &'a BspParams,
    bounds: (glam::DVec3, glam::DVec3),
}

impl BuildCtx<'_> {
    /// Builds the subtree of `frags` (at depth `depth`, `path` seeding random choices): an
    /// explicit work list, and the two sides of a node built in parallel (and grafted) where
    /// both are large. Deterministic: the shape depends only on the input.
    fn subtree(&self, frags: Vec<PolygonPiece>, depth: u64, path: u64) -> Subtree {
        let mut t = Subtree {
            nodes: Vec::new(),
            fragments: Vec::new(),
            splits: 0,
            depth: 0,
        };
        let mut tasks = vec![Task {
            frags,
            parent: NONE,
            is_front: false,
            depth,
            path,
        }];
        while let Some(task) = tasks.pop() {
            if task.frags.is_empty() {
                continue;
            }
            let (plane, on, front, back, splits) = self.partition(task.frags, task.path);
            t.splits += splits;
            let first = t.fragments.len() as u32;
            t.fragments.extend(on);
            let id = t.nodes.len() as u32;
            t.nodes.push(Node {
                plane,
                on: (first, t.fragments.len() as u32),
                front: NONE,
                back: NONE,
            });
            if task.parent != NONE {
                let p = &mut t.nodes[task.parent as usize];
                if task.is_front {
                    p.front = id;
                } else {
                    p.back = id;
                }
            }
            t.depth = t.depth.max(task.depth);
            let (fp, bp) = (
                task.path.wrapping_mul(2),
                task.path.wrapping_mul(2).wrapping_add(1),
            );
            if front.len() > PARALLEL_SUBTREE && back.len() > PARALLEL_SUBTREE {
                let d = task.depth + 1;
                let (f, b) =
                    rayon::join(|| self.subtree(front, d, fp), || self.subtree(back, d, bp));
                for (sub, is_front) in [(f, true), (b, false)] {
                    let (no, fo) = (t.nodes.len() as u32, t.fragments.len() as u32);
                    let shift = |i: u32| if i == NONE { NONE } else { i + no };
                    t.nodes.extend(sub.nodes.into_iter().map(|n| Node {
                        on: (n.on.0 + fo, n.on.1 + fo),
                        front: shift(n.front),
                        back: shift(n.back),
                        ..n
                    }));
                    t.fragments.extend(sub.fragments);
                    t.splits += sub.splits;
                    t.depth = t.depth.max(sub.depth);
                    if is_front {
                        t.nodes[id as usize].front = no;
                    } else {
                        t.nodes[id as usize].back = no;
                    }
                }
                continue;
            }
            tasks.push(Task {
                frags: back,
                parent: id,
                is_front: false,
                depth: task.depth + 1,
                path: bp,
            });
            tasks.push(Task {
                frags: front,
                parent: id,
                is_front: true,
                depth: task.depth + 1,
                path: fp,
            });
        }
        t
    }

    /// Chooses the splitter of `frags` and sorts them: its plane, the fragments in it, in
    /// front and behind (pieces of spanning ones included), and the number split.
    #[allow(clippy::type_complexity)]
    fn partition(
        &self,
        frags: Vec<PolygonPiece>,
        path: u64,
    ) -> (
        Plane,
        Vec<PolygonPiece>,
        Vec<PolygonPiece>,
        Vec<PolygonPiece>,
        u64,
    ) {
        let (lo, hi) = self.bounds;
        let s = choose(&frags, self.planes, self.params, path, self.bounds);
        let plane = self.planes[frags[s].source as usize];
        let bound = plane.distance_error_bound(lo, hi);
        let classes: Vec<Class> = if frags.len() > 4096 {
            frags
                .par_iter()
                .map(|f| f.classify_filtered(&plane, bound))
                .collect()
        } else {
            frags
                .iter()
                .map(|f| f.classify_filtered(&plane, bound))
                .collect()
        };
        let (mut front, mut back, mut on) = (Vec::new(), Vec::new(), Vec::new());
        let mut spanning = Vec::new();
        for (i, (f, c)) in frags.into_iter().zip(classes).enumerate() {
            // The splitter lies in its own plane (its slack covers its thickness); forced,
            // so that every node takes at least one polygon and the build ends.
            let c = if i == s { Class::On } else { c };
            match c {
                Class::Front => front.push(f),
                Class::Back => back.push(f),
                Class::On => on.push(f),
                Class::Spanning => spanning.push(f),
            }
        }
        let splits = spanning.len() as u64;
        let pieces: Vec<(Option<PolygonPiece>, Option<PolygonPiece>)> = if spanning.len() > 1024 {
            spanning.par_iter().map(|f| f.split(&plane)).collect()
        } else {
            spanning.iter().map(|f| f.split(&plane)).collect()
        };
        for (f, b) in pieces {
            front.extend(f);
            back.extend(b);
        }
        (plane, on, front, back, splits)
    }
}

impl BspTree {
    /// Builds the tree of `fragments`, whose planes are `planes[fragment.source]`.
    #[must_use]
    pub fn build(fragments: Vec<PolygonPiece>, planes: &[Plane], params: &BspParams) -> BspTree {
        let mut tree = BspTree::build_open(fragments, planes, params);
        let start = Instant::now();
        close_t_junctions(&mut tree.fragments);
        tree.stats.build_time += start.elapsed();
        tree
    }

    /// [`BspTree::build`] without closing the T-junctions between pieces (for trees whose
    /// fragments are closed together with others', as the octree's leaves).
    pub(crate) fn build_open(
        fragments: Vec<PolygonPiece>,
        planes: &[Plane],
        params: &BspParams,
    ) -> BspTree {
        let start = Instant::now();
        let ctx = BuildCtx {
            planes,
            params,
            bounds: bounds(&fragments),
        };
        let polygons = fragments.len() as u64;
        let sub = ctx.subtree(fragments, 1, 1);
        let mut tree = BspTree {
            nodes: sub.nodes,
            fragments: sub.fragments,
            stats: BspStats {
                polygons,
                splits: sub.splits,
                depth: sub.depth,
                ..BspStats::default()
            },
        };
        tree.stats.nodes = tree.nodes.len() as u64;
        tree.stats.fragments = tree.fragments.len() as u64;
        tree.stats.build_time = start.elapsed();
        tree
    }

    /// Builds the tree of a scene's source polygons.
    #[must_use]
    pub fn of_sources(sources: &Sources, params: &BspParams) -> BspTree {
        BspTree::build(sources.fragments(), &sources.planes, params)
    }

    /// The statistics.
    #[must_use]
    pub fn stats(&self) -> &BspStats {
        &self.stats
    }

    /// The stored fragments (index them with [`BspTree::order`]).
    #[must_use]
    pub fn fragments(&self) -> &[PolygonPiece] {
        &self.fragments
    }

    /// The fragments in front-to-back order from `eye` (the near side of each plane first).
    #[must_use]
    pub fn order_front_to_back(&self, eye: &Eye) -> Vec<u32> {
        let mut o = self.order(eye);
        o.reverse();
        o
    }

    /// The fragments in back-to-front order from `eye`.
    #[must_use]
    pub fn order(&self, eye: &Eye) -> Vec<u32> {
        let mut out = Vec::with_capacity(self.fragments.len());
        if self.nodes.is_empty() {
            return out;
        }
        enum Step {
            Visit(u32),
            Emit(u32),
        }
        let mut stack = vec![Step::Visit(0)];
        while let Some(step) = stack.pop() {
            match step {
                Step::Emit(n) => {
                    let (a, b) = self.nodes[n as usize].on;
                    out.extend(a..b);
                }
                Step::Visit(n) => {
                    let node = &self.nodes[n as usize];
                    // Far side first: pushed last.
                    let (near, far) = match eye.side(&node.plane) {
                        Side::Back => (node.back, node.front),
                        Side::Front | Side::On => (node.front, node.back),
                    };
                    if near != NONE {
                        stack.push(Step::Visit(near));
                    }
                    stack.push(Step::Emit(n));
                    if far != NONE {
                        stack.push(Step::Visit(far));
                    }
                }
            }
        }
        out
    }

    /// Checks the invariant: every fragment of a node's front subtree lies in front of its
    /// plane or on it, of its back subtree behind or on it, and the node's own in it.
    ///
    /// # Errors
    /// The first node and fragment that break it.
    pub fn validate(&self) -> Result<(), BspInvalid> {
        for (n, node) in self.nodes.iter().enumerate() {
            for i in node.on.0..node.on.1 {
                let f = &self.fragments[i as usize];
                let c = f.classify(&node.plane);
                if c != Class::On {
                    return Err(self.invalid(n, i, c, "in the plane"));
                }
            }
            for (child, bad, expected) in [
                (node.front, Class::Back, "in front or on"),
                (node.back, Class::Front, "behind or on"),
            ] {
                for i in self.subtree_fragments(child) {
                    let c = classify(
                        &self.fragments[i as usize].poly.points,
                        &node.plane,
                        self.fragments[i as usize].slack(),
                    );
                    if c == bad || c == Class::Spanning {
                        return Err(self.invalid(n, i, c, expected));
                    }
                }
            }
        }
        Ok(())
    }

    fn invalid(&self, node: usize, i: u32, found: Class, expected: &'static str) -> BspInvalid {
        BspInvalid {
            node,
            fragment: i as usize,
            face: self.fragments[i as usize].poly.face,
            found,
            expected,
        }
    }

    fn subtree_fragments(&self, root: u32) -> Vec<u32> {
        let mut out = Vec::new();
        let mut stack = vec![root];
        while let Some(n) = stack.pop() {
            if n == NONE {
                continue;
            }
            let node = &self.nodes[n as usize];
            out.extend(node.on.0..node.on.1);
            stack.push(node.front);
            stack.push(node.back);
        }
        out
    }
}

/// Index of the splitter of `frags`.
fn choose(
    frags: &[PolygonPiece],
    planes: &[Plane],
    params: &BspParams,
    path: u64,
    (lo, hi): (glam::DVec3, glam::DVec3),
) -> usize {
    let n = frags.len();
    let k = params.candidates.max(1);
    match params.splitter {
        Splitter::First => 0,
        Splitter::Random { seed } => {
            let mut rng =
                ChaCha8Rng::seed_from_u64(seed ^ path.wrapping_mul(0x9E37_79B9_7F4A_7C15));
            rng.random_range(0..n)
        }
        _ if n == 1 => 0,
        s => {
            let cands: Vec<usize> = if n <= k {
                (0..n).collect()
            } else {
                (0..k).map(|i| i * n / k).collect()
            };
            let m = params.sample.max(1).min(n);
            let score = |c: usize| -> (f64, u64) {
                let plane = &planes[frags[c].source as usize];
                let bound = plane.distance_error_bound(lo, hi);
                let (mut fr, mut bk, mut sp) = (0u64, 0u64, 0u64);
                for f in (0..m).map(|i| &frags[i * n / m]) {
                    match f.classify_filtered(plane, bound) {
                        Class::Front => fr += 1,
                        Class::Back => bk += 1,
                        Class::Spanning => sp += 1,
                        Class::On => {}
                    }
                }
                let imbalance = fr.abs_diff(bk);
                match s {
                    Splitter::FewestSplits => (sp as f64, 0),
                    Splitter::FewestSplitsBalanced => (sp as f64, imbalance),
                    Splitter::Weighted {
                        split_weight,
                        balance_weight,
                    } => (
                        split_weight * sp as f64 + balance_weight * imbalance as f64,
                        0,
                    ),
                    Splitter::First | Splitter::Random { .. } => unreachable!("handled above"),
                }
            };
            let scores: Vec<(f64, u64)> = if m * cands.len() > 65536 {
                cands.par_iter().map(|&c| score(c)).collect()
            } else {
                cands.iter().map(|&c| score(c)).collect()
            };
            let mut best = 0;
            for i in 1..cands.len() {
                let (a, b) = (scores[i], scores[best]);
                if a.0 < b.0 || (a.0 == b.0 && a.1 < b.1) {
                    best = i;
                }
            }
            cands[best]
        }
    }
}

/// The BSP-tree method: builds the tree of the scene's polygons, then paints its order from
/// the view's eye. [`BspTree`] is the tree to keep for many views.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Bsp {
    /// Build parameters.
    pub params: BspParams,
    /// Painting strategy.
    pub paint: Paint,
}

impl Bsp {
    /// Renders `view` with a tree built before (from `sources` of the same scene).
    #[must_use]
    pub fn render_with(&self, view: &View<'_>, sources: &Sources, tree: &BspTree) -> Rendered {
        let order: Vec<&PolygonPiece> = tree
            .order(&Eye::world(view))
            .into_iter()
            .map(|i| &tree.fragments()[i as usize])
            .collect();
        let s = tree.stats();
        paint_world(
            view,
            &order,
            sources,
            self.paint,
            &[
                ("polygons", s.polygons),
                ("nodes", s.nodes),
                ("depth", s.depth),
                ("fragments", s.fragments),
                ("splits", s.splits),
                ("build_us", s.build_time.as_micros() as u64),
            ],
        )
    }
}

impl HiddenSurface for Bsp {
    fn name(&self) -> &'static str {
        "bsp"
    }

    fn render(&self, view: &View<'_>) -> Rendered {
        let sources = Sources::new(view.scene());
        let tree = BspTree::of_sources(&sources, &self.params);
        self.render_with(view, &sources, &tree)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_preset_builds_a_valid_tree_of_the_cornell_box() {
        let shot = testkit::scenes::cornell_box(64, 64);
        let sources = Sources::new(&shot.scene);
        for (name, p) in BspParams::PRESETS {
            let t = BspTree::of_sources(&sources, &p);
            t.validate().unwrap_or_else(|e| panic!("{name}: {e}"));
            let s = t.stats();
            assert!(
                s.fragments >= s.polygons && s.fragments <= s.polygons + s.splits,
                "{name}: {s:?}"
            );
            assert!(s.nodes >= 1 && s.depth >= 1, "{name}");
        }
    }

    #[test]
    fn the_order_covers_every_fragment_once_from_any_eye() {
        let shot = testkit::scenes::interpenetrating_boxes(3, 64, 64);
        let sources = Sources::new(&shot.scene);
        let t = BspTree::of_sources(&sources, &BspParams::default());
        t.validate().unwrap();
        assert!(t.stats().splits > 0, "interpenetrating faces must be split");
        for eye in [
            Eye::Point(glam::DVec3::new(3.0, 2.0, 9.0)),
            Eye::Point(glam::DVec3::new(-5.0, -1.0, -7.0)),
            Eye::Direction(glam::DVec3::new(0.3, -0.2, 1.0)),
        ] {
            let mut o = t.order(&eye);
            o.sort_unstable();
            assert_eq!(o, (0..t.fragments().len() as u32).collect::<Vec<_>>());
        }
    }

    /// The worked example of a BSP tree as the textbooks draw it (Fuchs, Kedem and Naylor
    /// 1980; Foley, van Dam, Feiner and Hughes, section 15.5.2), in plan view: five walls
    /// standing on the ground, wall 3 the root, whose plane splits wall 5 into 5a (in front)
    /// and 5b (behind). Built with the first-polygon splitter from the list 3, 1, 2, 4, 5,
    /// the tree is 3 (front: 1, front: 2, front: 5a; back: 4, front: 5b), and the
    /// back-to-front orders from five eyes, worked out by hand from the rule "the far side
    /// of the plane, the plane's polygons, the near side", are these.
    #[test]
    fn the_worked_example_paints_in_the_orders_worked_by_hand() {
        use glam::{DVec3, Vec3};
        let mut b = raster_core::SceneBuilder::new();
        let m = b.material(raster_core::Material::default());
        // (label, x0, z0, x1, z1): a wall from (x0, z0) to (x1, z1), 0 <= y <= 1, wound
        // (x0, 0, z0), (x1, 0, z1), (x1, 1, z1), (x0, 1, z0): its normal is (z0 - z1, 0, x1 - x0)
        // normalised.
        let walls = [
            ("3", -3.0, 0.0, 1.0, 0.0),   // z = 0, normal +z
            ("1", -2.0, 3.0, -2.0, 1.0),  // x = -2, normal +x
            ("2", 2.0, 2.0, 0.0, 2.0),    // z = 2, normal -z
            ("4", -2.0, -2.0, 1.0, -2.0), // z = -2, normal +z
            ("5", 2.0, -1.5, 2.0, 1.0),   // x = 2, normal -x: crosses z = 0 beside wall 3
        ];
        for &(_, x0, z0, x1, z1) in &walls {
            let v = [
                b.position(Vec3::new(x0, 0.0, z0)),
                b.position(Vec3::new(x1, 0.0, z1)),
                b.position(Vec3::new(x1, 1.0, z1)),
                b.position(Vec3::new(x0, 1.0, z0)),
            ];
            b.face(&v, m);
        }
        let scene = b.build().unwrap();
        let sources = Sources::new(&scene);
        let normal = |k: usize| sources.planes[k].normal;
        assert!(normal(0).abs_diff_eq(DVec3::Z, 1e-12), "wall 3 faces +z");
        assert!(normal(4).abs_diff_eq(-DVec3::X, 1e-12), "wall 5 faces -x");
        let t = BspTree::of_sources(&sources, &BspParams::FIRST);
        t.validate().unwrap();
        assert_eq!((t.stats().splits, t.fragments().len()), (1, 6));
        let label = |i: u32| {
            let f = &t.fragments()[i as usize];
            let l = walls[f.poly.face as usize].0;
            if l == "5" {
                let z = f.poly.points.iter().map(|p| p.z).sum::<f64>();
                if z > 0.0 { "5a" } else { "5b" }
            } else {
                l
            }
        };
        for (eye, want) in [
            ([0.0, 0.5, 5.0], "4 5b 3 1 5a 2"),
            ([0.0, 0.5, -5.0], "1 2 5a 3 5b 4"),
            ([5.0, 0.5, 1.0], "4 5b 3 1 2 5a"),
            ([-5.0, 0.5, 1.0], "4 5b 3 2 5a 1"),
            ([0.0, 0.5, -1.0], "1 2 5a 3 4 5b"),
        ] {
            let eye = Eye::Point(DVec3::from(eye));
            let got: Vec<&str> = t.order(&eye).into_iter().map(label).collect();
            assert_eq!(got.join(" "), want, "back to front from {eye:?}");
            let mut front: Vec<&str> = t.order_front_to_back(&eye).into_iter().map(label).collect();
            front.reverse();
            assert_eq!(
                front.join(" "),
                want,
                "front to back from {eye:?}, reversed"
            );
        }
    }

    #[test]
    fn a_random_tree_is_the_same_for_the_same_seed() {
        let shot = testkit::scenes::random_triangles(5, 150, 64, 64);
        let sources = Sources::new(&shot.scene);
        let a = BspTree::of_sources(&sources, &BspParams::RANDOM);
        let b = BspTree::of_sources(&sources, &BspParams::RANDOM);
        assert_eq!(a.fragments(), b.fragments());
        let c = BspTree::of_sources(
            &sources,
            &BspParams {
                splitter: Splitter::Random { seed: 2 },
                candidates: 1,
                sample: 1,
            },
        );
        c.validate().unwrap();
    }
}
