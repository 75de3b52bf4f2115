//! The vocabulary of every benchmark curve: the settings a curve is measured with ([`Ctx`]),
//! a measured [`Point`], a [`Curve`], and the timing helpers. A leaf: it imports nothing of
//! this crate.

use std::time::Instant;

/// Settings shared by every curve.
#[derive(Debug, Clone, Copy)]
pub struct Ctx {
    /// Quick mode.
    pub quick: bool,
    /// Timed repeats per point (after one warm-up).
    pub repeats: usize,
}

/// One measured point.
#[derive(Debug, Clone)]
pub struct Point {
    /// The line it belongs to.
    pub variant: String,
    /// The knob setting or input of this point.
    pub setting: String,
    /// Chart x.
    pub x: f64,
    /// Chart y.
    pub y: f64,
    /// Median run time, ms.
    pub time_ms: f64,
    /// Error against the reference.
    pub error: f64,
}

/// A run-time-against-error curve.
#[derive(Debug, Clone)]
pub struct Curve {
    /// File-name id.
    pub id: String,
    /// Title.
    pub title: String,
    /// What the error is measured against.
    pub reference: &'static str,
    /// Axis labels.
    pub x_label: &'static str,
    /// Axis labels.
    pub y_label: &'static str,
    /// Log x axis.
    pub x_log: bool,
    /// The points.
    pub points: Vec<Point>,
}

/// Median wall time (ms) of `repeats` runs after one warm-up, and the last result.
pub fn time_median<T>(repeats: usize, mut f: impl FnMut() -> T) -> (f64, T) {
    let mut r = f();
    let mut t: Vec<f64> = (0..repeats.max(1))
        .map(|_| {
            let s = Instant::now();
            r = f();
            s.elapsed().as_secs_f64() * 1e3
        })
        .collect();
    t.sort_by(f64::total_cmp);
    (t[t.len() / 2], r)
}

/// Median time of `f`: more repeats where one run is short.
pub fn timed<T>(ctx: &Ctx, mut f: impl FnMut() -> T) -> (f64, T) {
    let t = std::time::Instant::now();
    let _ = f();
    let once = t.elapsed().as_secs_f64();
    let repeats = if once < 1e-3 {
        201
    } else if once < 2e-2 {
        31
    } else {
        ctx.repeats
    };
    time_median(repeats, f)
}
