//! The z-buffer (Catmull 1974; Straßer 1974): for every polygon, every pixel centre inside
//! it, keep the nearest.
//!
//! Triangles come clipped, set up and binned by stripes of 32 rows from
//! [`View::binned_triangles`] (fixed-point edge functions, top-left rule; one vertex stage
//! for all triangles; triangles whose bounds hold no centre rejected before any set-up; small
//! triangles, at most four centres in their bounds, already resolved to the pixel fragments
//! they cover, which is most of a dense mesh). Stripes are rasterized in parallel, each
//! testing its fragments, then walking its triangles' spans (branch-free for narrow ones).
//! Cost: O(n) setup plus O(covered pixels); memory O(pixels) plus the binned triangles. Depth is compared as nearness (1/depth, or -depth for
//! orthographic views) evaluated exactly in f64 from the plane of the unclipped triangle,
//! then rounded to the chosen [`DepthStorage`], so the other storages show the classic
//! precision loss. Ties: equal stored depth keeps the smaller triangle index (so the smaller
//! face id), so the result does not depend on drawing order or thread count; fragments outside `[near, far]` are rejected per
//! pixel (exactly as ray casting limits t). Degenerate triangles (zero area on screen,
//! edge-on to the eye) are skipped and counted. Back faces are culled only where that is
//! exact (closed, outward-oriented objects wholly beyond the near plane), decided once per
//! view from the scene's traits and counted (`backfaces_culled`).

use raster_core::visible::NO_TRIANGLE;
use raster_core::{
    BinnedTriangles, Domain, HiddenSurface, Rendered, Report, Requirement, ScreenPlane, View,
};

use raster_core::bands::{BandOut, clamp_depth, render_bands_of};

/// How depth is stored in the buffer (the z-buffer's quality knob).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum DepthStorage {
    /// f64 nearness: the exact reference (the default).
    #[default]
    F64,
    /// f32 view depth (linear).
    F32Linear,
    /// f32 reversed z (1 at near, 0 at far; the modern D32F setup).
    F32Reversed,
    /// 24-bit fixed-point window z (the classic D24 buffer).
    Fixed24,
    /// 16-bit fixed-point window z.
    Fixed16,
}

impl DepthStorage {
    /// Every storage, most precise first.
    pub const ALL: [DepthStorage; 5] = [
        DepthStorage::F64,
        DepthStorage::F32Linear,
        DepthStorage::F32Reversed,
        DepthStorage::Fixed24,
        DepthStorage::Fixed16,
    ];
    /// Stable name for tables and the command line.
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            DepthStorage::F64 => "f64",
            DepthStorage::F32Linear => "f32-linear",
            DepthStorage::F32Reversed => "f32-reversed",
            DepthStorage::Fixed24 => "fixed24",
            DepthStorage::Fixed16 => "fixed16",
        }
    }

    /// The stored value of nearness `k` (larger is nearer after rounding too).
    fn quantizer(self, view: &View<'_>) -> impl Fn(f64) -> f64 + Sync + Send + Copy {
        let (n, f) = (view.camera().near(), view.camera().far());
        let persp = view.camera().is_perspective();
        let storage = self;
        move |k: f64| {
            // Window z in [0, 1], 0 at near, 1 at far; with an infinite far plane its limit,
            // 1 - near / depth (perspective only: the domain refuses orthographic views).
            let window = |k: f64| {
                if persp {
                    if f.is_finite() {
                        f * (1.0 - n * k) / (f - n)
                    } else {
                        1.0 - n * k
                    }
                } else {
                    (-k - n) / (f - n)
                }
            };
            match storage {
                DepthStorage::F64 => k,
                DepthStorage::F32Linear => {
                    let d = if persp { 1.0 / k } else { -k };
                    -f64::from(clamp_depth(d))
                }
                DepthStorage::F32Reversed => f64::from((1.0 - window(k)) as f32),
                DepthStorage::Fixed24 => -(window(k) * f64::from((1u32 << 24) - 1)).round(),
                DepthStorage::Fixed16 => -(window(k) * f64::from((1u32 << 16) - 1)).round(),
            }
        }
    }
}

/// The z-buffer method.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ZBuffer {
    /// Depth storage.
    pub depth: DepthStorage,
    /// Leave out back faces where that is exact (closed, outward objects entirely beyond the
    /// near plane: [`View::backface_cullable`]); never changes the result.
    pub cull_backfaces: bool,
}

impl Default for ZBuffer {
    fn default() -> Self {
        Self {
            depth: DepthStorage::F64,
            cull_backfaces: true,
        }
    }
}

impl HiddenSurface for ZBuffer {
    fn name(&self) -> &'static str {
        "zbuffer"
    }

    /// Exact with the default f64 storage; the other storages are the precision knob.
    fn exact(&self) -> bool {
        self.depth == DepthStorage::F64
    }

    /// Runs everywhere; the window-depth storages need a finite depth range, which an
    /// orthographic view with an infinite far plane lacks (perspective views use the window
    /// depth's limit).
    fn domain(&self) -> Domain {
        match self.depth {
            DepthStorage::F64 | DepthStorage::F32Linear => Domain::ANY,
            _ => Domain(&[Requirement::FiniteOrthographicRange]),
        }
    }

    fn render(&self, view: &View<'_>) -> Rendered {
        let q = self.depth.quantizer(view);
        let cull = if self.cull_backfaces {
            view.backface_cullable()
        } else {
            Vec::new()
        };
        render_with(view, self.depth == DepthStorage::F64, &cull, q)
    }
}

/// Rows per stripe of the binned triangle stage and of the parallel raster pass: 32 rows of
/// a 1920-pixel image keep the stripe's nearness and triangle buffers (740 KB) in L2.
pub(crate) const STRIPE: u32 = 32;

/// One stripe's depth test: the stored (quantized) nearness per pixel beside the band's
/// output; with f64 storage (`near` empty) the band's own exact nearness is the stored value.
struct StripeDepth<'o, 'b, Q> {
    near: Vec<f64>,
    out: &'o mut BandOut<'b>,
    kmin: f64,
    kmax: f64,
    quantize: Q,
    fragments: u64,
}

impl<Q: Fn(f64) -> f64> StripeDepth<'_, '_, Q> {
    /// Tests the run `x0..=x1` of row `y` covered by triangle `t` with nearness plane
    /// `plane`: with f64 storage one tight loop over the row's slices, the nearness of each
    /// centre evaluated as [`ScreenPlane::at_centre`] does (the same operations in the same
    /// order, so the same bits).
    #[inline(always)]
    fn span(&mut self, y: u32, x0: u32, x1: u32, t: u32, plane: &ScreenPlane) {
        if !self.near.is_empty() {
            for x in x0..=x1 {
                self.test(x, y, t, plane.at_centre(x, y));
            }
            return;
        }
        self.fragments += u64::from(x1 - x0 + 1);
        let row = ((y - self.out.y0) * self.out.width) as usize;
        let (a, c) = (row + x0 as usize, row + x1 as usize);
        let yb = plane.b * (f64::from(y) + 0.5);
        let (kmin, kmax) = (self.kmin, self.kmax);
        let tri = &mut self.out.triangle[a..=c];
        let near = &mut self.out.nearness[a..=c];
        for (i, (tp, np)) in tri.iter_mut().zip(near.iter_mut()).enumerate() {
            let x = x0 + i as u32;
            let k = plane.a * (f64::from(x) + 0.5) + yb + plane.c;
            if !(k >= kmin && k <= kmax) {
                continue;
            }
            let old = *tp;
            if old == NO_TRIANGLE || k > *np || (k == *np && t < old) {
                *tp = t;
                *np = k;
            }
        }
    }

    /// Tests the fragment of triangle `t` at pixel `(x, y)` with exact nearness `k`.
    #[inline(always)]
    fn test(&mut self, x: u32, y: u32, t: u32, k: f64) {
        self.fragments += 1;
        if !(k >= self.kmin && k <= self.kmax) {
            return;
        }
        let p = ((y - self.out.y0) * self.out.width + x) as usize;
        // Ties: the smaller triangle index, so the smaller face id (triangles are in face
        // order).
        if self.near.is_empty() {
            let old = self.out.triangle[p];
            let n = self.out.nearness[p];
            if old == NO_TRIANGLE || k > n || (k == n && t < old) {
                self.out.put(x, y, t, k);
            }
            return;
        }
        let s = (self.quantize)(k);
        if s > self.near[p] || (s == self.near[p] && t < self.out.triangle[p]) {
            self.near[p] = s;
            self.out.put(x, y, t, k);
        }
    }
}

/// Rasterizes rows `out.y0..y_hi` of stripe `s` of `binned` into `out`: the stripe's pixel fragments in those rows, then its triangles' spans there,
/// each kept where it is nearer within `[kmin, kmax]` (`near` empty: exact f64 nearness;
/// otherwise one quantized value per pixel of `out`). Returns the fragments tested. The
/// z-buffer runs it once per stripe, the scanline z-buffer once per band of a stripe.
#[allow(clippy::too_many_arguments)]
pub(crate) fn fill_rows(
    binned: &BinnedTriangles,
    s: usize,
    y_hi: u32,
    out: &mut BandOut<'_>,
    (kmin, kmax): (f64, f64),
    near: Vec<f64>,
    quantize: impl Fn(f64) -> f64,
) -> u64 {
    let y_lo = out.y0;
    let mut depth = StripeDepth {
        near,
        out,
        kmin,
        kmax,
        quantize,
        fragments: 0,
    };
    for f in binned.fragments(s) {
        if (y_lo..y_hi).contains(&f.y) {
            depth.test(f.x, f.y, f.triangle, f.nearness);
        }
    }
    for t in binned.triangles(s) {
        let plane = t.nearness;
        t.for_each_span(y_lo, y_hi, |y, x0, x1| {
            depth.span(y, x0, x1, t.triangle, &plane)
        });
    }
    depth.fragments
}

fn render_with(
    view: &View<'_>,
    exact: bool,
    cull: &[bool],
    quantize: impl Fn(f64) -> f64 + Sync + Send + Copy,
) -> Rendered {
    let h = view.height();
    let (binned, prep) = view.binned_triangles(cull, STRIPE);
    let (kmin, kmax) = view.nearness_range();
    let (visible, fragments) = render_bands_of(view, STRIPE, |b, out| {
        let y_hi = (out.y0 + STRIPE).min(h);
        let near = if exact {
            Vec::new()
        } else {
            vec![f64::NEG_INFINITY; out.triangle.len()]
        };
        fill_rows(&binned, b, y_hi, out, (kmin, kmax), near, quantize)
    });
    let mut report = Report::default();
    for (name, n) in prep.named() {
        report.add(name, n);
    }
    report.add("fragments", fragments);
    Rendered { visible, report }
}
