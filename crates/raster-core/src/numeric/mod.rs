//! Rounding bounds of floating-point arithmetic: `gamma(n)`, the bound on the relative
//! error of `n` successive roundings (Higham 2002; pbrt-v4's `gamma`), which the exact
//! filters of planes, boxes and the ray engine use.
//!
//! It also holds the arithmetic of counters ([`Tally`], and the `counters!` macro that
//! every counter struct of the workspace is declared with).
//!
//! May import: nothing of the crate (the bottom layer).

#[macro_use]
mod counters;

pub use counters::Tally;

/// `gamma(n) = n u / (1 - n u)` with `u` the f64 unit roundoff: the bound on the relative
/// error of `n` successive roundings (Higham 2002; pbrt's `gamma`).
#[must_use]
#[inline]
pub fn gamma(n: u32) -> f64 {
    let nu = f64::from(n) * f64::EPSILON * 0.5;
    nu / (1.0 - nu)
}
