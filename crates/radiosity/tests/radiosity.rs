//! Radiosity against closed forms: published form factors, the furnace, bounds from the
//! discrete system's own series, reciprocity at the quadrature's rate and row sums, colour
//! bleeding against its first term; solvers against one another; meshes that tile their
//! faces.

use glam::{DVec3, Vec3};
use radiosity::{FormFactors, Mesh, MeshOptions, Options, Solution, Solver, Stop, form_factor};
use raster_core::{Material, Scene, SceneBuilder};

fn quad(b: &mut SceneBuilder, c: [[f32; 3]; 4], m: u32) {
    let v = c.map(|p| b.position(Vec3::from(p)));
    b.face(&v, m);
}

/// `F` from face `a` to face `b` of `mesh` (area-weighted over `a`'s patches).
fn face_ff(mesh: &Mesh, f: &radiosity::Matrix, a: u32, b: u32) -> f64 {
    let (mut num, mut area) = (0.0, 0.0);
    for (i, p) in mesh.patches.iter().enumerate() {
        if p.face != a {
            continue;
        }
        area += p.area;
        for (j, q) in mesh.patches.iter().enumerate() {
            if q.face == b {
                num += p.area * f64::from(f.get(i, j));
            }
        }
    }
    num / area
}

fn ff(scene: &Scene, method: FormFactors, max_area: f64) -> f64 {
    let mesh = Mesh::new(
        scene,
        &MeshOptions {
            max_area,
            ..MeshOptions::default()
        },
    );
    let tris: Vec<[u32; 3]> = mesh.patches.iter().map(|p| p.vertices).collect();
    let ps = radiosity::display::patch_scene(&mesh.positions, &tris).unwrap();
    let f = form_factor::matrix(&mesh, &ps, method);
    face_ff(&mesh, &f, 0, 1)
}

/// Two unit squares facing each other at distance 1 (0.19982), and two sharing an edge at a
/// right angle (0.20004).
fn squares(parallel: bool) -> Scene {
    let mut b = SceneBuilder::new();
    let m = b.material(Material::default());
    quad(
        &mut b,
        [
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [1.0, 1.0, 0.0],
            [0.0, 1.0, 0.0],
        ],
        m,
    );
    if parallel {
        quad(
            &mut b,
            [
                [0.0, 0.0, 1.0],
                [0.0, 1.0, 1.0],
                [1.0, 1.0, 1.0],
                [1.0, 0.0, 1.0],
            ],
            m,
        );
    } else {
        quad(
            &mut b,
            [
                [0.0, 0.0, 0.0],
                [0.0, 1.0, 0.0],
                [0.0, 1.0, 1.0],
                [0.0, 0.0, 1.0],
            ],
            m,
        );
    }
    b.build().unwrap()
}

#[test]
fn published_form_factors_within_a_tenth_of_a_percent() {
    for (parallel, want) in [(true, 0.19982), (false, 0.20004)] {
        let scene = squares(parallel);
        let a = ff(
            &scene,
            FormFactors::Analytic { samples: 4096 },
            f64::INFINITY,
        );
        assert!(
            (a - want).abs() / want < 1e-3,
            "analytic {a} against {want}"
        );
        let r = ff(
            &scene,
            FormFactors::RayCast { samples: 1024 },
            f64::INFINITY,
        );
        assert!(
            (r - want).abs() / want < 1e-3,
            "ray cast {r} against {want}"
        );
        // The hemicube sees from each patch's centre: on patches small against their
        // distance its error falls with its resolution.
        let errors: Vec<f64> = [8u32, 32, 128]
            .iter()
            .map(|&resolution| {
                (ff(&scene, FormFactors::Hemicube { resolution }, 0.01) - want).abs()
            })
            .collect();
        assert!(
            errors[2] < errors[0] && errors[2] / want < 0.02,
            "{errors:?}"
        );
    }
}

#[test]
fn a_point_under_a_coaxial_disk_of_its_height_sees_one_half() {
    let k = 4096;
    let disk: Vec<DVec3> = (0..k)
        .map(|i| {
            let a = std::f64::consts::TAU * f64::from(i) / f64::from(k);
            DVec3::new(a.cos(), a.sin(), 1.0)
        })
        .collect();
    let f = radiosity::point_to_polygon(DVec3::ZERO, DVec3::Z, &disk, None);
    // The inscribed polygon has a little less area than the disk.
    assert!((f - 0.5).abs() < 1e-4, "{f}");
}

/// A closed cube whose every inner face emits `e` and reflects `rho`: B = E / (1 - rho).
fn furnace(rho: f32, method: FormFactors, solver: Solver) -> (Solution, f64) {
    let mut b = SceneBuilder::new();
    let m = b.material(Material {
        kd: Vec3::splat(rho),
        ka: Vec3::splat(rho),
        ke: Vec3::splat(0.5),
        ..Material::default()
    });
    let c = |i: u32| {
        b.position(Vec3::new(
            (i & 1) as f32,
            ((i >> 1) & 1) as f32,
            ((i >> 2) & 1) as f32,
        ))
    };
    let v: Vec<u32> = (0..8).map(c).collect();
    // Inward faces (the outward ones of a box, wound the other way).
    for q in [
        [0, 1, 3, 2],
        [4, 6, 7, 5],
        [0, 4, 5, 1],
        [2, 3, 7, 6],
        [0, 2, 6, 4],
        [1, 5, 7, 3],
    ] {
        b.face(&q.map(|i: usize| v[i]), m);
    }
    let scene = b.build().unwrap();
    let options = Options {
        mesh: MeshOptions {
            max_area: 0.06,
            ..MeshOptions::default()
        },
        form_factors: method,
        solver,
        stop: Stop {
            tolerance: 1e-9,
            max_iterations: 20_000,
        },
        ..Options::default()
    };
    let s = Solution::solve(&scene, &options).unwrap();
    let want = 0.5 / (1.0 - f64::from(rho));
    (s, want)
}

#[test]
fn the_furnace_gives_e_over_one_minus_rho() {
    for rho in [0.5f32, 0.9, 0.99] {
        for solver in [Solver::Jacobi, Solver::GaussSeidel, Solver::Progressive] {
            let (s, want) = furnace(rho, FormFactors::Analytic { samples: 16 }, solver);
            for b in &s.rgb {
                let err = (f64::from(b[0]) - want).abs() / want;
                assert!(
                    err < 1e-3,
                    "rho {rho} {}: {} against {want}",
                    solver.name(),
                    b[0]
                );
            }
            assert!(
                s.checks.unwrap().row_sum_max_deviation < 1e-6,
                "{:?}",
                s.checks
            );
        }
    }
    // The hemicube's row sums are 1 to its resolution: close at a modest rho.
    let (s, want) = furnace(
        0.5,
        FormFactors::Hemicube { resolution: 64 },
        Solver::GaussSeidel,
    );
    let worst = s
        .rgb
        .iter()
        .map(|b| (f64::from(b[0]) - want).abs() / want)
        .fold(0.0, f64::max);
    assert!(worst < 0.01, "hemicube furnace: {worst}");
}

/// Reciprocity `A_i F_ij = A_j F_ji` holds for exact form factors; the analytic method's
/// violation is its quadrature error over the source patch: the mean of the exact
/// point-to-polygon factor at the centroids of `k^2` sub-triangles (a midpoint rule, error
/// O(h^2) = O(1 / samples) for a smooth integrand). So quadrupling the samples divides the
/// weighted violation by 4 asymptotically, a little less while pairs sharing an edge
/// (where the integrand is not smooth) still weigh in; a first-order rule (one corner of
/// each sub-triangle) would divide it by 2 only. Each quadrupling must divide it by at least
/// 2.5. In the closed, empty cube every ray reaches its target, so ray casting gives the
/// analytic matrix exactly: the same checks, bit for bit.
#[test]
fn reciprocity_converges_at_the_quadrature_rate_and_rows_sum_to_one_in_a_closed_cube() {
    let checks = |method| furnace(0.5, method, Solver::GaussSeidel).0.checks.unwrap();
    let analytic: Vec<radiosity::Checks> = [4u32, 16, 64]
        .iter()
        .map(|&samples| checks(FormFactors::Analytic { samples }))
        .collect();
    for w in analytic.windows(2) {
        assert!(
            w[0].reciprocity >= 2.5 * w[1].reciprocity,
            "{} then {}",
            w[0].reciprocity,
            w[1].reciprocity
        );
    }
    for c in &analytic {
        assert!(c.row_sum_max_deviation < 1e-6, "{c:?}");
    }
    assert_eq!(checks(FormFactors::RayCast { samples: 16 }), analytic[1]);
}

fn cornell(solver: Solver, max_area: f64) -> Solution {
    let shot = testkit::scenes::cornell_box(8, 8);
    let options = Options {
        mesh: MeshOptions {
            max_area,
            ..MeshOptions::default()
        },
        form_factors: FormFactors::Hemicube { resolution: 32 },
        solver,
        stop: Stop {
            tolerance: 1e-7,
            max_iterations: 5000,
        },
        ..Options::default()
    };
    Solution::solve(&shot.scene, &options).unwrap()
}

#[test]
fn solvers_agree_and_energy_is_bounded_on_the_cornell_box() {
    let g = cornell(Solver::GaussSeidel, 8000.0);
    let j = cornell(Solver::Jacobi, 8000.0);
    let p = cornell(Solver::Progressive, 8000.0);
    let scale = g
        .rgb
        .iter()
        .fold(0.0f32, |m, b| m.max(b[0].max(b[1]).max(b[2])));
    for other in [&j, &p] {
        for (a, b) in g.rgb.iter().zip(&other.rgb) {
            for c in 0..3 {
                assert!((a[c] - b[c]).abs() <= 1e-4 * scale, "{a:?} {b:?}");
            }
        }
    }
    // Bounds from the discrete system itself, per channel and patch. B solves (I - K) B =
    // E + r, K = rho F (non-negative), r the residual the solver stopped at (|r_i| <=
    // residual * max E). E_i is Ke plus the point light's direct diffuse light where a shadow
    // ray reaches the centroid: between Ke alone and Ke plus the unshadowed term kd I_p
    // max(0, N.L) f_att, both computed here. (I - K)^-1 = sum_m K^m is monotone, so
    //   L - |r| / (1 - q) <= B <= U + |r| / (1 - q),  L = (I - K)^-1 Ke, U = (I - K)^-1 E_up,
    // with q = max_i rho_i sum_j F_ij < 1 (rows sum to at most 1). L and U are summed here
    // by Jacobi in f64 for k sweeps from 0, which reach them from below, the rest of the
    // series at most q^k / (1 - q) max E. The f32 storage of F and B adds a relative 1e-5.
    let shot = testkit::scenes::cornell_box(8, 8);
    let scene = &shot.scene;
    let mesh = &g.mesh;
    let tris: Vec<[u32; 3]> = mesh.patches.iter().map(|p| p.vertices).collect();
    let ps = radiosity::display::patch_scene(&mesh.positions, &tris).unwrap();
    let f = form_factor::matrix(mesh, &ps, FormFactors::Hemicube { resolution: 32 });
    let n = mesh.patches.len();
    let series = |e: &[f64], rho: &[f64], sweeps: usize| {
        let mut x = vec![0.0f64; n];
        for _ in 0..sweeps {
            x = (0..n)
                .map(|i| {
                    let gathered: f64 = (0..n).map(|j| f64::from(f.get(i, j)) * x[j]).sum();
                    e[i] + rho[i] * gathered
                })
                .collect();
        }
        x
    };
    for c in 0..3 {
        let (mut ke, mut e_up, mut rho) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
        for (i, p) in mesh.patches.iter().enumerate() {
            let m = scene.face_material(p.face);
            ke[i] = f64::from(m.ke[c]);
            rho[i] = f64::from(m.kd[c]).clamp(0.0, 1.0);
            e_up[i] = ke[i];
            for l in scene.lights() {
                if let raster_core::Light::Point {
                    position,
                    intensity,
                    attenuation: k,
                } = l
                {
                    let to = position.as_dvec3() - p.centroid;
                    let d = to.length();
                    let att = (1.0
                        / (f64::from(k.x) + f64::from(k.y) * d + f64::from(k.z) * d * d))
                        .min(1.0);
                    e_up[i] +=
                        rho[i] * f64::from(intensity[c]) * p.normal.dot(to / d).max(0.0) * att;
                }
            }
        }
        let q = (0..n)
            .map(|i| rho[i] * f.row(i).iter().map(|&x| f64::from(x)).sum::<f64>())
            .fold(0.0f64, f64::max);
        assert!(q < 1.0, "{q}");
        let e_max = e_up.iter().fold(0.0f64, |m, &x| m.max(x));
        let sweeps = 200;
        let tail = q.powi(sweeps as i32) / (1.0 - q) * e_max;
        let slack = g.residual * e_max / (1.0 - q);
        let (lo, up) = (series(&ke, &rho, sweeps), series(&e_up, &rho, sweeps));
        let (mut out, mut out_lo, mut out_up) = (0.0f64, 0.0f64, 0.0f64);
        for (i, (p, b)) in mesh.patches.iter().zip(&g.rgb).enumerate() {
            let b = f64::from(b[c]);
            let hi = (up[i] + tail + slack) * (1.0 + 1e-5);
            assert!(
                lo[i] - slack <= b && b <= hi,
                "channel {c} patch {i}: {} <= {b} <= {hi}",
                lo[i] - slack
            );
            out += b * p.area;
            out_lo += lo[i] * p.area;
            out_up += up[i] * p.area;
        }
        // The totals lie between the bounds' too: the light leaving is the emitted power's
        // reflection series, and no more than the unshadowed one's.
        let total_hi = (out_up + (tail + slack) * mesh.area()) * (1.0 + 1e-5);
        assert!(
            out_lo - slack * mesh.area() <= out && out <= total_hi,
            "channel {c}: {out_lo} {out} {total_hi}"
        );
    }
    assert!(g.residual <= 1e-7, "{}", g.residual);
}

/// A closed unit box, faces inward, lit by its emitting ceiling only: floor, back, front and
/// ceiling grey, the wall at x = 0 red and the one at x = 1 green.
fn coloured_box() -> Scene {
    let mut b = SceneBuilder::new();
    let grey = Material {
        kd: Vec3::splat(0.5),
        ..Material::default()
    };
    let light = b.material(Material {
        ke: Vec3::ONE,
        ..grey.clone()
    });
    let red = b.material(Material {
        kd: Vec3::new(0.7, 0.05, 0.05),
        ..Material::default()
    });
    let green = b.material(Material {
        kd: Vec3::new(0.05, 0.7, 0.05),
        ..Material::default()
    });
    let grey = b.material(grey);
    let v: Vec<u32> = (0..8u32)
        .map(|i| {
            b.position(Vec3::new(
                (i & 1) as f32,
                ((i >> 1) & 1) as f32,
                ((i >> 2) & 1) as f32,
            ))
        })
        .collect();
    // Floor (y = 0), ceiling, x = 0, x = 1, z = 0, z = 1; each wound to face inward.
    for (q, m) in [
        ([0, 4, 5, 1], grey),
        ([2, 3, 7, 6], light),
        ([0, 2, 6, 4], red),
        ([1, 5, 7, 3], green),
        ([0, 1, 3, 2], grey),
        ([4, 6, 7, 5], grey),
    ] {
        b.face(&q.map(|i: usize| v[i]), m);
    }
    b.build().unwrap()
}

/// Colour bleeding against its first term. In the coloured box, per channel, `B = sum_k (rho
/// F)^k E` (the Neumann series); light the ceiling emits straight to the floor, or by way
/// of the grey surfaces only, is the same in R and G, so the first term of the floor's
/// `D = B^r - B^g` that is not zero is the ceiling's light reflected once by a coloured wall
/// and then by the floor: `M_i = rho_f sum_j F_ij (kd_j^r - kd_j^g) F_j,ceiling`, over the
/// wall patches `j`. It is computed here from the geometry alone (the exact point-to-polygon
/// form factors, at each patch's stratified points; the box is empty, so nothing is
/// occluded), and is positive beside the red wall (it fills more of the floor's hemisphere
/// there), negative beside the green one. The later terms (three bounces and more) carry the
/// same colour to the same side: the grey surfaces' share of `D` has each half's sign,
/// checked too. So each floor half is redder (greener) by at least its mean `|M|`.
#[test]
fn the_floor_beside_the_red_wall_is_redder_by_the_margin_of_its_form_factors() {
    let scene = coloured_box();
    let options = Options {
        mesh: MeshOptions {
            max_area: 0.04,
            ..MeshOptions::default()
        },
        form_factors: FormFactors::Analytic { samples: 16 },
        stop: Stop {
            tolerance: 1e-9,
            max_iterations: 10_000,
        },
        ..Options::default()
    };
    let s = Solution::solve(&scene, &options).unwrap();
    let (floor, red, green) = (0u32, 2u32, 3u32);
    let d: Vec<f64> = s.rgb.iter().map(|b| f64::from(b[0] - b[1])).collect();
    let rho_f = 0.5;
    let mesh = &s.mesh;
    let ceiling: Vec<DVec3> = scene
        .face_vertices(1)
        .iter()
        .map(|&i| scene.positions()[i as usize].as_dvec3())
        .collect();
    // Per wall patch, D after one reflection of the ceiling's light (E = 1).
    let once_reflected: Vec<f64> = (0..mesh.patches.len())
        .map(|j| {
            let q = &mesh.patches[j];
            let kd = scene.face_material(q.face).kd;
            let pts = form_factor::triangle_points(mesh.corners(j), 16);
            let f = pts
                .iter()
                .map(|&x| radiosity::point_to_polygon(x, q.normal, &ceiling, Some(-DVec3::Y)))
                .sum::<f64>()
                / pts.len() as f64;
            f64::from(kd.x - kd.y) * f
        })
        .collect();
    // Per half (beside red: x < 1/2), area-weighted, with the half's sign: the excess D,
    // the grey surfaces' share of it, and the first term M.
    let mut half = [(0.0f64, 0.0f64, 0.0f64, 0.0f64); 2];
    for (i, p) in mesh.patches.iter().enumerate() {
        if p.face != floor {
            continue;
        }
        let pts = form_factor::triangle_points(mesh.corners(i), 16);
        let (mut rest, mut once) = (0.0, 0.0);
        for (j, q) in mesh.patches.iter().enumerate() {
            if q.face == floor {
                continue;
            }
            let f = pts
                .iter()
                .map(|&x| {
                    radiosity::point_to_polygon(x, p.normal, &mesh.corners(j), Some(q.normal))
                })
                .sum::<f64>()
                / pts.len() as f64;
            if q.face == red || q.face == green {
                once += rho_f * f * once_reflected[j];
            } else {
                rest += rho_f * f * d[j];
            }
        }
        let (k, sign) = if p.centroid.x < 0.5 {
            (0, 1.0)
        } else {
            (1, -1.0)
        };
        half[k].0 += p.area;
        half[k].1 += p.area * sign * d[i];
        half[k].2 += p.area * sign * rest;
        half[k].3 += p.area * sign * once;
    }
    for (k, (area, excess, rest, once)) in half.iter().enumerate() {
        let (excess, rest, margin) = (excess / area, rest / area, once / area);
        assert!(
            margin > 0.0 && excess >= margin && rest >= 0.0,
            "half {k}: {excess} of {margin}, grey share {rest}"
        );
    }
}

#[test]
fn patches_tile_their_faces_and_share_welded_edges() {
    let shot = testkit::scenes::cornell_box(8, 8);
    for regular in [false, true] {
        let mesh = Mesh::new(
            &shot.scene,
            &MeshOptions {
                max_area: 3000.0,
                regular_quads: regular,
                ..MeshOptions::default()
            },
        );
        assert_eq!(mesh.degenerate_faces, 0);
        assert_eq!(mesh.fallback_faces, 0);
        let mut area = vec![0.0f64; shot.scene.face_count()];
        for p in &mesh.patches {
            area[p.face as usize] += p.area;
            assert!(
                p.area <= 3000.0 * 2.0,
                "a patch of {} (regular {regular})",
                p.area
            );
        }
        for f in 0..shot.scene.face_count() as u32 {
            let pts: Vec<DVec3> = shot
                .scene
                .face_vertices(f)
                .iter()
                .map(|&i| shot.scene.positions()[i as usize].as_dvec3())
                .collect();
            let mut n = DVec3::ZERO;
            for k in 0..pts.len() {
                n += pts[k].cross(pts[(k + 1) % pts.len()]);
            }
            let want = n.length() / 2.0;
            assert!(
                (area[f as usize] - want).abs() < 1e-6 * want,
                "face {f}: {} of {want}",
                area[f as usize]
            );
        }
        // Positions used by patches of two different faces: the walls are connected.
        let mut faces_at: std::collections::HashMap<u32, std::collections::HashSet<u32>> =
            std::collections::HashMap::new();
        for p in &mesh.patches {
            for &v in &p.vertices {
                faces_at.entry(v).or_default().insert(p.face);
            }
        }
        let shared = faces_at.values().filter(|s| s.len() >= 2).count();
        assert!(shared > 40, "{shared} shared positions (regular {regular})");
    }
}

#[test]
fn the_solution_renders_from_any_view_and_does_not_depend_on_threads() {
    let shot = testkit::scenes::cornell_box(48, 48);
    let options = Options {
        mesh: MeshOptions {
            max_area: 8000.0,
            ..MeshOptions::default()
        },
        form_factors: FormFactors::Hemicube { resolution: 32 },
        ..Options::default()
    };
    let run = |threads: usize| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
            .install(|| Solution::solve(&shot.scene, &options).unwrap())
    };
    let one = run(1);
    assert_eq!(run(2).rgb, one.rgb);
    let img = one.render(&shot.camera, 48, 48).unwrap();
    assert!(
        img.as_slice()
            .iter()
            .all(|p| p.iter().all(|c| c.is_finite() && *c >= 0.0))
    );
    let lit = img
        .as_slice()
        .iter()
        .filter(|p| p[0] + p[1] + p[2] > 0.01)
        .count();
    assert!(lit > 48 * 40, "{lit}");
}

/// What the oracle guarantees is per link (treating a linked pair as one element each
/// misplaces at most about epsilon of the brightest radiosity); it bounds no per-face error,
/// since a face gathers over many links, and a comparison with a dense solution on other
/// patches also holds both meshes' own discretization (the point light's direct term is
/// sampled at patch centroids: dense solutions on patches of 8000 and of 4000 differ on
/// some face by tens of percent of its brightest channel). So the test states what holds:
/// refining the same roots further (a smaller epsilon) comes closer to the finer dense
/// reference, and the refinement is closer to it than a dense solution on the roots
/// themselves, computed here with the same form factors as the reference.
#[test]
fn hierarchical_radiosity_approaches_the_dense_solution_as_epsilon_falls() {
    let shot = testkit::scenes::cornell_box(8, 8);
    let dense = Solution::solve(
        &shot.scene,
        &Options {
            mesh: MeshOptions {
                max_area: 4000.0,
                ..MeshOptions::default()
            },
            form_factors: FormFactors::Hemicube { resolution: 64 },
            ..Options::default()
        },
    )
    .unwrap();
    let faces = shot.scene.face_count();
    let reference = dense.face_means(faces);
    let worst = |epsilon: f64| {
        let hier = Solution::solve(
            &shot.scene,
            &Options {
                mesh: MeshOptions {
                    max_area: 8000.0,
                    ..MeshOptions::default()
                },
                hierarchy: Some(radiosity::Hierarchy {
                    epsilon,
                    min_area: 30.0,
                    visibility_rays: 4,
                }),
                ..Options::default()
            },
        )
        .unwrap();
        assert!(hier.report.get("links").unwrap() > hier.report.get("root_patches").unwrap());
        let got = hier.face_means(faces);
        let mut worst = 0.0f64;
        for f in 0..faces {
            let m = reference[f].1.iter().fold(0.0f64, |m, &v| m.max(v));
            for c in 0..3 {
                worst = worst.max((reference[f].1[c] - got[f].1[c]).abs() / m);
            }
        }
        worst
    };
    let roots = Solution::solve(
        &shot.scene,
        &Options {
            mesh: MeshOptions {
                max_area: 8000.0,
                ..MeshOptions::default()
            },
            form_factors: FormFactors::Hemicube { resolution: 64 },
            ..Options::default()
        },
    )
    .unwrap()
    .face_means(faces);
    let mut unrefined = 0.0f64;
    for f in 0..faces {
        let m = reference[f].1.iter().fold(0.0f64, |m, &v| m.max(v));
        for c in 0..3 {
            unrefined = unrefined.max((reference[f].1[c] - roots[f].1[c]).abs() / m);
        }
    }
    let (coarse, fine) = (worst(0.01), worst(0.005));
    assert!(
        fine < coarse && coarse < unrefined,
        "per-face differences {coarse} then {fine}; the roots alone {unrefined}"
    );
}

#[test]
fn a_scene_with_no_area_is_refused_not_a_panic() {
    let mut b = SceneBuilder::new();
    let m = b.material(Material::default());
    let v =
        [[0.0f32, 0.0, 0.0], [1.0, 0.0, 0.0], [2.0, 0.0, 0.0]].map(|p| b.position(Vec3::from(p)));
    b.face(&v, m);
    let scene = b.build().unwrap();
    for hierarchy in [
        None,
        Some(radiosity::Hierarchy {
            epsilon: 0.1,
            min_area: 0.01,
            visibility_rays: 1,
        }),
    ] {
        let o = Options {
            mesh: MeshOptions {
                max_area: 1.0,
                ..MeshOptions::default()
            },
            hierarchy,
            ..Options::default()
        };
        assert_eq!(
            Solution::solve(&scene, &o).unwrap_err(),
            radiosity::RadiosityError::NoPatches
        );
    }
    // A display of no patches is an error too.
    let cam = testkit::scenes::cornell_box(8, 8).camera;
    assert!(radiosity::display::render_patches(&[], &[], &[], &cam, 8, 8).is_err());
}
