//! Solvers of the radiosity system `B_i = E_i + rho_i sum_j F_ij B_j` (per colour channel
//! or wavelength sample): Jacobi and Gauss-Seidel iteration (gathering), and progressive
//! refinement (shooting, Cohen, Chen, Wallace and Greenberg 1988) with its ambient term for
//! early display. Each stops when the residual `max_i |E_i + rho_i sum_j F_ij B_j - B_i|`,
//! relative to the largest emission, falls below the tolerance (progressive refinement: the
//! largest unshot radiosity relative to the largest emission), or after the iteration cap;
//! the residual is reported. O(n^2) per sweep (progressive refinement: O(n) per shot).
//! Gathering converges for `rho_i sum_j F_ij < 1` (closed scenes with `rho < 1`).

use crate::form_factor::Matrix;

/// Which solver.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Solver {
    /// Jacobi iteration.
    Jacobi,
    /// Gauss-Seidel iteration.
    GaussSeidel,
    /// Progressive refinement (shooting), with the ambient term.
    Progressive,
}

impl Solver {
    /// Stable name.
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            Solver::Jacobi => "jacobi",
            Solver::GaussSeidel => "gauss-seidel",
            Solver::Progressive => "progressive",
        }
    }
}

/// When to stop.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Stop {
    /// Residual relative to the largest emission.
    pub tolerance: f64,
    /// Most sweeps (Jacobi, Gauss-Seidel) or shots per patch (progressive refinement).
    pub max_iterations: u32,
}

impl Default for Stop {
    fn default() -> Self {
        Self {
            tolerance: 1e-4,
            max_iterations: 1000,
        }
    }
}

/// A solution of one channel.
#[derive(Debug, Clone, PartialEq)]
pub struct Solved {
    /// Radiosity per patch (outgoing radiance).
    pub b: Vec<f64>,
    /// Sweeps (or shots).
    pub iterations: u64,
    /// The final relative residual.
    pub residual: f64,
    /// Progressive refinement's ambient term at the end (0 for the others).
    pub ambient: f64,
}

/// Solves one channel: emission `e`, reflectance `rho`, patch areas `area`.
#[must_use]
pub fn solve(
    solver: Solver,
    f: &Matrix,
    e: &[f64],
    rho: &[f64],
    area: &[f64],
    stop: Stop,
) -> Solved {
    let n = e.len();
    let scale = e
        .iter()
        .fold(0.0f64, |m, &x| m.max(x.abs()))
        .max(f64::MIN_POSITIVE);
    let gather = |b: &[f64], i: usize| -> f64 {
        f.row(i)
            .iter()
            .zip(b)
            .map(|(&fij, &bj)| f64::from(fij) * bj)
            .sum()
    };
    let residual = |b: &[f64]| -> f64 {
        (0..n)
            .map(|i| (e[i] + rho[i] * gather(b, i) - b[i]).abs())
            .fold(0.0, f64::max)
            / scale
    };
    match solver {
        Solver::Jacobi | Solver::GaussSeidel => {
            let mut b = e.to_vec();
            let mut it = 0u64;
            let mut r = residual(&b);
            while r > stop.tolerance && it < u64::from(stop.max_iterations) {
                if solver == Solver::Jacobi {
                    let next: Vec<f64> = (0..n).map(|i| e[i] + rho[i] * gather(&b, i)).collect();
                    b = next;
                } else {
                    for i in 0..n {
                        b[i] = e[i] + rho[i] * gather(&b, i);
                    }
                }
                it += 1;
                r = residual(&b);
            }
            Solved {
                b,
                iterations: it,
                residual: r,
                ambient: 0.0,
            }
        }
        Solver::Progressive => {
            let mut b = e.to_vec();
            let mut unshot = e.to_vec();
            let total: f64 = area.iter().sum::<f64>().max(f64::MIN_POSITIVE);
            let mut shots = 0u64;
            let cap = u64::from(stop.max_iterations) * n as u64;
            loop {
                // The patch with the most unshot power.
                let (k, power) = (0..n)
                    .map(|i| (i, unshot[i].abs() * area[i]))
                    .fold((0, 0.0f64), |a, x| if x.1 > a.1 { x } else { a });
                let largest = unshot.iter().fold(0.0f64, |m, &x| m.max(x.abs())) / scale;
                if power == 0.0 || largest <= stop.tolerance || shots >= cap {
                    let ambient = ambient_term(&unshot, rho, area, total);
                    return Solved {
                        b,
                        iterations: shots,
                        residual: largest,
                        ambient,
                    };
                }
                let shoot = unshot[k];
                unshot[k] = 0.0;
                // B_j += rho_j F_jk B_k: F_jk from row j (reciprocity is not assumed).
                for j in 0..n {
                    if j == k {
                        continue;
                    }
                    let d = rho[j] * f64::from(f.get(j, k)) * shoot;
                    b[j] += d;
                    unshot[j] += d;
                }
                shots += 1;
            }
        }
    }
}

/// The ambient term of progressive refinement: the area-weighted unshot radiosity, times
/// the reflection series of the area-weighted mean reflectance.
#[must_use]
pub fn ambient_term(unshot: &[f64], rho: &[f64], area: &[f64], total: f64) -> f64 {
    let u: f64 = unshot.iter().zip(area).map(|(u, a)| u * a).sum::<f64>() / total;
    let r: f64 = rho.iter().zip(area).map(|(r, a)| r * a).sum::<f64>() / total;
    if r < 1.0 { u / (1.0 - r) } else { 0.0 }
}
