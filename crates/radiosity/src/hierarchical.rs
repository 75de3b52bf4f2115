//! Hierarchical radiosity (Hanrahan, Salzman and Aupperle 1991): each input patch is the
//! root of a tree of elements (4-way subdivision of its triangle at the edge midpoints), and
//! light is exchanged over links between elements at whatever level the refinement oracle
//! accepts: a pair is linked where the estimated unoccluded form factor between them (the
//! larger of both directions), times the source's brightness relative to the brightest
//! patch (BF refinement, from a coarser first solution), is below `epsilon` (so treating
//! either as one element misplaces at most about `epsilon` of the brightest radiosity), or
//! where both are no larger than `min_area`;
//! otherwise the larger is subdivided and its children are linked in its place. A link
//! holds the ray-cast form factor: the mean, over `visibility_rays` stratified points of the
//! receiver, of the point-to-polygon form factor to the source where a ray to a point of
//! the source reaches.
//! The system is solved by gathering over links with push-pull (what an element gathers is
//! pushed down to its leaves, leaves' radiosities are pulled up area-weighted) until the
//! change of one sweep (the residual of the previous iterate, as for Jacobi iteration),
//! relative to the largest emission, is below the tolerance.
//!
//! Cost: O(n + l) memory for n elements and l links, l growing close to linearly in n for a
//! fixed `epsilon`; O(l) per iteration; refinement is serial and in patch order (the links'
//! visibility rays are cast in parallel afterwards), so the result is deterministic. Degenerate input: pairs facing away are never linked.

use glam::DVec3;
use raster_core::{Bvh, Scene};
use rayon::prelude::*;

use crate::form_factor::{point_to_polygon, triangle_points};
use crate::mesh::{Mesh, MeshOptions, Patch};

/// The refinement oracle and the visibility sampling.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Hierarchy {
    /// Largest unoccluded form factor a link may carry (both directions).
    pub epsilon: f64,
    /// Elements of this area or less are not subdivided.
    pub min_area: f64,
    /// Receiver points (and visibility rays) per link.
    pub visibility_rays: u32,
}

/// An element: a triangle of some patch's tree.
#[derive(Debug, Clone)]
struct Element {
    tri: [DVec3; 3],
    area: f64,
    normal: DVec3,
    centroid: DVec3,
    face: u32,
    children: Option<[u32; 4]>,
    /// Links this element gathers over: (source element, form factor).
    links: Vec<(u32, f32)>,
}

fn element(tri: [DVec3; 3], normal: DVec3, face: u32) -> Element {
    Element {
        tri,
        area: (tri[1] - tri[0]).cross(tri[2] - tri[0]).length() / 2.0,
        normal,
        centroid: (tri[0] + tri[1] + tri[2]) / 3.0,
        face,
        children: None,
        links: Vec::new(),
    }
}

/// The element trees of a scene and their links.
#[derive(Debug, Clone)]
pub struct Hierarchical {
    elements: Vec<Element>,
    roots: usize,
    /// Links in all.
    pub links: u64,
    /// Rays cast for links' visibility.
    pub rays: u64,
}

impl Hierarchical {
    /// Meshes `scene` into root patches (`mesh`), then refines every pair of roots that can
    /// exchange light.
    #[must_use]
    pub fn build(scene: &Scene, mesh: &MeshOptions, h: &Hierarchy) -> Self {
        Self::build_weighted(scene, mesh, h, None)
    }

    /// [`Hierarchical::build`] with brightness-weighted refinement (Hanrahan et al.'s
    /// BF refinement): a link from source `q` may carry a form factor up to `epsilon /
    /// brightness[root of q]`, `brightness` being each root patch's radiosity relative to
    /// the brightest (from a coarser solution), so links from dim patches stay coarse.
    #[must_use]
    pub fn build_weighted(
        scene: &Scene,
        mesh: &MeshOptions,
        h: &Hierarchy,
        brightness: Option<&[f64]>,
    ) -> Self {
        let base = Mesh::new(scene, mesh);
        let elements: Vec<Element> = (0..base.patches.len())
            .map(|p| {
                let pa: &Patch = &base.patches[p];
                element(base.corners(p), pa.normal, pa.face)
            })
            .collect();
        let bvh = base.patch_bvh();
        let roots = elements.len();
        let mut hr = Self {
            elements,
            roots,
            links: 0,
            rays: 0,
        };
        // Refinement decides on unoccluded estimates, so it runs first (serially, in patch
        // order); the links' visibility is then cast in parallel.
        let mut pending: Vec<(u32, u32, f64)> = Vec::new();
        for p in 0..roots as u32 {
            for q in 0..roots as u32 {
                if p != q {
                    let w = brightness.map_or(1.0, |b| b[q as usize].clamp(0.0, 1.0));
                    hr.refine(p, q, h, w, &mut pending);
                }
            }
        }
        let k = h.visibility_rays.max(1);
        let computed: Vec<(f64, u64)> = pending
            .par_iter()
            .map(|&(p, q, _)| hr.link_form_factor(p, q, k, &bvh))
            .collect();
        for (&(p, q, _), (f, rays)) in pending.iter().zip(computed) {
            hr.rays += rays;
            if f > 0.0 {
                hr.elements[p as usize].links.push((q, f as f32));
                hr.links += 1;
            }
        }
        hr
    }

    /// The face of each root patch.
    #[must_use]
    pub fn root_faces(&self) -> Vec<u32> {
        self.elements[..self.roots].iter().map(|e| e.face).collect()
    }

    /// Elements in all (every level).
    #[must_use]
    pub fn element_count(&self) -> usize {
        self.elements.len()
    }

    /// Leaves (what is displayed).
    #[must_use]
    pub fn leaf_count(&self) -> usize {
        self.elements
            .iter()
            .filter(|e| e.children.is_none())
            .count()
    }

    fn children(&mut self, i: u32) -> [u32; 4] {
        if let Some(c) = self.elements[i as usize].children {
            return c;
        }
        let e = &self.elements[i as usize];
        let (normal, face) = (e.normal, e.face);
        let [a, b, c] = e.tri;
        let (ab, bc, ca) = ((a + b) / 2.0, (b + c) / 2.0, (c + a) / 2.0);
        let first = self.elements.len() as u32;
        for t in [[a, ab, ca], [ab, b, bc], [ca, bc, c], [ab, bc, ca]] {
            self.elements.push(element(t, normal, face));
        }
        let ids = [first, first + 1, first + 2, first + 3];
        self.elements[i as usize].children = Some(ids);
        ids
    }

    /// Links receiver `p` to source `q`, subdividing the larger where the oracle says so.
    fn refine(&mut self, p: u32, q: u32, h: &Hierarchy, w: f64, out: &mut Vec<(u32, u32, f64)>) {
        let (ep, eq) = (&self.elements[p as usize], &self.elements[q as usize]);
        let facing = eq.tri.iter().any(|&c| ep.normal.dot(c - ep.centroid) > 0.0)
            && ep.tri.iter().any(|&c| eq.normal.dot(c - eq.centroid) > 0.0);
        if !facing {
            return;
        }
        let f_pq = point_to_polygon(ep.centroid, ep.normal, &eq.tri, Some(eq.normal));
        let f_qp = point_to_polygon(eq.centroid, eq.normal, &ep.tri, Some(ep.normal));
        if f_pq == 0.0 && f_qp == 0.0 {
            return;
        }
        let (ap, aq) = (ep.area, eq.area);
        let small = ap <= h.min_area && aq <= h.min_area;
        if f_pq.max(f_qp) * w < h.epsilon || small {
            if f_pq > 0.0 {
                out.push((p, q, f_pq));
            }
            return;
        }
        if ap >= aq && ap > h.min_area || aq <= h.min_area {
            for c in self.children(p) {
                self.refine(c, q, h, w, out);
            }
        } else {
            for c in self.children(q) {
                self.refine(p, c, h, w, out);
            }
        }
    }

    /// The form factor of the link from `q` to receiver `p`: at each of `k` stratified
    /// points of `p`, the point-to-polygon form factor to `q` where a ray to a point of `q`
    /// reaches; and the rays cast.
    fn link_form_factor(&self, p: u32, q: u32, k: u32, bvh: &Bvh) -> (f64, u64) {
        let (ep, eq) = (&self.elements[p as usize], &self.elements[q as usize]);
        let a = triangle_points(ep.tri, k);
        let b = triangle_points(eq.tri, k);
        let mut f = 0.0;
        let mut rays = 0u64;
        for (i, &x) in a.iter().enumerate() {
            let unoccluded = point_to_polygon(x, ep.normal, &eq.tri, Some(eq.normal));
            if unoccluded == 0.0 {
                continue;
            }
            // One ray per receiver point, to a source point paired in a scrambled order (so
            // the rays cross the gap in many directions).
            let y = b[(i * 7 + 3) % b.len()];
            let scale = x.abs().max(y.abs()).max_element();
            let (o, e) = (
                x + ep.normal * (scale * 1e-12),
                y + eq.normal * (scale * 1e-12),
            );
            rays += 1;
            if !bvh.occluded(o, e - o, 1e-9, 1.0 - 1e-9, None) {
                f += unoccluded;
            }
        }
        (f / a.len() as f64, rays)
    }

    /// Each element's root patch.
    #[must_use]
    pub fn roots_of_elements(&self) -> Vec<u32> {
        let mut root = vec![0u32; self.elements.len()];
        for r in 0..self.roots {
            let mut stack = vec![r as u32];
            while let Some(i) = stack.pop() {
                root[i as usize] = r as u32;
                if let Some(c) = self.elements[i as usize].children {
                    stack.extend(c);
                }
            }
        }
        root
    }

    /// The leaves' indices among the elements, in element order.
    #[must_use]
    pub fn leaves(&self) -> Vec<u32> {
        (0..self.elements.len() as u32)
            .filter(|&i| self.elements[i as usize].children.is_none())
            .collect()
    }

    /// Solves one channel: emission `e` per leaf (in [`Hierarchical::leaves`] order) and
    /// reflectance `rho` per root patch. Returns the radiosity of every leaf, the iterations
    /// and the final residual.
    #[must_use]
    pub fn solve(&self, e: &[f64], rho: &[f64], stop: crate::solve::Stop) -> (Vec<f64>, u64, f64) {
        let n = self.elements.len();
        let root = self.roots_of_elements();
        let leaves = self.leaves();
        let mut e_el = vec![0.0f64; n];
        for (k, &i) in leaves.iter().enumerate() {
            e_el[i as usize] = e[k];
        }
        let scale = e
            .iter()
            .fold(0.0f64, |m, &x| m.max(x.abs()))
            .max(f64::MIN_POSITIVE);
        let zero = vec![0.0f64; n];
        let mut b = vec![0.0f64; n];
        for r in 0..self.roots {
            self.push_pull(r as u32, 0.0, &zero, &e_el, &mut b);
        }
        let mut it = 0u64;
        loop {
            // Gather over links at every level.
            let gathered: Vec<f64> = self
                .elements
                .iter()
                .enumerate()
                .map(|(i, el)| {
                    rho[root[i] as usize]
                        * el.links
                            .iter()
                            .map(|&(q, f)| f64::from(f) * b[q as usize])
                            .sum::<f64>()
                })
                .collect();
            // Push down to the leaves, pull up area-weighted.
            let mut next = vec![0.0f64; n];
            for r in 0..self.roots {
                self.push_pull(r as u32, 0.0, &gathered, &e_el, &mut next);
            }
            let residual = next
                .iter()
                .zip(&b)
                .map(|(x, y)| (x - y).abs())
                .fold(0.0, f64::max)
                / scale;
            b = next;
            it += 1;
            if residual <= stop.tolerance || it >= u64::from(stop.max_iterations) {
                return (
                    leaves.iter().map(|&i| b[i as usize]).collect(),
                    it,
                    residual,
                );
            }
        }
    }

    fn push_pull(&self, i: u32, down: f64, gathered: &[f64], e: &[f64], out: &mut [f64]) -> f64 {
        let el = &self.elements[i as usize];
        let down = down + gathered[i as usize];
        let b = match el.children {
            None => e[i as usize] + down,
            Some(c) => {
                let mut sum = 0.0;
                let mut area = 0.0;
                for k in c {
                    let ck = &self.elements[k as usize];
                    sum += self.push_pull(k, down, gathered, e, out) * ck.area;
                    area += ck.area;
                }
                if area > 0.0 { sum / area } else { down }
            }
        };
        out[i as usize] = b;
        b
    }

    /// The leaves as a mesh (positions shared by their bits), in element order, and each
    /// leaf's root patch index.
    #[must_use]
    pub fn leaf_mesh(&self) -> (Mesh, Vec<u32>) {
        let mut mesh = Mesh::default();
        let mut index: std::collections::HashMap<[u64; 3], u32> = std::collections::HashMap::new();
        let roots = self.roots_of_elements();
        let mut leaf_roots = Vec::new();
        for i in self.leaves() {
            let el = &self.elements[i as usize];
            let ids = el.tri.map(|p| {
                let key = [p.x.to_bits(), p.y.to_bits(), p.z.to_bits()];
                *index.entry(key).or_insert_with(|| {
                    mesh.positions.push(p);
                    (mesh.positions.len() - 1) as u32
                })
            });
            mesh.patches.push(Patch {
                vertices: ids,
                face: el.face,
                area: el.area,
                normal: el.normal,
                centroid: el.centroid,
            });
            leaf_roots.push(roots[i as usize]);
        }
        (mesh, leaf_roots)
    }
}
