//! Schumacker's list priority (Schumacker, Brand, Gilliland and Sharp 1969, "Study for
//! applying computer-generated images to visual simulation", as described by Sutherland,
//! Sproull and Schumacker 1974): the scene falls into clusters that planes separate; the
//! order of the clusters from a viewpoint comes from the tree of separating planes (the side
//! away from the eye first), and inside a cluster a priority fixed once for all viewpoints
//! orders its faces, where the geometry allows one.
//!
//! Clusters are found automatically: first the connected parts of the meshes (faces sharing
//! an edge); then, for each set of clusters, a plane that leaves every cluster whole on one
//! side and some on each (candidates: the clusters' own face planes, and the planes of their
//! bounding boxes' faces), the most balanced one; where no such plane exists, the largest
//! cluster of the set is broken into its faces and the search goes on. A set of single faces
//! with no separating plane cannot be clustered: [`Clusters::build`] says so
//! ([`ClusterError`]), and the method's domain ([`Requirement::SeparableClusters`]) keeps it
//! off such scenes (interpenetrating objects, cyclic overlap).
//!
//! The fixed priority of a cluster: with back faces culled (a closed, outward object beyond
//! the near plane, [`View::backface_cullable`]), face A can hide face B only if B reaches
//! behind A's plane and A reaches in front of B's (the ray through A enters A's back half
//! space, and must still be in B's front half space); so "B before A" is drawn as an edge
//! where both hold, and a topological order of that graph, if it has no cycle, is a priority
//! valid from every viewpoint that culls. A convex object has no edges at all. Where the graph
//! has a cycle, the cluster is too large for the O(n^2) pair test, is not a whole closed
//! object, or the view cannot cull it, the cluster is ordered by a BSP tree of its own
//! (built once, lazily for views that need it). Cost: O(c k n) to find the separating planes
//! for c clusters and k candidates, O(n^2) per fixed-priority cluster, O(c + n) per view.
//! Ties and degenerate input: sides are the error-bounded predicate of [`crate::order`]; a
//! cluster lying in a separating plane may go to either side (it hides nothing across it and
//! nothing across it hides it from the other side), which is how a room's walls separate from
//! what is inside; an eye in a separating plane sees it edge-on, and either order is valid.

use std::cmp::Reverse;
use std::collections::BinaryHeap;
use std::sync::OnceLock;
use std::time::{Duration, Instant};

use glam::DVec3;
use rayon::prelude::*;

use raster_core::{Domain, HiddenSurface, Plane, Rendered, Report, Requirement, Scene, Side, View};

use crate::bsp::{BspParams, BspTree};
use crate::order::{Class, Eye, PolygonPiece, Sources, paint_world};
use crate::paint::Paint;

/// Clusters larger than this are not broken into faces in the search for separating planes.
pub const BREAK_LIMIT: usize = 4096;
/// Clusters larger than this get no fixed priority (the pair test is quadratic).
pub const FIXED_LIMIT: usize = 2048;
/// Candidate planes tried per set of clusters.
const CANDIDATES: usize = 512;

/// The scene cannot be put into clusters that planes separate.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error(
    "no plane separates {clusters} clusters ({polygons} polygons) without cutting one: the scene \
     cannot be clustered for Schumacker's list priority"
)]
pub struct ClusterError {
    /// Clusters in the set that could not be separated.
    pub clusters: usize,
    /// Their polygons.
    pub polygons: usize,
}

#[derive(Debug)]
struct Cluster {
    /// Source polygon indices.
    sources: Vec<u32>,
    /// The object, when the cluster is exactly one closed, outward object.
    object: Option<u32>,
    /// A back-to-front priority valid from every viewpoint that culls back faces.
    fixed: Option<Vec<u32>>,
    /// Edges of the priority graph behind `fixed` (pairs of faces that can hide one another).
    priority_edges: u64,
    /// Its BSP tree (built when a view needs it).
    bsp: OnceLock<BspTree>,
}

#[derive(Debug, Clone)]
enum SepNode {
    Split { plane: Plane, front: u32, back: u32 },
    Leaf { cluster: u32 },
}

/// Statistics of a clustering.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct ClusterStats {
    /// Connected parts found first.
    pub components: u64,
    /// Final clusters.
    pub clusters: u64,
    /// Clusters broken into faces.
    pub broken: u64,
    /// Separating planes.
    pub planes: u64,
    /// Clusters with a fixed priority.
    pub fixed: u64,
    /// Edges in the priority graphs of those clusters ("B before A": pairs of faces one of
    /// which can hide the other from some viewpoint): 0 for convex solids.
    pub priority_edges: u64,
    /// Build time (microseconds).
    pub build_us: u64,
}

/// A scene's clusters, their separating planes and priorities.
#[derive(Debug)]
pub struct Clusters {
    sources: Sources,
    whole: Vec<PolygonPiece>,
    clusters: Vec<Cluster>,
    nodes: Vec<SepNode>,
    stats: ClusterStats,
}

/// Where a whole cluster lies against a plane.
fn cluster_class(
    whole: &[PolygonPiece],
    members: &[u32],
    bbox: (DVec3, DVec3),
    plane: &Plane,
) -> Class {
    // The box first: every corner strictly on one side puts every vertex there.
    let bound = plane.distance_error_bound(bbox.0, bbox.1);
    let slack = members
        .iter()
        .map(|&s| whole[s as usize].slack())
        .fold(0.0, f64::max);
    let e = bound + slack;
    let (lo, hi) = bbox;
    let mut pos = 0;
    let mut neg = 0;
    for k in 0..8 {
        let c = DVec3::new(
            if k & 1 == 0 { lo.x } else { hi.x },
            if k & 2 == 0 { lo.y } else { hi.y },
            if k & 4 == 0 { lo.z } else { hi.z },
        );
        let d = plane.distance(c);
        pos += i32::from(d > e);
        neg += i32::from(d < -e);
    }
    if pos == 8 {
        return Class::Front;
    }
    if neg == 8 {
        return Class::Back;
    }
    Class::join(
        members
            .iter()
            .map(|&s| whole[s as usize].classify_filtered(plane, bound)),
    )
}

fn bbox_of(whole: &[PolygonPiece], members: &[u32]) -> (DVec3, DVec3) {
    members
        .iter()
        .flat_map(|&s| whole[s as usize].poly.points.iter())
        .fold((DVec3::INFINITY, DVec3::NEG_INFINITY), |(lo, hi), &p| {
            (lo.min(p), hi.max(p))
        })
}

/// The connected parts of the scene's polygons (faces sharing an edge), each a sorted list of
/// source indices, in order of their first source.
fn components(scene: &Scene, sources: &Sources) -> Vec<Vec<u32>> {
    let n = scene.face_count();
    let mut parent: Vec<u32> = (0..n as u32).collect();
    fn find(parent: &mut [u32], mut x: u32) -> u32 {
        while parent[x as usize] != x {
            parent[x as usize] = parent[parent[x as usize] as usize];
            x = parent[x as usize];
        }
        x
    }
    let edges = scene.edges();
    for e in 0..edges.len() as u32 {
        let faces = edges.faces(e);
        for w in faces.windows(2) {
            let (a, b) = (find(&mut parent, w[0].face), find(&mut parent, w[1].face));
            if a != b {
                parent[a.max(b) as usize] = a.min(b);
            }
        }
    }
    let mut index = vec![u32::MAX; n];
    let mut out: Vec<Vec<u32>> = Vec::new();
    for (s, p) in sources.polygons.iter().enumerate() {
        let root = find(&mut parent, p.face) as usize;
        if index[root] == u32::MAX {
            index[root] = out.len() as u32;
            out.push(Vec::new());
        }
        out[index[root] as usize].push(s as u32);
    }
    out
}

/// The fixed back-to-front priority of a closed, outward cluster, if its graph has no cycle,
/// with the number of edges in the graph.
fn fixed_priority(
    whole: &[PolygonPiece],
    planes: &[Plane],
    members: &[u32],
) -> Option<(Vec<u32>, u64)> {
    let n = members.len();
    // reaches[i][j] sides: does polygon i reach strictly behind / in front of j's plane?
    let side_reach = |i: usize, j: usize| -> (bool, bool) {
        let f = &whole[members[i] as usize];
        let plane = &planes[members[j] as usize];
        let slack = f.slack();
        let (mut behind, mut front) = (false, false);
        for &p in &f.poly.points {
            match plane.side_within(p, slack) {
                Side::Back => behind = true,
                Side::Front => front = true,
                Side::On => {}
            }
        }
        (behind, front)
    };
    let edges: Vec<Vec<u32>> = (0..n)
        .into_par_iter()
        .map(|a| {
            // Edges b -> a (b before a): b reaches behind a's plane, a in front of b's.
            (0..n)
                .filter(|&b| b != a && side_reach(b, a).0 && side_reach(a, b).1)
                .map(|b| b as u32)
                .collect()
        })
        .collect();
    // Kahn's algorithm, smallest index first (deterministic).
    let mut indegree: Vec<u32> = edges.iter().map(|e| e.len() as u32).collect();
    let mut succ: Vec<Vec<u32>> = vec![Vec::new(); n];
    for (a, preds) in edges.iter().enumerate() {
        for &b in preds {
            succ[b as usize].push(a as u32);
        }
    }
    let mut ready: BinaryHeap<Reverse<u32>> = (0..n as u32)
        .filter(|&i| indegree[i as usize] == 0)
        .map(Reverse)
        .collect();
    let mut order = Vec::with_capacity(n);
    while let Some(Reverse(i)) = ready.pop() {
        order.push(members[i as usize]);
        for &a in &succ[i as usize] {
            indegree[a as usize] -= 1;
            if indegree[a as usize] == 0 {
                ready.push(Reverse(a));
            }
        }
    }
    let edge_count = edges.iter().map(|e| e.len() as u64).sum();
    (order.len() == n).then_some((order, edge_count))
}

impl Clusters {
    /// Clusters the polygons of `scene`.
    ///
    /// # Errors
    /// [`ClusterError`] when a set of faces has no plane separating them.
    pub fn build(scene: &Scene) -> Result<Clusters, ClusterError> {
        let start = Instant::now();
        let sources = Sources::new(scene);
        let whole = sources.fragments();
        let comps = components(scene, &sources);
        let mut stats = ClusterStats {
            components: comps.len() as u64,
            ..ClusterStats::default()
        };
        let mut lists: Vec<Vec<u32>> = comps;
        let mut nodes: Vec<SepNode> = Vec::new();
        // (cluster ids, parent node, is_front)
        let mut tasks: Vec<(Vec<u32>, u32, bool)> =
            vec![((0..lists.len() as u32).collect(), u32::MAX, false)];
        let mut boxes: Vec<(DVec3, DVec3)> = lists.iter().map(|l| bbox_of(&whole, l)).collect();
        while let Some((mut set, parent, is_front)) = tasks.pop() {
            let id = nodes.len() as u32;
            let link = |nodes: &mut Vec<SepNode>| {
                if let Some(SepNode::Split { front, back, .. }) = nodes.get_mut(parent as usize) {
                    if is_front {
                        *front = id;
                    } else {
                        *back = id;
                    }
                }
            };
            if set.len() == 1 {
                nodes.push(SepNode::Leaf { cluster: set[0] });
                link(&mut nodes);
                continue;
            }
            let found = loop {
                if let Some(split) = separate(&whole, &sources.planes, &lists, &boxes, &set) {
                    break split;
                }
                // Break the largest breakable cluster into single faces.
                let Some(&big) = set
                    .iter()
                    .filter(|&&c| {
                        let n = lists[c as usize].len();
                        n > 1 && n <= BREAK_LIMIT
                    })
                    .max_by_key(|&&c| (lists[c as usize].len(), Reverse(c)))
                else {
                    return Err(ClusterError {
                        clusters: set.len(),
                        polygons: set.iter().map(|&c| lists[c as usize].len()).sum(),
                    });
                };
                stats.broken += 1;
                let members = std::mem::take(&mut lists[big as usize]);
                set.retain(|&c| c != big);
                lists[big as usize] = vec![members[0]];
                boxes[big as usize] = bbox_of(&whole, &lists[big as usize]);
                set.push(big);
                for &s in &members[1..] {
                    let c = lists.len() as u32;
                    lists.push(vec![s]);
                    boxes.push(bbox_of(&whole, &[s]));
                    set.push(c);
                }
                set.sort_unstable();
            };
            let (plane, front, back) = found;
            nodes.push(SepNode::Split {
                plane,
                front: u32::MAX,
                back: u32::MAX,
            });
            link(&mut nodes);
            stats.planes += 1;
            tasks.push((back, id, false));
            tasks.push((front, id, true));
        }
        let traits = scene.traits();
        let objects_of = |l: &[u32]| -> Option<u32> {
            let o = sources.objects[l[0] as usize];
            let all = sources.objects.iter().filter(|&&x| x == o).count();
            (traits.outward_objects[o as usize]
                && all == l.len()
                && l.iter().all(|&s| sources.objects[s as usize] == o))
            .then_some(o)
        };
        let clusters: Vec<Cluster> = lists
            .par_iter()
            .map(|l| {
                let object = if l.is_empty() { None } else { objects_of(l) };
                let (fixed, priority_edges) = if l.len() == 1 {
                    (Some(l.clone()), 0)
                } else if object.is_some() && l.len() <= FIXED_LIMIT {
                    fixed_priority(&whole, &sources.planes, l)
                        .map_or((None, 0), |(order, e)| (Some(order), e))
                } else {
                    (None, 0)
                };
                // A cluster without a fixed priority needs its BSP tree in every view: built
                // now; one with a fixed priority only in views that cannot cull it.
                let bsp = OnceLock::new();
                if fixed.is_none() && l.len() > 1 {
                    let _ = bsp.set(cluster_bsp(&whole, &sources.planes, l));
                }
                Cluster {
                    sources: l.clone(),
                    object,
                    fixed,
                    priority_edges,
                    bsp,
                }
            })
            .collect();
        stats.clusters = clusters.iter().filter(|c| !c.sources.is_empty()).count() as u64;
        stats.fixed = clusters
            .iter()
            .filter(|c| c.fixed.is_some() && c.sources.len() > 1)
            .count() as u64;
        stats.priority_edges = clusters.iter().map(|c| c.priority_edges).sum();
        stats.build_us = Duration::as_micros(&start.elapsed()) as u64;
        Ok(Clusters {
            sources,
            whole,
            clusters,
            nodes,
            stats,
        })
    }

    /// The statistics.
    #[must_use]
    pub fn stats(&self) -> &ClusterStats {
        &self.stats
    }

    /// The sources the clusters were built from.
    #[must_use]
    pub fn sources(&self) -> &Sources {
        &self.sources
    }

    /// The fragments in back-to-front order for `view`, and how many clusters were ordered by
    /// their fixed priority and by a BSP tree.
    #[must_use]
    pub fn order(&self, view: &View<'_>) -> (Vec<&PolygonPiece>, u64, u64) {
        let eye = Eye::world(view);
        let cull = view.backface_cullable();
        let mut out = Vec::with_capacity(self.whole.len());
        let (mut fixed, mut bsp) = (0, 0);
        let mut stack = vec![0u32];
        if self.nodes.is_empty() {
            return (out, 0, 0);
        }
        while let Some(n) = stack.pop() {
            match &self.nodes[n as usize] {
                SepNode::Split { plane, front, back } => {
                    let (near, far) = match eye.side(plane) {
                        Side::Back => (*back, *front),
                        Side::Front | Side::On => (*front, *back),
                    };
                    stack.push(near);
                    stack.push(far);
                }
                SepNode::Leaf { cluster } => {
                    let c = &self.clusters[*cluster as usize];
                    let culls = c.sources.len() == 1
                        || c.object
                            .is_some_and(|o| cull.get(o as usize).copied().unwrap_or(false));
                    match (&c.fixed, culls) {
                        (Some(f), true) => {
                            fixed += 1;
                            out.extend(f.iter().map(|&s| &self.whole[s as usize]));
                        }
                        _ => {
                            bsp += 1;
                            let t = c.bsp.get_or_init(|| {
                                BspTree::build(
                                    c.sources
                                        .iter()
                                        .map(|&s| self.whole[s as usize].clone())
                                        .collect(),
                                    &self.sources.planes,
                                    &BspParams::default(),
                                )
                            });
                            out.extend(
                                t.order(&eye)
                                    .into_iter()
                                    .map(|i| &t.fragments()[i as usize]),
                            );
                        }
                    }
                }
            }
        }
        (out, fixed, bsp)
    }
}

/// The BSP tree of one cluster's polygons.
fn cluster_bsp(whole: &[PolygonPiece], planes: &[Plane], members: &[u32]) -> BspTree {
    BspTree::build(
        members.iter().map(|&s| whole[s as usize].clone()).collect(),
        planes,
        &BspParams::default(),
    )
}

/// The most balanced plane that leaves every cluster of `set` whole on one side, with the
/// clusters in front (or in it) and behind.
fn separate(
    whole: &[PolygonPiece],
    planes: &[Plane],
    lists: &[Vec<u32>],
    boxes: &[(DVec3, DVec3)],
    set: &[u32],
) -> Option<(Plane, Vec<u32>, Vec<u32>)> {
    let mut cands: Vec<Plane> = Vec::new();
    for &c in set {
        let (lo, hi) = boxes[c as usize];
        for axis in 0..3 {
            cands.push(Plane::axis(axis, lo[axis]));
            cands.push(Plane::axis(axis, hi[axis]));
        }
        let l = &lists[c as usize];
        let k = l.len().min(8);
        cands.extend((0..k).map(|i| planes[l[i * l.len() / k] as usize]));
    }
    if cands.len() > CANDIDATES {
        let n = cands.len();
        cands = (0..CANDIDATES).map(|i| cands[i * n / CANDIDATES]).collect();
    }
    let total: usize = set.iter().map(|&c| lists[c as usize].len()).sum();
    // Per candidate: the polygons on its front side, or None when it cuts a cluster or does
    // not separate. A cluster lying in the plane may go to either side: it joins the front
    // unless the front would be empty, and a set lying wholly in one plane is split in two
    // (coplanar polygons hide nothing of each other).
    let sides = |plane: &Plane| -> Option<(Vec<u32>, Vec<u32>)> {
        let (mut front, mut back, mut on) = (Vec::new(), Vec::new(), Vec::new());
        for &c in set {
            match cluster_class(whole, &lists[c as usize], boxes[c as usize], plane) {
                Class::Spanning => return None,
                Class::Back => back.push(c),
                Class::Front => front.push(c),
                Class::On => on.push(c),
            }
        }
        match (front.is_empty(), back.is_empty(), on.is_empty()) {
            (false, false, _) => front.extend(on),
            (true, false, false) => front = on,
            (false, true, false) => back = on,
            (true, true, false) => {
                back = on.split_off(on.len() / 2);
                front = on;
            }
            _ => return None,
        }
        (!front.is_empty() && !back.is_empty()).then_some((front, back))
    };
    let scored: Vec<Option<(usize, usize)>> = cands
        .par_iter()
        .enumerate()
        .map(|(i, plane)| {
            let (front, _) = sides(plane)?;
            let n: usize = front.iter().map(|&c| lists[c as usize].len()).sum();
            Some((n.abs_diff(total - n), i))
        })
        .collect();
    let (_, best) = scored.into_iter().flatten().min()?;
    let plane = cands[best];
    let (front, back) = sides(&plane)?;
    Some((plane, front, back))
}

/// Schumacker's list priority.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Schumacker {
    /// Painting strategy.
    pub paint: Paint,
}

impl Schumacker {
    /// Renders `view` with clusters built before (of the same scene).
    #[must_use]
    pub fn render_with(&self, view: &View<'_>, clusters: &Clusters) -> Rendered {
        let (order, fixed, bsp) = clusters.order(view);
        let s = clusters.stats();
        paint_world(
            view,
            &order,
            clusters.sources(),
            self.paint,
            &[
                ("components", s.components),
                ("clusters", s.clusters),
                ("clusters_broken", s.broken),
                ("separating_planes", s.planes),
                ("fixed_priority_clusters", s.fixed),
                ("fixed_priority_edges", s.priority_edges),
                ("clusters_by_fixed_priority", fixed),
                ("clusters_by_bsp", bsp),
                ("build_us", s.build_us),
            ],
        )
    }
}

impl HiddenSurface for Schumacker {
    fn name(&self) -> &'static str {
        "schumacker"
    }

    fn domain(&self) -> Domain {
        Domain(&[Requirement::SeparableClusters])
    }

    fn violation(&self, view: &View<'_>) -> Option<Requirement> {
        self.domain().violation_in(view).or_else(|| {
            Clusters::build(view.scene())
                .is_err()
                .then_some(Requirement::SeparableClusters)
        })
    }

    fn render(&self, view: &View<'_>) -> Rendered {
        match Clusters::build(view.scene()) {
            Ok(c) => self.render_with(view, &c),
            Err(_) => {
                // Outside the domain (`render_checked` refuses it): one BSP tree of
                // everything, still exact, but not Schumacker's method, and the report says
                // so.
                let mut r = crate::bsp::Bsp {
                    paint: self.paint,
                    ..crate::bsp::Bsp::default()
                }
                .render(view);
                r.report.add("clusters", 0);
                r.report.add(Report::FALLBACK, 1);
                r
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn separate_convex_solids_get_fixed_priorities_and_planes() {
        let shot = testkit::scenes::embedded("platonic_solids", 64, 64).unwrap();
        let scene = &shot.scene;
        let c = Clusters::build(scene).unwrap();
        let s = c.stats();
        // Each solid is one connected part and, apart, one cluster: no cluster is broken,
        // and the separating planes are the inner nodes of a binary tree over the clusters.
        let objects = scene.objects().len() as u64;
        assert_eq!(s.components, objects, "{s:?}");
        assert_eq!(s.clusters, objects, "{s:?}");
        assert_eq!(s.broken, 0, "{s:?}");
        assert_eq!(s.planes, s.clusters - 1, "{s:?}");
        // A convex solid whose faces are exactly planar has no edge in its priority graph
        // (no face reaches behind another's plane), so it gets a fixed priority. A solid
        // with a face that is not planar in f32 (the dodecahedron's pentagons, by a
        // rounding error) is triangles that bend: its graph has cycles and its cluster is
        // ordered by a BSP tree. Planarity decided exactly, here, by orient3d.
        let planar = |f: u32| {
            let p: Vec<DVec3> = scene
                .face_vertices(f)
                .iter()
                .map(|&i| scene.positions()[i as usize].as_dvec3())
                .collect();
            p[3..]
                .iter()
                .all(|&q| raster_core::predicates::orient3d(p[0], p[1], p[2], q) == 0.0)
        };
        let flat_solids = scene
            .objects()
            .iter()
            .filter(|o| (o.first_face..o.first_face + o.face_count).all(planar))
            .count() as u64;
        assert!(flat_solids < objects, "the case needs a bent solid");
        assert_eq!(s.fixed, flat_solids, "{s:?}");
        let view = shot.view().unwrap();
        let (_, fixed, bsp) = c.order(&view);
        assert_eq!((fixed, bsp), (flat_solids, objects - flat_solids));
    }

    #[test]
    fn concave_prisms_keep_one_fixed_priority_for_every_eye() {
        // Three non-convex closed prisms: each a cluster whose faces can hide one another
        // (edges in its priority graph), with an order that holds from every eye that culls.
        let base = testkit::scenes::concave_prisms(48, 48);
        let c = Clusters::build(&base.scene).unwrap();
        let s = c.stats();
        assert_eq!((s.clusters, s.fixed), (3, 3), "{s:?}");
        assert!(
            s.priority_edges >= 3,
            "a fixed priority with real edges: {s:?}"
        );
        // From eyes all round (and above, and level with the tops), the fixed orders paint
        // exactly the z-buffer's visible set.
        let mut eyes = Vec::new();
        for k in 0..12 {
            let a = f64::from(k) * std::f64::consts::TAU / 12.0 + 0.2;
            for (r, y) in [(9.0, 5.0), (7.0, 1.2), (4.0, 9.0)] {
                eyes.push([r * a.cos(), y, 1.0 + r * a.sin()]);
            }
        }
        for eye in eyes {
            let shot = testkit::scenes::concave_prisms_from(eye, 48, 48);
            let view = shot.view().unwrap();
            let (_, fixed, bsp) = c.order(&view);
            assert_eq!((fixed, bsp), (3, 0), "eye {eye:?}");
            let got = Schumacker::default().render(&view).visible;
            let want = visibility_image::ZBuffer::default().render(&view).visible;
            let d = got.compare(&want, &view);
            assert_eq!(d.mismatches, 0, "eye {eye:?}: {:?}", d.mismatch_positions);
        }
    }

    #[test]
    fn the_cornell_box_is_clustered_by_breaking_the_room_into_walls() {
        let shot = testkit::scenes::cornell_box(64, 64);
        let c = Clusters::build(&shot.scene).unwrap();
        assert!(c.stats().broken >= 1, "{:?}", c.stats());
    }

    #[test]
    fn interpenetrating_boxes_cannot_be_clustered() {
        let shot = testkit::scenes::interpenetrating_boxes(2, 64, 64);
        let e = Clusters::build(&shot.scene).unwrap_err();
        assert!(e.to_string().contains("cannot be clustered"), "{e}");
        let view = shot.view().unwrap();
        assert_eq!(
            Schumacker::default().violation(&view),
            Some(Requirement::SeparableClusters)
        );
        // Outside the domain it refuses; rendered anyway, it says it fell back to a BSP
        // tree (its result is not Schumacker's), and inside the domain it never does.
        assert!(Schumacker::default().render_checked(&view).is_err());
        assert!(Schumacker::default().render(&view).report.fell_back());
        let inside = testkit::scenes::embedded("platonic_solids", 64, 64).unwrap();
        let r = Schumacker::default().render(&inside.view().unwrap());
        assert!(!r.report.fell_back(), "{}", r.report);
    }
}
