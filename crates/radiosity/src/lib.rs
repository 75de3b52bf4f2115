//! Radiosity (Goral, Torrance, Greenberg and Battaile 1984): view-independent diffuse
//! interreflection, `B_i = E_i + rho_i sum_j F_ij B_j`, solved once for every patch and then
//! displayed from any view.
//!
//! - [`mesh`]: faces into patches (spade's constrained Delaunay refinement, or regular
//!   quads), connected along welded edges;
//! - [`form_factor`]: hemicube (Cohen and Greenberg 1985), ray casting (Wallace et al. 1989)
//!   and the analytic point-to-polygon form factor, with reciprocity and row-sum checks;
//! - [`solve`]: Jacobi, Gauss-Seidel and progressive refinement with a residual stop;
//! - [`display`]: radiosities to corners (area-weighted, keeping creases), Gouraud
//!   interpolation over the z-buffer's visible patches.
//!
//! Units: `B` is outgoing radiance (emission `E` is the MTL `Ke`, taken as radiance; the
//! exitance is `pi B`), reflectance `rho` is the MTL `Kd`, per colour channel or wavelength
//! sample of shading-local's basis. The scene's point and directional lights shoot their
//! direct light first: each patch's centroid receives the local model's diffuse term `Kd I_p
//! (N . L) f_att` where a shadow ray reaches the light, added to its emission. The scene's
//! ambient term is not added: it stands in for the interreflection radiosity computes.
//!
//! ```
//! let shot = testkit::scenes::cornell_box(32, 32);
//! let options = radiosity::Options { mesh: radiosity::MeshOptions { max_area: 20000.0, ..Default::default() }, ..Default::default() };
//! let solution = radiosity::Solution::solve(&shot.scene, &options)?;
//! let image = solution.render(&shot.camera, 32, 32)?;
//! assert_eq!(image.as_slice().len(), 32 * 32);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

pub mod display;
pub mod form_factor;
pub mod hierarchical;
pub mod mesh;
pub mod solve;

pub use form_factor::{Checks, FormFactors, Matrix, point_to_polygon};
pub use hierarchical::{Hierarchical, Hierarchy};
pub use mesh::{Mesh, MeshOptions, Patch};
pub use solve::{Solver, Stop};

/// The shared vocabulary this crate's API speaks (scenes, cameras, views, visible sets),
/// re-exported so that depending on this crate alone is enough.
pub use raster_core;

use std::time::Instant;

use glam::{DVec3, Vec3};
use raster_core::{Buffer, Camera, Report, Scene};
use shading_local::{LocalModel, ModelOptions, SpectralBasis};

/// Everything that decides a solution.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Options {
    /// Patch meshing.
    pub mesh: MeshOptions,
    /// Form factors.
    pub form_factors: FormFactors,
    /// Solver.
    pub solver: Solver,
    /// Stopping rule.
    pub stop: Stop,
    /// Wavelength samples, 3 (RGB) to 9.
    pub samples: usize,
    /// Crease angle of the display, degrees: corners average across faces closer than this.
    pub crease_deg: f64,
    /// Hierarchical radiosity instead of a dense matrix: the mesh makes the root patches,
    /// refined by this oracle ([`hierarchical`]); `form_factors` and `solver` do not apply.
    pub hierarchy: Option<Hierarchy>,
}

impl Default for Options {
    fn default() -> Self {
        Self {
            mesh: MeshOptions::default(),
            form_factors: FormFactors::Hemicube { resolution: 64 },
            solver: Solver::GaussSeidel,
            stop: Stop::default(),
            samples: 3,
            crease_deg: 30.0,
            hierarchy: None,
        }
    }
}

/// Why a scene cannot be solved.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum RadiosityError {
    /// Wavelength samples out of range.
    #[error("{0}")]
    Samples(#[from] shading_local::SampleCountError),
    /// Too many patches for a dense form-factor matrix.
    #[error("{0} patches: more than {max} (choose a larger --max-area)", max = MAX_PATCHES)]
    TooManyPatches(usize),
    /// A maximum area that is not a positive number.
    #[error("the maximum patch area must be a positive number, not {0}")]
    BadArea(f64),
    /// No face has an area, so there is nothing to solve.
    #[error("the scene has no face with an area: no patches to solve")]
    NoPatches,
    /// The patches do not make a scene for the hemicube (corners out of the f32 range).
    #[error("the patches: {0}")]
    Patches(#[from] raster_core::SceneError),
}

/// Most patches of a solution (its dense matrix holds the square of this many f32).
pub const MAX_PATCHES: usize = 20_000;

/// Emission (MTL `Ke` plus the lights' direct diffuse light, shadow rays on a BVH of the
/// patches) and reflectance (`Kd`) of every patch, per sample; and the shadow rays cast.
fn sources(
    scene: &Scene,
    basis: &SpectralBasis,
    mesh: &Mesh,
) -> (Vec<Vec<f64>>, Vec<Vec<f64>>, u64) {
    let n = mesh.patches.len();
    let model = LocalModel::new(scene, basis.clone(), ModelOptions::default());
    let bvh = mesh.patch_bvh();
    let k = basis.samples();
    let mut e = vec![vec![0.0f64; n]; k];
    let mut rho = vec![vec![0.0f64; n]; k];
    let mut shadow_rays = 0u64;
    for (p, patch) in mesh.patches.iter().enumerate() {
        let m = model.material(scene.faces()[patch.face as usize].material);
        let mut direct = vec![0.0f64; k];
        for i in 0..model.lights().len() {
            let (l, d, att, ip) = model.light_at(i, patch.centroid);
            let ndl = patch.normal.dot(l);
            if ndl <= 0.0 || l == DVec3::ZERO {
                continue;
            }
            shadow_rays += 1;
            let scale = patch.centroid.abs().max_element().max(1.0);
            let o = patch.centroid + patch.normal * (scale * 1e-9);
            let (dir, tmax) = if d.is_finite() {
                (patch.centroid + l * d - o, 1.0 - 1e-9)
            } else {
                (l, f64::INFINITY)
            };
            if bvh.occluded(o, dir, 1e-9, tmax, Some(p as u32)) {
                continue;
            }
            for c in 0..k {
                direct[c] += f64::from(m.kd.samples()[c] * ip.samples()[c]) * ndl * att;
            }
        }
        for c in 0..k {
            e[c][p] = f64::from(m.ke.samples()[c]) + direct[c];
            rho[c][p] = f64::from(m.kd.samples()[c]).clamp(0.0, 1.0);
        }
    }
    (e, rho, shadow_rays)
}

/// Per patch, the linear RGB of its samples `b[c][p]`.
fn to_rgb(basis: &SpectralBasis, b: &[Vec<f64>], n: usize) -> Vec<[f32; 3]> {
    (0..n)
        .map(|p| {
            let s = shading_local::Spectrum::from_samples(
                &b.iter().map(|x| x[p] as f32).collect::<Vec<f32>>(),
            );
            basis.to_rgb(&s).to_array()
        })
        .collect()
}

/// A solved scene: its patches and their radiosity.
#[derive(Debug, Clone, PartialEq)]
pub struct Solution {
    /// The patches.
    pub mesh: Mesh,
    /// Radiosity per patch, linear RGB (from the basis's samples).
    pub rgb: Vec<[f32; 3]>,
    /// Radiosity at each patch corner (the display's values).
    pub corners: Vec<[[f32; 3]; 3]>,
    /// Counters and timings (ms): patches, form factors, checks, iterations, residual.
    pub report: Report,
    /// The form-factor checks (dense matrices only).
    pub checks: Option<Checks>,
    /// The worst final residual over the channels.
    pub residual: f64,
}

impl Solution {
    /// Meshes, computes form factors and solves `scene`.
    ///
    /// # Errors
    /// Bad options, or more than [`MAX_PATCHES`] patches.
    pub fn solve(scene: &Scene, options: &Options) -> Result<Self, RadiosityError> {
        Self::solve_with_progress(scene, options, &|_| {})
    }

    /// [`Solution::solve`], calling `progress(stage)` as each stage begins.
    ///
    /// # Errors
    /// As [`Solution::solve`].
    pub fn solve_with_progress(
        scene: &Scene,
        options: &Options,
        progress: &(dyn Fn(&str) + Sync),
    ) -> Result<Self, RadiosityError> {
        let a = options.mesh.max_area;
        if a.is_nan() || a <= 0.0 {
            return Err(RadiosityError::BadArea(a));
        }
        let basis = SpectralBasis::new(options.samples)?;
        let mut report = Report::default();
        if let Some(h) = options.hierarchy {
            return Self::solve_hierarchical(scene, options, &h, basis, progress);
        }
        progress("meshing");
        let t = Instant::now();
        let mesh = Mesh::new(scene, &options.mesh);
        let n = mesh.patches.len();
        if n > MAX_PATCHES {
            return Err(RadiosityError::TooManyPatches(n));
        }
        if n == 0 {
            return Err(RadiosityError::NoPatches);
        }
        report.add("patches", n as u64);
        report.add("degenerate_faces", u64::from(mesh.degenerate_faces));
        report.add("fallback_faces", u64::from(mesh.fallback_faces));
        report.add("mesh_ms", t.elapsed().as_millis() as u64);
        progress("form factors");
        let t = Instant::now();
        let tris: Vec<[u32; 3]> = mesh.patches.iter().map(|p| p.vertices).collect();
        let ps = display::patch_scene(&mesh.positions, &tris)?;
        let f = form_factor::matrix(&mesh, &ps, options.form_factors);
        report.add("form_factor_ms", t.elapsed().as_millis() as u64);
        let checks = f.check(&mesh);
        progress("direct light");
        let (e, rho, shadow_rays) = sources(scene, &basis, &mesh);
        report.add("direct_shadow_rays", shadow_rays);
        progress("solving");
        let t = Instant::now();
        let area: Vec<f64> = mesh.patches.iter().map(|p| p.area).collect();
        let k = basis.samples();
        let mut b = vec![vec![0.0f64; n]; k];
        let mut iterations = 0u64;
        let mut residual = 0.0f64;
        for c in 0..k {
            let s = solve::solve(options.solver, &f, &e[c], &rho[c], &area, options.stop);
            iterations = iterations.max(s.iterations);
            residual = residual.max(s.residual);
            // Progressive refinement's ambient term belongs to early display only: the
            // converged solution does not add it.
            b[c] = s.b;
        }
        report.add("solve_ms", t.elapsed().as_millis() as u64);
        report.add("iterations", iterations);
        Ok(Self::from_radiosity(
            mesh,
            &basis,
            &b,
            options,
            report,
            Some(checks),
            residual,
        ))
    }

    /// The solution from radiosity `b[sample][patch]`: RGB per patch and the display's
    /// corner values.
    fn from_radiosity(
        mesh: Mesh,
        basis: &SpectralBasis,
        b: &[Vec<f64>],
        options: &Options,
        report: Report,
        checks: Option<Checks>,
        residual: f64,
    ) -> Self {
        let rgb = to_rgb(basis, b, mesh.patches.len());
        let corners = display::corner_values(&mesh, &rgb, options.crease_deg);
        Self {
            mesh,
            rgb,
            corners,
            report,
            checks,
            residual,
        }
    }

    fn solve_hierarchical(
        scene: &Scene,
        options: &Options,
        h: &Hierarchy,
        basis: SpectralBasis,
        progress: &(dyn Fn(&str) + Sync),
    ) -> Result<Self, RadiosityError> {
        let mut report = Report::default();
        progress("refining");
        let t = Instant::now();
        // A first, coarse solution gives each root patch's brightness for BF refinement.
        let coarse_h = Hierarchy {
            epsilon: (h.epsilon * 8.0).min(0.5),
            ..*h
        };
        let coarse = Hierarchical::build(scene, &options.mesh, &coarse_h);
        let brightness = {
            let (mesh, leaf_roots) = coarse.leaf_mesh();
            let (e, rho_leaf, _) = sources(scene, &basis, &mesh);
            let roots = coarse.root_faces().len();
            let k = basis.samples();
            let mut bright = vec![0.0f64; roots];
            for c in 0..k {
                let mut rho = vec![0.0f64; roots];
                for (leaf, &r) in leaf_roots.iter().enumerate() {
                    rho[r as usize] = rho_leaf[c][leaf];
                }
                let (b, _, _) = coarse.solve(
                    &e[c],
                    &rho,
                    Stop {
                        tolerance: 1e-3,
                        max_iterations: 100,
                    },
                );
                let mut sum = vec![0.0f64; roots];
                let mut area = vec![0.0f64; roots];
                for (leaf, &r) in leaf_roots.iter().enumerate() {
                    sum[r as usize] += b[leaf] * mesh.patches[leaf].area;
                    area[r as usize] += mesh.patches[leaf].area;
                }
                for r in 0..roots {
                    if area[r] > 0.0 {
                        bright[r] = bright[r].max(sum[r] / area[r]);
                    }
                }
            }
            let top = bright
                .iter()
                .fold(0.0f64, |m, &x| m.max(x))
                .max(f64::MIN_POSITIVE);
            bright.iter().map(|b| b / top).collect::<Vec<f64>>()
        };
        let hr = Hierarchical::build_weighted(scene, &options.mesh, h, Some(&brightness));
        report.add("root_patches", hr.root_faces().len() as u64);
        report.add("elements", hr.element_count() as u64);
        report.add("links", hr.links);
        report.add("visibility_rays", hr.rays);
        report.add("refine_ms", t.elapsed().as_millis() as u64);
        let (mesh, leaf_roots) = hr.leaf_mesh();
        let n = mesh.patches.len();
        if n == 0 {
            return Err(RadiosityError::NoPatches);
        }
        report.add("patches", n as u64);
        progress("direct light");
        let (e, rho_leaf, shadow_rays) = sources(scene, &basis, &mesh);
        report.add("direct_shadow_rays", shadow_rays);
        let k = basis.samples();
        let roots = hr.root_faces().len();
        let mut rho = vec![vec![0.0f64; roots]; k];
        for (leaf, &r) in leaf_roots.iter().enumerate() {
            for c in 0..k {
                rho[c][r as usize] = rho_leaf[c][leaf];
            }
        }
        progress("solving");
        let t = Instant::now();
        let mut b = vec![Vec::new(); k];
        let (mut iterations, mut residual) = (0u64, 0.0f64);
        for c in 0..k {
            let (x, it, r) = hr.solve(&e[c], &rho[c], options.stop);
            iterations = iterations.max(it);
            residual = residual.max(r);
            b[c] = x;
        }
        report.add("solve_ms", t.elapsed().as_millis() as u64);
        report.add("iterations", iterations);
        Ok(Self::from_radiosity(
            mesh, &basis, &b, options, report, None, residual,
        ))
    }

    /// The solution seen by `camera` at `width` x `height` (linear RGB radiance).
    ///
    /// # Errors
    /// When the view cannot be made (an image size out of range).
    pub fn render(
        &self,
        camera: &Camera,
        width: u32,
        height: u32,
    ) -> Result<Buffer<[f32; 3]>, display::DisplayError> {
        let tris: Vec<[u32; 3]> = self.mesh.patches.iter().map(|p| p.vertices).collect();
        display::render_patches(
            &self.mesh.positions,
            &tris,
            &self.corners,
            camera,
            width,
            height,
        )
    }

    /// Per scene face (`faces` of them): its patches' area and their area-weighted mean
    /// radiosity (zero area for faces with no patches).
    #[must_use]
    pub fn face_means(&self, faces: usize) -> Vec<(f64, [f64; 3])> {
        let mut out = vec![(0.0, [0.0; 3]); faces];
        for (p, patch) in self.mesh.patches.iter().enumerate() {
            let o = &mut out[patch.face as usize];
            o.0 += patch.area;
            for c in 0..3 {
                o.1[c] += f64::from(self.rgb[p][c]) * patch.area;
            }
        }
        for o in &mut out {
            if o.0 > 0.0 {
                for c in 0..3 {
                    o.1[c] /= o.0;
                }
            }
        }
        out
    }

    /// The area-weighted mean radiosity over every patch (for energy checks).
    #[must_use]
    pub fn mean(&self) -> Vec3 {
        let a = self.mesh.area();
        let s: DVec3 = self
            .mesh
            .patches
            .iter()
            .zip(&self.rgb)
            .map(|(p, b)| Vec3::from(*b).as_dvec3() * p.area)
            .sum();
        (s / a).as_vec3()
    }
}

/// The README's example, compiled and run as a doc test.
#[cfg(doctest)]
#[doc = include_str!("../README.md")]
pub struct ReadmeDoctests;
