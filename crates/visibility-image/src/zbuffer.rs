//! The z-buffer (Catmull 1974; Straßer 1974): for every polygon, every pixel centre inside
//! it, keep the nearest.
//!
//! Triangles come clipped and set up from [`View::raster_triangles`] (fixed-point edge
//! functions, top-left rule). They are binned into bands of rows, and bands are rasterized in
//! parallel, each visiting its triangles in scene order. Cost: O(n) setup plus O(covered
//! pixels); memory O(pixels). Depth is compared as nearness (1/depth, or -depth for
//! orthographic views) evaluated exactly in f64 from the plane of the unclipped triangle,
//! then rounded to the chosen [`DepthStorage`], so the other storages show the classic
//! precision loss. Ties: equal stored depth keeps the smaller triangle index (so the smaller
//! face id), so the result does not depend on drawing order or thread count; fragments outside `[near, far]` are rejected per
//! pixel (exactly as ray casting limits t). Degenerate triangles (zero area on screen,
//! edge-on to the eye) are skipped and counted. Back faces are culled only where that is
//! exact (closed, outward-oriented objects wholly beyond the near plane), decided once per
//! view from the scene's traits and counted (`backfaces_culled`).

use raster_core::{Domain, HiddenSurface, Rendered, Report, Requirement, View};

use raster_core::bands::{BAND, Bins, clamp_depth, render_bands};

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
        render_with(view, &cull, q)
    }
}

fn render_with(
    view: &View<'_>,
    cull: &[bool],
    quantize: impl Fn(f64) -> f64 + Sync + Send + Copy,
) -> Rendered {
    let h = view.height();
    let (tris, prep) = view.raster_triangles_culled(cull);
    let bins = Bins::new(&tris, h);
    let (kmin, kmax) = view.nearness_range();
    let (visible, fragments) = render_bands(view, |b, out| {
        let y_lo = out.y0;
        let y_hi = (y_lo + BAND).min(h);
        let w = out.width;
        let mut near = vec![f64::NEG_INFINITY; out.triangle.len()];
        let mut frags = 0u64;
        for &i in bins.band(b) {
            let t = &tris[i as usize];
            let plane = t.nearness;
            t.for_each_pixel(y_lo, y_hi, |x, y| {
                frags += 1;
                let k = plane.at_centre(x, y);
                if !(k >= kmin && k <= kmax) {
                    return;
                }
                let s = quantize(k);
                let p = ((y - y_lo) * w + x) as usize;
                // Ties: the smaller triangle index, so the smaller face id (triangles are in
                // face order).
                if s > near[p] || (s == near[p] && t.triangle < out.triangle[p]) {
                    near[p] = s;
                    out.put(x, y, t.triangle, k);
                }
            });
        }
        frags
    });
    let mut report = Report::default();
    report.add("triangles", prep.triangles);
    report.add("culled", prep.culled);
    report.add("backfaces_culled", prep.backfaces_culled);
    report.add("clipped", prep.clipped);
    report.add("degenerate", prep.degenerate);
    report.add("empty", prep.empty);
    report.add("raster_triangles", prep.raster_triangles);
    report.add("fragments", fragments);
    Rendered { visible, report }
}
