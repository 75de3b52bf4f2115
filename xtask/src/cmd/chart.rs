//! The PNG chart of a benchmark curve (`cargo xtask bench`), drawn with plotters and the
//! font in `assets/` (no system font libraries): one line per variant, every point labelled
//! with its setting, log axes only over more than a decade, with 1-2-5 ticks.

use std::path::Path;

use anyhow::Result;
use plotters::coord::ranged1d::ValueFormatter;
use plotters::prelude::*;

use crate::curves::vocab::Curve;

static FONT: &[u8] = include_bytes!("../../assets/DejaVuSans.ttf");

fn register_font() -> Result<()> {
    static ONCE: std::sync::OnceLock<bool> = std::sync::OnceLock::new();
    let ok = *ONCE.get_or_init(|| {
        plotters::style::register_font("sans-serif", FontStyle::Normal, FONT).is_ok()
    });
    anyhow::ensure!(ok, "cannot register the embedded font");
    Ok(())
}

/// A tick label with three significant digits.
fn tick(v: f64) -> String {
    if v == 0.0 || !v.is_finite() {
        return format!("{v}");
    }
    let digits = (2 - v.abs().log10().floor() as i32).max(0) as usize;
    if v.abs() >= 1e5 || v.abs() < 1e-3 {
        format!("{v:.1e}")
    } else {
        format!("{v:.digits$}")
    }
}

/// Ticks of a log axis over `[lo, hi]`: 1, 2 and 5 times the powers of ten inside it (every
/// integer multiple where that gives fewer than four).
fn log_ticks(lo: f64, hi: f64) -> Vec<f64> {
    let ticks = |mults: &[f64]| -> Vec<f64> {
        let (a, b) = (lo.log10().floor() as i32, hi.log10().ceil() as i32);
        (a..=b)
            .flat_map(|k| mults.iter().map(move |m| m * 10f64.powi(k)))
            .filter(|&v| v >= lo && v <= hi)
            .collect()
    };
    let t = ticks(&[1.0, 2.0, 5.0]);
    if t.len() >= 4 {
        t
    } else {
        ticks(&[1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 9.0])
    }
}

/// A point's label: its setting, cut to 28 characters.
fn short(s: &str) -> String {
    if s.chars().count() <= 28 {
        s.to_owned()
    } else {
        let mut t: String = s.chars().take(27).collect();
        t.push('…');
        t
    }
}

/// A chart value: positive, for log axes.
fn pos(v: f64) -> f64 {
    v.max(1e-6)
}

/// The axes of a curve's chart: which are logarithmic, and the ranges (x linear and log, y).
struct Axes {
    x_log: bool,
    y_log: bool,
    xr: std::ops::Range<f64>,
    xl: std::ops::Range<f64>,
    yr: std::ops::Range<f64>,
}

/// The axes of `curve`: logarithmic only over more than a decade (x also only where the curve
/// asks for it), padded around the points.
fn axes(curve: &Curve) -> Axes {
    let xs: Vec<f64> = curve.points.iter().map(|p| pos(p.x)).collect();
    let ys: Vec<f64> = curve.points.iter().map(|p| pos(p.y)).collect();
    let (x0, x1) = xs
        .iter()
        .fold((f64::INFINITY, 0.0f64), |(a, b), &x| (a.min(x), b.max(x)));
    let (y0, y1) = ys
        .iter()
        .fold((f64::INFINITY, 0.0f64), |(a, b), &y| (a.min(y), b.max(y)));
    // Log axes only over more than a decade: a narrower log range gets one tick or none.
    let y_log = y1 / y0 > 10.0;
    let x_log = curve.x_log && x1 / x0 > 10.0;
    let ypad = ((y1 - y0) * 0.1).max(y1 * 0.05).max(1e-6);
    let yr = if y_log {
        (y0 / 1.5)..(y1 * 1.5)
    } else {
        (y0 - ypad).max(0.0)..(y1 + ypad)
    };
    let xpad = ((x1 - x0) * 0.1).max(x1 * 0.05).max(1e-3);
    let xr = (x0 - xpad).max(0.0)..x1 + xpad;
    let xl = (x0 / 1.5)..(x1 * 1.5);
    Axes {
        x_log,
        y_log,
        xr,
        xl,
        yr,
    }
}

/// Draws a curve as a PNG: one line per variant, its points joined in the order they were
/// measured and each labelled with its setting; an axis is logarithmic where its values span
/// more than a decade (and, for x, the curve asks for it), with eight value ticks a side.
pub fn chart(curve: &Curve, path: &Path) -> Result<()> {
    register_font()?;
    let (w, h) = (900u32, 560u32);
    let mut buf = vec![0u8; (w * h * 3) as usize];
    {
        let root = BitMapBackend::with_buffer(&mut buf, (w, h)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| anyhow::anyhow!("{e}"))?;
        let Axes {
            x_log,
            y_log,
            xr,
            xl,
            yr,
        } = axes(curve);
        let mut builder = ChartBuilder::on(&root);
        builder
            .caption(&curve.title, ("sans-serif", 20))
            .margin(15)
            .x_label_area_size(45)
            .y_label_area_size(70);
        let e = |e: plotters::drawing::DrawingAreaErrorKind<_>| anyhow::anyhow!("{e}");
        let (xt, yt) = (log_ticks(xl.start, xl.end), log_ticks(yr.start, yr.end));
        match (x_log, y_log) {
            (true, true) => draw(
                builder
                    .build_cartesian_2d(
                        xl.log_scale().with_key_points(xt),
                        yr.log_scale().with_key_points(yt),
                    )
                    .map_err(e)?,
                curve,
            )?,
            (true, false) => draw(
                builder
                    .build_cartesian_2d(xl.log_scale().with_key_points(xt), yr)
                    .map_err(e)?,
                curve,
            )?,
            (false, true) => draw(
                builder
                    .build_cartesian_2d(xr, yr.log_scale().with_key_points(yt))
                    .map_err(e)?,
                curve,
            )?,
            (false, false) => draw(builder.build_cartesian_2d(xr, yr).map_err(e)?, curve)?,
        }
        root.present().map_err(|e| anyhow::anyhow!("{e}"))?;
    }
    let img = raster_core::Buffer::from_vec(
        w,
        h,
        buf.chunks_exact(3).map(|c| [c[0], c[1], c[2]]).collect(),
    )
    .expect("size");
    raster_io::write_png_rgb8(path, &img)?;
    Ok(())
}

/// Draws the mesh, one line of labelled points per variant of `curve` (in order of first
/// appearance), and the legend onto `chart`.
fn draw<'a, 'b: 'a, X, Y>(
    mut chart: ChartContext<'a, BitMapBackend<'b>, Cartesian2d<X, Y>>,
    curve: &Curve,
) -> Result<()>
where
    X: Ranged<ValueType = f64> + ValueFormatter<f64>,
    Y: Ranged<ValueType = f64> + ValueFormatter<f64>,
{
    let mut variants: Vec<String> = Vec::new();
    for p in &curve.points {
        if !variants.contains(&p.variant) {
            variants.push(p.variant.clone());
        }
    }
    chart
        .configure_mesh()
        .x_desc(curve.x_label)
        .y_desc(curve.y_label)
        .x_labels(8)
        .y_labels(8)
        .x_label_formatter(&|v| tick(*v))
        .y_label_formatter(&|v| tick(*v))
        .draw()
        .map_err(|e| anyhow::anyhow!("{e}"))?;
    for (i, v) in variants.iter().enumerate() {
        let color = Palette99::pick(i).to_rgba();
        let pts: Vec<(f64, f64)> = curve
            .points
            .iter()
            .filter(|p| &p.variant == v)
            .map(|p| (pos(p.x), pos(p.y)))
            .collect();
        // Points are joined in the order of their knob setting, as measured.
        chart
            .draw_series(LineSeries::new(pts.clone(), color.stroke_width(2)))
            .map_err(|e| anyhow::anyhow!("{e}"))?
            .label(v.clone())
            .legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 20, y)], color.stroke_width(2))
            });
        chart
            .draw_series(pts.iter().map(|&p| Circle::new(p, 3, color.filled())))
            .map_err(|e| anyhow::anyhow!("{e}"))?;
        // Every point labelled with its setting.
        let labels: Vec<((f64, f64), String)> = curve
            .points
            .iter()
            .filter(|p| &p.variant == v)
            .map(|p| ((pos(p.x), pos(p.y)), short(&p.setting)))
            .collect();
        chart
            .draw_series(labels.into_iter().map(|(p, s)| {
                EmptyElement::at(p)
                    + Text::new(s, (5, -12), ("sans-serif", 11).into_font().color(&color))
            }))
            .map_err(|e| anyhow::anyhow!("{e}"))?;
    }
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .position(SeriesLabelPosition::LowerRight)
        .draw()
        .map_err(|e| anyhow::anyhow!("{e}"))?;
    Ok(())
}
