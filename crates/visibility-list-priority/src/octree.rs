//! Octree list priority (after Meagher 1982 and the spatial-subdivision orderings of Fuchs,
//! Kedem and Naylor 1980): the scene's box is divided into eight octants by three planes
//! through its centre, recursively while a cell holds more than a few polygons; polygons that
//! span a cell's planes are split there, pieces keeping their face id. The three planes of a
//! cell form a small BSP tree (x, then y, then z), so visiting its octants from the far side
//! of each plane to the near side is a valid priority order from any viewpoint: far to near
//! for back to front, near to far for front to back. Inside each leaf cell the polygons are
//! ordered by a BSP tree of their own, built once with the octree, which makes the order
//! inside a cell correct whatever its polygons do (interpenetrate, overlap cyclically).
//!
//! Only cells that hold polygons are subdivided (no subdivision of empty space) and empty
//! octants are not stored. Cost: building is O(n d) for depth d plus the leaves' BSP trees;
//! traversal is O(cells + fragments). Ties and degenerate input: a polygon lying in a cell's
//! plane goes to the low side, which keeps the order valid (nothing on the far side can hide
//! it, it hides nothing on the near side that the near side's own order does not settle);
//! the eye exactly on a plane sees that plane edge-on, either order is valid; a piece's side
//! of a cell plane is exact (its stored vertices' coordinates against the plane's, without
//! the slack of [`crate::order`], which is of the source polygon's size and would let a piece
//! of a huge polygon sit "on" a plane it clears, in a cell beside its own); a cell stops dividing at the depth limit
//! (polygons sharing a vertex cannot all be separated), and its BSP tree orders what is left.

use std::time::{Duration, Instant};

use glam::DVec3;
use rayon::prelude::*;

use raster_core::{HiddenSurface, Plane, Rendered, View};

use crate::bsp::{BspParams, BspTree};
use crate::order::{Class, Eye, PolygonPiece, Sources, bounds, close_t_junctions, paint_world};
use crate::paint::Paint;

/// Parameters of an octree.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OctreeParams {
    /// A cell with at most this many polygons is a leaf.
    pub leaf_size: usize,
    /// Cells at this depth are leaves (the root has depth 0).
    pub max_depth: u32,
    /// The BSP trees of the leaves.
    pub leaf: BspParams,
}

impl Default for OctreeParams {
    fn default() -> Self {
        OctreeParams {
            leaf_size: 64,
            max_depth: 12,
            leaf: BspParams::default(),
        }
    }
}

impl OctreeParams {
    /// Parameters that make a scene of `polygons` polygons an octree of at least three
    /// levels wherever its polygons spread over their box (what verify runs, so that the
    /// octree is tested as an octree and not as the one BSP tree of a single leaf): a leaf
    /// size of `polygons / 64` (0 below 64 polygons: every cell that holds a polygon
    /// divides down to the depth limit) and a depth limit of 4, which bounds the cells at
    /// 8^4 however the polygons crowd.
    #[must_use]
    pub fn deep(polygons: usize) -> Self {
        OctreeParams {
            leaf_size: polygons / 64,
            max_depth: 4,
            ..OctreeParams::default()
        }
    }
}

/// Statistics of a built octree.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct OctreeStats {
    /// Polygons it was built from.
    pub polygons: u64,
    /// Cells (inner and leaves).
    pub cells: u64,
    /// Leaf cells.
    pub leaves: u64,
    /// Deepest leaf.
    pub depth: u64,
    /// Polygons split by cell planes.
    pub cell_splits: u64,
    /// Polygons split by the leaves' BSP trees.
    pub leaf_splits: u64,
    /// Fragments stored.
    pub fragments: u64,
    /// Build time.
    pub build_time: Duration,
}

const NONE: u32 = u32::MAX;

#[derive(Debug, Clone)]
enum Cell {
    Inner { centre: DVec3, children: [u32; 8] },
    Leaf { tree: u32 },
}

/// An octree of fragments with a BSP tree per leaf.
#[derive(Debug, Clone)]
pub struct OctreeTree {
    cells: Vec<Cell>,
    leaves: Vec<(BspTree, u32)>,
    fragments: Vec<PolygonPiece>,
    stats: OctreeStats,
}

impl OctreeTree {
    /// Builds the octree of `fragments` (planes `planes[fragment.source]`).
    #[must_use]
    pub fn build(
        fragments: Vec<PolygonPiece>,
        planes: &[Plane],
        params: &OctreeParams,
    ) -> OctreeTree {
        let start = Instant::now();
        let mut stats = OctreeStats {
            polygons: fragments.len() as u64,
            ..OctreeStats::default()
        };
        let (lo, hi) = bounds(&fragments);
        let mut cells = Vec::new();
        let mut leaf_lists: Vec<Vec<PolygonPiece>> = Vec::new();
        // (fragments, lo, hi, depth, parent, octant)
        let mut tasks = vec![(fragments, lo, hi, 0u32, NONE, 0usize)];
        while let Some((frags, lo, hi, depth, parent, octant)) = tasks.pop() {
            let id = cells.len() as u32;
            if parent != NONE
                && let Cell::Inner { children, .. } = &mut cells[parent as usize]
            {
                children[octant] = id;
            }
            stats.depth = stats.depth.max(u64::from(depth));
            if frags.len() <= params.leaf_size || depth >= params.max_depth {
                cells.push(Cell::Leaf {
                    tree: leaf_lists.len() as u32,
                });
                leaf_lists.push(frags);
                continue;
            }
            let centre = (lo + hi) * 0.5;
            cells.push(Cell::Inner {
                centre,
                children: [NONE; 8],
            });
            let mut parts: Vec<(usize, Vec<PolygonPiece>)> = vec![(0, frags)];
            for axis in 0..3 {
                let plane = Plane::axis(axis, centre[axis]);
                let bit = 4 >> axis;
                let mut next = Vec::new();
                for (code, list) in parts {
                    let (mut low, mut high) = (Vec::new(), Vec::new());
                    for f in list {
                        // Exact sides of the stored vertices, without the pieces' slack: a
                        // cell's order holds for the geometry as it is painted, and a slack
                        // of the source polygon's size (1e4 for a triangle 1e20 across) would
                        // put a piece 2.5 above a plane on it, in a cell beside its own.
                        match Class::of_sides(f.poly.points.iter().map(|&p| plane.side(p))) {
                            Class::Back | Class::On => low.push(f),
                            Class::Front => high.push(f),
                            Class::Spanning => {
                                stats.cell_splits += 1;
                                let (fr, bk) = f.split(&plane);
                                high.extend(fr);
                                low.extend(bk);
                            }
                        }
                    }
                    next.push((code, low));
                    next.push((code | bit, high));
                }
                parts = next;
            }
            for (code, list) in parts.into_iter().rev() {
                if list.is_empty() {
                    continue;
                }
                let mut clo = lo;
                let mut chi = hi;
                for axis in 0..3 {
                    if code & (4 >> axis) != 0 {
                        clo[axis] = centre[axis];
                    } else {
                        chi[axis] = centre[axis];
                    }
                }
                tasks.push((list, clo, chi, depth + 1, id, code));
            }
        }
        let trees: Vec<BspTree> = leaf_lists
            .into_par_iter()
            .map(|l| BspTree::build_open(l, planes, &params.leaf))
            .collect();
        let mut all = Vec::new();
        let mut leaves = Vec::with_capacity(trees.len());
        for mut t in trees {
            stats.leaf_splits += t.stats().splits;
            let offset = all.len() as u32;
            all.append(&mut t.fragments);
            leaves.push((t, offset));
        }
        close_t_junctions(&mut all);
        stats.cells = cells.len() as u64;
        stats.leaves = leaves.len() as u64;
        stats.fragments = all.len() as u64;
        stats.build_time = start.elapsed();
        OctreeTree {
            cells,
            leaves,
            fragments: all,
            stats,
        }
    }

    /// The octree of a scene's source polygons.
    #[must_use]
    pub fn of_sources(sources: &Sources, params: &OctreeParams) -> OctreeTree {
        OctreeTree::build(sources.fragments(), &sources.planes, params)
    }

    /// The statistics.
    #[must_use]
    pub fn stats(&self) -> &OctreeStats {
        &self.stats
    }

    /// The stored fragments (index them with [`OctreeTree::order`]).
    #[must_use]
    pub fn fragments(&self) -> &[PolygonPiece] {
        &self.fragments
    }

    /// The fragments in back-to-front order from `eye`.
    #[must_use]
    pub fn order(&self, eye: &Eye) -> Vec<u32> {
        let mut out = Vec::with_capacity(self.fragments.len());
        if self.cells.is_empty() {
            return out;
        }
        let mut stack = vec![0u32];
        while let Some(c) = stack.pop() {
            match &self.cells[c as usize] {
                Cell::Leaf { tree } => {
                    let (t, offset) = &self.leaves[*tree as usize];
                    out.extend(t.order(eye).into_iter().map(|i| i + offset));
                }
                Cell::Inner { centre, children } => {
                    // Octant bits (x, y, z as 4, 2, 1) of the eye's side of each plane.
                    let mut near = 0usize;
                    for axis in 0..3 {
                        let high = match *eye {
                            Eye::Point(p) => p[axis] > centre[axis],
                            Eye::Direction(d) => d[axis] > 0.0,
                        };
                        if high {
                            near |= 4 >> axis;
                        }
                    }
                    let far = !near & 7;
                    // Visit far ^ 0 first: pushed last.
                    for i in (0..8).rev() {
                        let child = children[far ^ i];
                        if child != NONE {
                            stack.push(child);
                        }
                    }
                }
            }
        }
        out
    }
}

/// The octree method: builds the octree of the scene's polygons, then paints its order from
/// the view's eye ([`OctreeTree`] is the structure to keep for many views).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Octree {
    /// Build parameters.
    pub params: OctreeParams,
    /// Painting strategy.
    pub paint: Paint,
}

impl Octree {
    /// Renders `view` with an octree built before (from `sources` of the same scene).
    #[must_use]
    pub fn render_with(&self, view: &View<'_>, sources: &Sources, tree: &OctreeTree) -> Rendered {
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
                ("cells", s.cells),
                ("leaves", s.leaves),
                ("depth", s.depth),
                ("cell_splits", s.cell_splits),
                ("leaf_splits", s.leaf_splits),
                ("fragments", s.fragments),
                ("build_us", s.build_time.as_micros() as u64),
            ],
        )
    }
}

impl HiddenSurface for Octree {
    fn name(&self) -> &'static str {
        "octree"
    }

    fn render(&self, view: &View<'_>) -> Rendered {
        let sources = Sources::new(view.scene());
        let tree = OctreeTree::of_sources(&sources, &self.params);
        self.render_with(view, &sources, &tree)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// With [`OctreeParams::deep`] every scene of the suite is an octree of at least three
    /// levels and eight leaves, and paints the visible set of ray casting.
    #[test]
    fn deep_params_make_every_suite_scene_an_octree() {
        for case in testkit::scenes::suite(48, 36) {
            let sources = Sources::new(&case.shot.scene);
            let params = OctreeParams::deep(sources.polygons.len());
            let tree = OctreeTree::of_sources(&sources, &params);
            let s = tree.stats();
            assert!(s.depth >= 2 && s.leaves >= 8, "{}: {s:?}", case.name);
            let view = case.shot.view().unwrap();
            let octree = Octree {
                params,
                ..Octree::default()
            };
            let got = octree.render_with(&view, &sources, &tree);
            let reference = visibility_image_free_reference(&view);
            let c = got.visible.compare(&reference, &view);
            assert_eq!(c.mismatches, 0, "{}", case.name);
        }
    }

    /// Ray casting's visible set without depending on visibility-image (the list-priority
    /// crate may not): the view's BVH, one ray per pixel centre.
    fn visibility_image_free_reference(view: &View<'_>) -> raster_core::VisibleSet {
        let (w, h) = (view.width(), view.height());
        let (near, far) = (view.camera().near(), view.camera().far());
        let mut ids = raster_core::Buffer::new(w, h, raster_core::BACKGROUND);
        let mut depth = raster_core::Buffer::new(w, h, f32::INFINITY);
        for y in 0..h {
            for x in 0..w {
                let (o, d) = view.pixel_ray(x, y);
                if let Some(hit) = view.bvh().closest_hit(o, d, near, far) {
                    raster_core::Framebuffer::set(&mut ids, x, y, hit.face);
                    raster_core::Framebuffer::set(&mut depth, x, y, hit.t as f32);
                }
            }
        }
        raster_core::VisibleSet::from_parts(ids, depth).unwrap()
    }

    /// Regression (stress's coordinate cases): a triangle 1e20 to 3e38 across at z = 0 and an
    /// ordinary one at z = -5 behind it, the octree forced to divide. With the pieces' slack
    /// (of their source's size) in the cell splits the big triangle's pieces sat "on" the
    /// z planes below them, in the cells of the small triangle, which then painted over them
    /// (555 of 16384 pixels wrong); the cell splits are exact now.
    #[test]
    fn cells_far_from_the_origin_keep_their_order() {
        for huge in [1e20f32, 1e30, 3e38] {
            let shot = testkit::stress::extreme_triangles(huge, 1e30, 128, 128);
            let sources = Sources::new(&shot.scene);
            let params = OctreeParams::deep(sources.polygons.len());
            let tree = OctreeTree::of_sources(&sources, &params);
            assert!(tree.stats().depth >= 4, "{:?}", tree.stats());
            let view = shot.view().unwrap();
            let octree = Octree {
                params,
                ..Octree::default()
            };
            let got = octree.render_with(&view, &sources, &tree).visible;
            let c = got.compare(&visibility_image_free_reference(&view), &view);
            assert_eq!(c.mismatches, 0, "{huge}");
        }
    }

    #[test]
    fn the_octree_subdivides_only_where_there_are_polygons() {
        let shot = testkit::scenes::random_triangles(3, 300, 64, 64);
        let sources = Sources::new(&shot.scene);
        let t = OctreeTree::of_sources(&sources, &OctreeParams::default());
        let s = t.stats();
        assert!(s.leaves > 1 && s.cells > s.leaves, "{s:?}");
        // Every leaf holds something: empty octants are not stored.
        assert!(t.leaves.iter().all(|(l, _)| l.stats().polygons > 0));
        let mut o = t.order(&Eye::Point(DVec3::new(0.0, 0.0, 10.0)));
        o.sort_unstable();
        assert_eq!(o, (0..t.fragments().len() as u32).collect::<Vec<_>>());
    }
}
