//! `cargo xtask render`: one scene, one method, a PNG (and on request the id and depth maps),
//! optionally timed.

use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Instant;

use anyhow::{Context, Result};

use crate::registry::line_method::LineMethod;
use crate::registry::method::Method;
use crate::scenes::resolve;

/// Arguments of `render`.
#[derive(Debug, clap::Args)]
pub struct RenderArgs {
    /// Scene file, or an embedded model's name.
    #[arg(default_value = "cornell_box")]
    scene: String,
    /// Hidden-surface method.
    #[arg(long, value_enum, default_value = "zbuffer")]
    method: Method,
    /// Image width (default: the scene's).
    #[arg(long)]
    width: Option<u32>,
    /// Image height (default: the scene's).
    #[arg(long)]
    height: Option<u32>,
    /// Output PNG (default: out/SCENE.png in the workspace).
    #[arg(short, long)]
    output: Option<PathBuf>,
    /// Also write the id map (RGBA PNG, CONVENTIONS.md).
    #[arg(long)]
    ids: Option<PathBuf>,
    /// Also write the depth map (raw little-endian f32).
    #[arg(long)]
    depth: Option<PathBuf>,
    /// Time the visibility pass: one warm-up, then N runs; prints one JSON line.
    #[arg(long, value_name = "N")]
    time: Option<u32>,
    /// Shading of the visible set.
    #[arg(long, value_enum, default_value = "flat")]
    shading: ShadingArg,
    /// Normals for Gouraud and Phong shading.
    #[arg(long, value_enum, default_value = "angle")]
    normals: NormalsArg,
    /// Crease angle (degrees) for vertex normals: sharper edges stay hard.
    #[arg(long, value_name = "DEG")]
    crease: Option<f64>,
    /// Wavelength samples of the model, 3 (RGB) to 9.
    #[arg(long, value_name = "N", default_value_t = 3)]
    spectral: usize,
    /// Interpolation across faces: screen space (the seed's) or perspective-correct.
    #[arg(long, value_enum, default_value = "screen")]
    interpolation: InterpolationArg,
    /// The specular term: Phong's (R.V)^n or Blinn's (N.H)^n.
    #[arg(long, value_enum, default_value = "phong")]
    specular: SpecularArg,
    /// Composite the surfaces behind by their materials' opacity (MTL `d`), front to back
    /// (`--method obuffer` only: its lists hold every surface along each ray).
    #[arg(long)]
    transparency: bool,
    /// Shadows in the local model: `raycast`, a shadow ray per light per pixel through the
    /// BVH (any surface blocks); `obuffer`, the light's own O-buffer at the shading points
    /// (a transparent surface tints its shadow by its `d`; equal to `raycast` where every
    /// material is opaque). Any hidden-surface method and shading; with `--transparency`
    /// every layer is shadowed.
    #[arg(long, value_enum, default_value = "none")]
    shadows: ShadowsArg,
    /// Section view: the world-space plane "NX,NY,NZ,D" removes every point x in front of it
    /// (NX x + NY y + NZ z + D > 0; on the plane is kept) and caps each closed object where it
    /// cuts it. `--method obuffer` decides it per pixel from its lists; every other method
    /// renders the geometrically sectioned scene. Ids and depths are the sectioned scene's.
    #[arg(long, value_name = "NX,NY,NZ,D", allow_hyphen_values = true, value_parser = parse_section)]
    section: Option<raster_core::SectionPlane>,
    /// The material of the section's caps: a material of the scene, by name (default: a red
    /// `section-cap`).
    #[arg(long, value_name = "NAME")]
    section_material: Option<String>,
    /// Antialias by Warnock's subdivision below the pixel, down to 2^LEVEL x 2^LEVEL
    /// sub-pixels (1 to 4; `--method warnock` only): each visible face weighted by the part
    /// of the pixel it covers. PNG or linear EXR.
    #[arg(long, value_name = "LEVEL")]
    antialias: Option<u32>,
    /// Rows per band of the scanline z-buffer (`--method scanline-zbuffer` only): its depth
    /// buffer holds width x ROWS values per band in flight (1: the one-scanline buffer).
    #[arg(long, value_name = "ROWS")]
    band: Option<u32>,
    /// Back-face removal's test (`--method convex-backface` only): the plane test at the eye
    /// (exact), or the lecture's angle test with the camera's one view direction (wrong for
    /// slanted faces near the edges of a wide perspective view; the report counts the faces
    /// on which the two disagree, `facing_disagreements`).
    #[arg(long, value_enum, default_value = "plane")]
    facing: FacingArg,
    /// Also write the visible fragments as SVG, one element per fragment with its face id
    /// (`--method weiler-atherton` only).
    #[arg(long, value_name = "FILE")]
    svg: Option<PathBuf>,
    /// Draw lines instead of surfaces, with this hidden-line method: the output (`-o`) is an
    /// SVG of the visible pieces (default out/SCENE.svg), or a PNG image of the drawing.
    #[arg(long, value_enum, value_name = "METHOD")]
    lines: Option<LineMethod>,
    /// Which edges a line drawing draws: every edge but those between coplanar faces, or
    /// silhouettes, boundaries and creases sharper than `--crease` (default 30 degrees).
    #[arg(long, value_enum, default_value = "feature")]
    edges: EdgesArg,
    /// Also draw the hidden pieces of a line drawing, dashed, in `<g id="hidden">`.
    #[arg(long)]
    hidden: bool,
    /// Global illumination instead of the local model over a visible set: `raytrace`
    /// (Whitted: shadows, reflection, refraction).
    #[arg(long, value_enum, value_name = "METHOD")]
    global: Option<GlobalArg>,
    /// Ray tracing: bounces (the primary ray is depth 0; 0 is ray casting with shadows).
    #[arg(long, value_name = "D", default_value_t = 5)]
    max_depth: u32,
    /// Ray tracing: rays whose weight falls below W are not traced (0: no cut-off).
    #[arg(long, value_name = "W", default_value_t = 1e-3)]
    min_weight: f32,
    /// Ray tracing: samples per pixel, stratified (1: the pixel centre).
    #[arg(long, value_name = "N", default_value_t = 1)]
    spp: u32,
    /// Ray tracing: one sample per pixel, then `--spp` (at least 4) where neighbours differ.
    #[arg(long)]
    adaptive: bool,
    /// Ray tracing: weight illum 4 and 6 by Fresnel reflectance, as illum 7 is.
    #[arg(long)]
    fresnel: bool,
    /// Ray tracing: shadow rays pass transmissive surfaces, attenuated by 1 - d
    /// (non-physical; by default they block).
    #[arg(long)]
    shadow_transmission: bool,
    /// Radiosity: the solver.
    #[arg(long, value_enum, default_value = "gauss-seidel")]
    solver: SolverArg,
    /// Radiosity: how form factors are computed.
    #[arg(long, value_enum, default_value = "hemicube")]
    form_factors: FormFactorsArg,
    /// Radiosity: pixels on a side of the hemicube's top face.
    #[arg(long, value_name = "N", default_value_t = 64)]
    hemicube_resolution: u32,
    /// Radiosity: sample points per patch of the ray-cast and analytic form factors.
    #[arg(long, value_name = "N", default_value_t = 4)]
    ff_samples: u32,
    /// Radiosity: hierarchical radiosity with this refinement epsilon (the largest form
    /// factor a link carries), on root patches of --max-area (default: the scene's area /
    /// 50 then), subdividing down to --min-area.
    #[arg(long, value_name = "EPSILON")]
    hierarchical: Option<f64>,
    /// Radiosity: with --hierarchical, elements this small are not subdivided (default:
    /// the scene's area / 100000).
    #[arg(long, value_name = "A")]
    min_area: Option<f64>,
    /// Radiosity: largest patch area (default: the scene's area / 1500).
    #[arg(long, value_name = "A")]
    max_area: Option<f64>,
    /// Radiosity: cut four-sided faces into a regular grid instead of refining them.
    #[arg(long)]
    regular_quads: bool,
    /// Radiosity: write one row per face (face id, area, mean radiosity R G B) as CSV.
    #[arg(long, value_name = "FILE.csv")]
    faces: Option<PathBuf>,
    /// Radiosity: save the solution, to display it later with --load.
    #[arg(long, value_name = "FILE")]
    save: Option<PathBuf>,
    /// Radiosity: display a saved solution from this scene's camera (or `--eye` and
    /// `--target`), without solving.
    #[arg(long, value_name = "FILE")]
    load: Option<PathBuf>,
    /// Radiosity: move the camera's eye to X,Y,Z (world units) for the display.
    #[arg(long, value_name = "X,Y,Z", value_parser = parse_point)]
    eye: Option<glam::DVec3>,
    /// Radiosity: aim the camera at X,Y,Z for the display.
    #[arg(long, value_name = "X,Y,Z", value_parser = parse_point)]
    target: Option<glam::DVec3>,
}

fn parse_point(s: &str) -> Result<glam::DVec3, String> {
    let v: Vec<f64> = s
        .split(',')
        .map(|x| x.trim().parse::<f64>().map_err(|e| format!("`{x}`: {e}")))
        .collect::<Result<_, _>>()?;
    match v[..] {
        [x, y, z] if v.iter().all(|c| c.is_finite()) => Ok(glam::DVec3::new(x, y, z)),
        _ => Err("expected three finite numbers X,Y,Z".into()),
    }
}

fn parse_section(s: &str) -> Result<raster_core::SectionPlane, String> {
    raster_core::SectionPlane::parse(s).map_err(|e| e.to_string())
}

/// `--global`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum GlobalArg {
    /// Whitted ray tracing (the `raytrace` crate).
    Raytrace,
    /// Radiosity (the `radiosity` crate), solved once and displayed by Gouraud shading.
    Radiosity,
}

/// `--solver`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum SolverArg {
    /// Jacobi iteration.
    Jacobi,
    /// Gauss-Seidel iteration.
    GaussSeidel,
    /// Progressive refinement (shooting).
    Progressive,
}

/// `--form-factors`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum FormFactorsArg {
    /// Cohen and Greenberg's hemicube (`--hemicube-resolution`).
    Hemicube,
    /// Point-to-polygon form factors with ray-cast visibility (`--ff-samples`).
    Raycast,
    /// The exact point-to-polygon form factor, unoccluded (`--ff-samples`).
    Analytic,
}

/// `--facing`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum FacingArg {
    /// The plane test at the eye.
    Plane,
    /// The angle test with one view direction.
    Angle,
}

/// `--edges`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum EdgesArg {
    /// Every edge but those between coplanar faces.
    All,
    /// Silhouettes, boundaries and creases.
    Feature,
}

/// `--shading`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum ShadingArg {
    /// One evaluation per face.
    Flat,
    /// Intensities at the corners, interpolated.
    Gouraud,
    /// Normals interpolated, the model per pixel.
    Phong,
}

/// `--shadows`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, clap::ValueEnum)]
pub enum ShadowsArg {
    /// No shadows (every light reaches every point).
    #[default]
    None,
    /// A shadow ray per light per pixel through the BVH.
    Raycast,
    /// The light's O-buffer at the shading points (transparent surfaces tint).
    Obuffer,
}

impl ShadowsArg {
    /// The library's value.
    #[must_use]
    pub fn shadows(self) -> shading_local::Shadows {
        match self {
            ShadowsArg::None => shading_local::Shadows::None,
            ShadowsArg::Raycast => shading_local::Shadows::Raycast,
            ShadowsArg::Obuffer => shading_local::Shadows::OBuffer,
        }
    }
}

/// `--normals`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum NormalsArg {
    /// Face normals.
    Face,
    /// Plain average of the faces around a vertex (the seed's).
    Average,
    /// Area-weighted.
    Area,
    /// Angle-weighted.
    Angle,
    /// The OBJ file's `vn` (face normals where absent).
    Obj,
}

/// `--interpolation`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum InterpolationArg {
    /// Linear in the image; over polygons by scanlines; incrementally along each span.
    Screen,
    /// The same, every pixel by its closed form.
    ScreenClosed,
    /// Perspective-correct over triangles.
    Perspective,
}

/// `--specular`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum SpecularArg {
    /// (R.V)^n.
    Phong,
    /// (N.H)^n.
    Blinn,
}

impl RenderArgs {
    /// The shading options these arguments ask for.
    pub fn shade_options(&self) -> shading_local::ShadeOptions {
        use raster_core::{NormalSource, NormalWeighting};
        shading_local::ShadeOptions {
            shading: match self.shading {
                ShadingArg::Flat => shading_local::Shading::Flat,
                ShadingArg::Gouraud => shading_local::Shading::Gouraud,
                ShadingArg::Phong => shading_local::Shading::Phong,
            },
            normals: match self.normals {
                NormalsArg::Face => NormalSource::Face,
                NormalsArg::Average => NormalSource::Vertex(NormalWeighting::Average),
                NormalsArg::Area => NormalSource::Vertex(NormalWeighting::Area),
                NormalsArg::Angle => NormalSource::Vertex(NormalWeighting::Angle),
                NormalsArg::Obj => NormalSource::Obj,
            },
            crease: self.crease,
            interpolation: match self.interpolation {
                InterpolationArg::Screen => shading_local::Interpolation::Screen,
                InterpolationArg::ScreenClosed => shading_local::Interpolation::ScreenClosed,
                InterpolationArg::Perspective => shading_local::Interpolation::Perspective,
            },
            samples: self.spectral,
            model: shading_local::ModelOptions {
                specular: match self.specular {
                    SpecularArg::Phong => shading_local::SpecularModel::Phong,
                    SpecularArg::Blinn => shading_local::SpecularModel::BlinnPhong,
                },
                skip_unneeded: true,
            },
        }
    }
}

/// Median, min and max of timings (ms).
fn stats(mut t: Vec<f64>) -> (f64, f64, f64) {
    t.sort_by(f64::total_cmp);
    let n = t.len();
    let median = if n % 2 == 1 {
        t[n / 2]
    } else {
        (t[n / 2 - 1] + t[n / 2]) / 2.0
    };
    (median, t[0], t[n - 1])
}

/// The JSON timing line of `--time`.
fn timing_line(scene: &str, method: &str, view: &raster_core::View<'_>, t: Vec<f64>) -> String {
    let n = t.len();
    let (median, min, max) = stats(t);
    format!(
        "{{\"scene\":\"{scene}\",\"method\":\"{method}\",\"width\":{},\"height\":{},\"triangles\":{},\"threads\":{},\"runs\":{n},\"median_ms\":{median:.3},\"min_ms\":{min:.3},\"max_ms\":{max:.3}}}",
        view.width(),
        view.height(),
        view.scene().triangles().len(),
        rayon::current_num_threads(),
    )
}

/// Runs `render --lines`: a line drawing as SVG.
fn run_lines(a: &RenderArgs, lm: LineMethod) -> Result<ExitCode> {
    check_output(
        a,
        &["svg", "png"],
        "a line drawing is written as SVG (-o FILE.svg) or as an image of it (-o FILE.png)",
    )?;
    anyhow::ensure!(
        a.svg.is_none() && !a.transparency && a.shadows == ShadowsArg::None,
        "--svg, --transparency and --shadows draw surfaces; --lines draws lines"
    );
    let s = resolve(&a.scene)?.sized(a.width, a.height);
    let view = s.shot.view().with_context(|| format!("scene {}", s.name))?;
    let edges = match a.edges {
        EdgesArg::All => raster_core::EdgeSelection::All,
        EdgesArg::Feature => raster_core::EdgeSelection::Feature {
            crease_deg: a.crease.unwrap_or(30.0),
        },
    };
    let method = lm.instance(edges);
    let start = Instant::now();
    let mut rendered = method.render_checked(&view)?;
    let first_ms = start.elapsed().as_secs_f64() * 1e3;
    time_runs(a, &s.name, method.name(), &view, &mut rendered, || {
        method.render(&view)
    });
    let out = output_path(a, &s.name, "svg")?;
    let visible = rendered.lines.polylines(true);
    if out
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("png"))
    {
        raster_io::write_image(&out, &rendered.lines.raster(a.hidden))?;
    } else {
        let hidden = a.hidden.then(|| rendered.lines.polylines(false));
        raster_io::write_svg_lines(
            &out,
            view.width(),
            view.height(),
            &visible,
            hidden.as_deref(),
        )?;
    }
    out!(
        "drew {} with {} at {}x{} in {:.1} ms (first run): {}; {}",
        s.name,
        method.name(),
        view.width(),
        view.height(),
        first_ms,
        rendered.lines,
        rendered.report
    );
    out!(
        "wrote {} ({} visible polylines)",
        out.display(),
        visible.len()
    );
    Ok(ExitCode::SUCCESS)
}

/// The ray tracer's options from the arguments.
pub fn trace_options(a: &RenderArgs) -> raytrace::TraceOptions {
    let shade = a.shade_options();
    raytrace::TraceOptions {
        max_depth: a.max_depth,
        min_weight: a.min_weight,
        spp: a.spp,
        adaptive: a.adaptive,
        fresnel: a.fresnel,
        shadow_transmission: a.shadow_transmission,
        normals: shade.normals,
        crease: shade.crease.or(raytrace::TraceOptions::default().crease),
        samples: shade.samples,
        model: shade.model,
        ..raytrace::TraceOptions::default()
    }
}

/// Runs `render --global raytrace`.
fn run_raytrace(a: &RenderArgs) -> Result<ExitCode> {
    anyhow::ensure!(
        a.svg.is_none() && !a.transparency && a.ids.is_none() && a.depth.is_none(),
        "--svg, --transparency, --ids and --depth belong to surface methods, not to --global raytrace"
    );
    anyhow::ensure!(
        a.shadows == ShadowsArg::None,
        "--shadows belongs to the local model over a visible set; --global raytrace traces its own \
         shadow rays (see --shadow-transmission)"
    );
    let s = resolve(&a.scene)?.sized(a.width, a.height);
    let out = image_output(a, &s.name)?;
    let tracer = raytrace::Tracer::new(&s.shot.scene, trace_options(a))?;
    let view = s.shot.view().with_context(|| format!("scene {}", s.name))?;
    let bar = indicatif::ProgressBar::new(u64::from(view.height()));
    bar.set_style(
        indicatif::ProgressStyle::with_template("{bar:40} {pos}/{len} rows {elapsed}")
            .expect("template"),
    );
    let start = Instant::now();
    let mut traced = tracer.render_with_progress(&view, &|rows| bar.inc(rows));
    let first_ms = start.elapsed().as_secs_f64() * 1e3;
    bar.finish_and_clear();
    time_runs(a, &s.name, "raytrace", &view, &mut traced, || {
        tracer.render(&view)
    });
    raster_io::write_image(&out, &traced.image)?;
    let c = &traced.counts;
    let secs = first_ms / 1e3;
    out!(
        "traced {} at {}x{} in {:.1} ms (first run): {} rays ({:.2} M/s): primary {}, shadow {}, reflection {}, refraction {}",
        s.name,
        view.width(),
        view.height(),
        first_ms,
        c.rays(),
        c.rays() as f64 / secs.max(1e-9) / 1e6,
        c.primary,
        c.shadow,
        c.reflection,
        c.refraction
    );
    out!("{}", c.report());
    out!("wrote {}", out.display());
    Ok(ExitCode::SUCCESS)
}

/// Refuses an `-o` whose extension is not one of `exts`, with `why` after the path.
fn check_output(a: &RenderArgs, exts: &[&str], why: &str) -> Result<()> {
    if let Some(o) = &a.output {
        let ext = o
            .extension()
            .and_then(|e| e.to_str())
            .map(str::to_ascii_lowercase);
        anyhow::ensure!(
            ext.as_deref().is_some_and(|e| exts.contains(&e)),
            "{}: {why}",
            o.display()
        );
    }
    Ok(())
}

/// The output path: `-o`, or out/NAME.EXT in the workspace; its folder made.
fn output_path(a: &RenderArgs, name: &str, ext: &str) -> Result<PathBuf> {
    let out = a
        .output
        .clone()
        .unwrap_or_else(|| crate::scenes::out_dir().join(format!("{name}.{ext}")));
    if let Some(dir) = out.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    }
    Ok(out)
}

const IMAGE_TYPES: &str =
    "unsupported image type: use .png (8-bit sRGB, clamped) or .exr (linear, unclamped)";

/// The output image path of a render (checked: PNG or EXR).
fn image_output(a: &RenderArgs, name: &str) -> Result<PathBuf> {
    check_output(a, &["png", "exr"], IMAGE_TYPES)?;
    output_path(a, name, "png")
}

/// `--time N`: N more runs of `again` after the first (`last` keeps the latest result),
/// and the JSON timing line.
fn time_runs<T>(
    a: &RenderArgs,
    scene: &str,
    method: &str,
    view: &raster_core::View<'_>,
    last: &mut T,
    mut again: impl FnMut() -> T,
) {
    if let Some(n) = a.time {
        let t: Vec<f64> = (0..n.max(1))
            .map(|_| {
                let s = Instant::now();
                *last = again();
                s.elapsed().as_secs_f64() * 1e3
            })
            .collect();
        out!("{}", timing_line(scene, method, view, t));
    }
}

/// The radiosity options from the arguments, for `scene`.
pub fn radiosity_options(a: &RenderArgs, scene: &raster_core::Scene) -> Result<radiosity::Options> {
    let total = radiosity::Mesh::new(scene, &radiosity::MeshOptions::default()).area();
    anyhow::ensure!(
        total > 0.0,
        "the scene has no face with an area: nothing for radiosity to solve"
    );
    let max_area = match a.max_area {
        Some(m) => {
            anyhow::ensure!(
                m.is_finite() && m > 0.0,
                "--max-area must be a positive number, not {m}"
            );
            m
        }
        None if a.hierarchical.is_some() => total / 50.0,
        None => total / 1500.0,
    };
    let hierarchy = match a.hierarchical {
        None => None,
        Some(eps) => {
            anyhow::ensure!(
                eps.is_finite() && eps > 0.0 && eps < 1.0,
                "--hierarchical takes an epsilon between 0 and 1, not {eps}"
            );
            let min_area = a.min_area.unwrap_or(total / 100_000.0);
            anyhow::ensure!(
                min_area.is_finite() && min_area > 0.0,
                "--min-area must be a positive number, not {min_area}"
            );
            Some(radiosity::Hierarchy {
                epsilon: eps,
                min_area,
                visibility_rays: a.ff_samples.max(1),
            })
        }
    };
    anyhow::ensure!(
        (2..=4096).contains(&a.hemicube_resolution),
        "--hemicube-resolution must be 2 to 4096, not {}",
        a.hemicube_resolution
    );
    anyhow::ensure!(
        (1..=65536).contains(&a.ff_samples),
        "--ff-samples must be 1 to 65536, not {}",
        a.ff_samples
    );
    Ok(radiosity::Options {
        mesh: radiosity::MeshOptions {
            max_area,
            regular_quads: a.regular_quads,
            ..radiosity::MeshOptions::default()
        },
        form_factors: match a.form_factors {
            FormFactorsArg::Hemicube => radiosity::FormFactors::Hemicube {
                resolution: a.hemicube_resolution,
            },
            FormFactorsArg::Raycast => radiosity::FormFactors::RayCast {
                samples: a.ff_samples,
            },
            FormFactorsArg::Analytic => radiosity::FormFactors::Analytic {
                samples: a.ff_samples,
            },
        },
        solver: match a.solver {
            SolverArg::Jacobi => radiosity::Solver::Jacobi,
            SolverArg::GaussSeidel => radiosity::Solver::GaussSeidel,
            SolverArg::Progressive => radiosity::Solver::Progressive,
        },
        samples: a.spectral,
        crease_deg: a.crease.unwrap_or(30.0),
        hierarchy,
        ..radiosity::Options::default()
    })
}

/// Runs `render --global radiosity`.
fn run_radiosity(a: &RenderArgs) -> Result<ExitCode> {
    anyhow::ensure!(
        a.svg.is_none() && !a.transparency && a.ids.is_none() && a.depth.is_none(),
        "--svg, --transparency, --ids and --depth belong to surface methods, not to --global radiosity"
    );
    anyhow::ensure!(
        a.shadows == ShadowsArg::None,
        "--shadows belongs to the local model over a visible set, not to --global radiosity"
    );
    let mut s = resolve(&a.scene)?.sized(a.width, a.height);
    let out = image_output(a, &s.name)?;
    let (w, h) = (s.shot.width, s.shot.height);
    if a.eye.is_some() || a.target.is_some() {
        let c = &s.shot.camera;
        s.shot.camera = raster_core::Camera::new(
            a.eye.unwrap_or(c.eye()),
            a.target.unwrap_or(c.target()),
            c.up(),
            c.projection(),
            c.near(),
            c.far(),
        )?;
    }
    if let Some(load) = &a.load {
        anyhow::ensure!(
            a.save.is_none() && a.faces.is_none(),
            "--load displays a saved solution: --save and --faces need a solve"
        );
        display_saved(load, &s.shot.camera, w, h, &out)?;
        return Ok(ExitCode::SUCCESS);
    }
    let options = radiosity_options(a, &s.shot.scene)?;
    let (solution, solve_ms) = solve(&s.shot.scene, &options)?;
    let t = Instant::now();
    let img = solution.render(&s.shot.camera, w, h)?;
    let display_ms = t.elapsed().as_secs_f64() * 1e3;
    raster_io::write_image(&out, &img)?;
    out!(
        "solved {} with {} in {solve_ms:.0} ms ({}), residual {:.1e}; displayed {w}x{h} in {display_ms:.1} ms",
        s.name,
        match options.hierarchy {
            Some(h) => format!(
                "hierarchical radiosity (epsilon {}, min area {})",
                h.epsilon, h.min_area
            ),
            None => format!(
                "{} form factors and {}",
                options.form_factors.name(),
                options.solver.name()
            ),
        },
        solution.report,
        solution.residual
    );
    if let Some(c) = solution.checks {
        out!(
            "form factors: reciprocity violated by {:.2e} (weighted; {:.2e} at most for one pair), row sums within {:.2e} of 1 on average ({:.2e} at most; below 1 where light leaves an open scene)",
            c.reciprocity,
            c.reciprocity_max,
            c.row_sum_mean_deviation,
            c.row_sum_max_deviation
        );
    }
    out!("wrote {}", out.display());
    if let Some(p) = &a.faces {
        write_face_means(p, &solution, s.shot.scene.face_count())?;
    }
    if let Some(p) = &a.save {
        save_solution(p, &solution)?;
    }
    Ok(ExitCode::SUCCESS)
}

/// `--load`: displays the saved solution `load` from `camera` at `w` x `h` into `out`,
/// without solving.
fn display_saved(
    load: &Path,
    camera: &raster_core::Camera,
    w: u32,
    h: u32,
    out: &Path,
) -> Result<()> {
    let file = raster_io::read_solution(&raster_io::FileSystem, load)?;
    let positions: Vec<glam::DVec3> = file
        .positions
        .iter()
        .map(|p| glam::DVec3::from(*p))
        .collect();
    let tris: Vec<[u32; 3]> = file.patches.iter().map(|p| p.vertices).collect();
    let corners: Vec<[[f32; 3]; 3]> = file.patches.iter().map(|p| p.corners).collect();
    let start = Instant::now();
    let img = radiosity::display::render_patches(&positions, &tris, &corners, camera, w, h)
        .with_context(|| format!("{}", load.display()))?;
    raster_io::write_image(out, &img)?;
    out!(
        "displayed {} ({} patches) at {w}x{h} in {:.1} ms, without solving",
        load.display(),
        tris.len(),
        start.elapsed().as_secs_f64() * 1e3
    );
    out!("wrote {}", out.display());
    Ok(())
}

/// Solves radiosity on `scene`, the stage on a spinner: the solution and the time (ms).
fn solve(
    scene: &raster_core::Scene,
    options: &radiosity::Options,
) -> Result<(radiosity::Solution, f64)> {
    let bar = indicatif::ProgressBar::new_spinner();
    bar.enable_steady_tick(std::time::Duration::from_millis(200));
    let start = Instant::now();
    let solution = radiosity::Solution::solve_with_progress(scene, options, &|stage| {
        bar.set_message(stage.to_owned());
    })?;
    let solve_ms = start.elapsed().as_secs_f64() * 1e3;
    bar.finish_and_clear();
    Ok((solution, solve_ms))
}

/// `--faces`: one CSV row per face (face id, area, mean radiosity R G B).
fn write_face_means(p: &Path, solution: &radiosity::Solution, faces: usize) -> Result<()> {
    let mut csv = String::from("face,area,r,g,b\n");
    for (f, (area, b)) in solution.face_means(faces).iter().enumerate() {
        csv += &format!("{f},{area},{},{},{}\n", b[0], b[1], b[2]);
    }
    raster_io::write_atomic(p, csv.as_bytes())?;
    out!("wrote {} (one row per face)", p.display());
    Ok(())
}

/// `--save`: the solution, to display later with `--load`.
fn save_solution(p: &Path, solution: &radiosity::Solution) -> Result<()> {
    let file = raster_io::SolutionFile {
        positions: solution
            .mesh
            .positions
            .iter()
            .map(|p| p.to_array())
            .collect(),
        patches: solution
            .mesh
            .patches
            .iter()
            .zip(&solution.rgb)
            .zip(&solution.corners)
            .map(|((p, b), c)| raster_io::SolutionPatch {
                vertices: p.vertices,
                face: p.face,
                area: p.area,
                radiosity: *b,
                corners: *c,
            })
            .collect(),
    };
    raster_io::write_solution(p, &file)?;
    out!(
        "wrote {} (the solution: --load it to display other views)",
        p.display()
    );
    Ok(())
}

/// Runs `render`: a line drawing (`--lines`), global illumination (`--global`), or a
/// hidden-surface method's visible set, shaded.
pub fn run(a: &RenderArgs) -> Result<ExitCode> {
    if let Some(c) = a.crease {
        anyhow::ensure!(
            c.is_finite() && (0.0..=180.0).contains(&c),
            "--crease must be an angle in degrees, 0 to 180, not {c}"
        );
    }
    if let Some(lm) = a.lines {
        return run_lines(a, lm);
    }
    match a.global {
        Some(GlobalArg::Raytrace) => return run_raytrace(a),
        Some(GlobalArg::Radiosity) => return run_radiosity(a),
        None => anyhow::ensure!(
            a.load.is_none()
                && a.save.is_none()
                && a.faces.is_none()
                && a.eye.is_none()
                && a.target.is_none(),
            "--load, --save, --faces, --eye and --target belong to --global radiosity"
        ),
    }
    run_surfaces(a)
}

/// Runs `render` with a hidden-surface method: the visible set (timed with `--time`),
/// shaded (composited with `--transparency`) into the image, then the files asked for.
fn run_surfaces(a: &RenderArgs) -> Result<ExitCode> {
    check_surface_args(a)?;
    if let Some(plane) = &a.section {
        return run_section(a, plane);
    }
    let s = resolve(&a.scene)?.sized(a.width, a.height);
    let shader = shading_local::Shader::new(&s.shot.scene, a.shade_options())
        .map_err(|e| anyhow::anyhow!("--spectral: {e}"))?;
    let view = s.shot.view().with_context(|| format!("scene {}", s.name))?;
    if a.method == Method::ScanlineZBuffer && streams(a) {
        return run_streamed(a, &s, &view, &shader, &scanline_zbuffer(a));
    }
    let method = configured(a);
    if let Some(why) = a.method.too_costly(&s.shot) {
        eprintln!(
            "warning: {} on {} means {why}; this will take a while",
            method.name(),
            s.name
        );
    }
    let start = Instant::now();
    let mut rendered = method.render_checked(&view)?;
    let first_ms = start.elapsed().as_secs_f64() * 1e3;
    time_runs(a, &s.name, method.name(), &view, &mut rendered, || {
        method.render(&view)
    });
    let out = output_path(a, &s.name, "png")?;
    let shade_start = Instant::now();
    let shadows = a.shadows.shadows();
    let shaded = if let Some(level) = a.antialias {
        let (image, report) = visibility_image::Warnock::antialias(&view, level, |v, vis| {
            shader.shade_shadowed(v, vis, shadows).image
        })
        .with_context(|| {
            format!(
                "--antialias {level}: the image {}x{} times 2^{level} passes the size caps",
                view.width(),
                view.height()
            )
        })?;
        shading_local::Shaded { image, report }
    } else if a.transparency {
        let lists =
            visibility_image::OBufferLists::build(&view, visibility_image::obuffer::DEFAULT_CAP)?;
        let layers: Vec<raster_core::VisibleSet> = (0..lists.depth_complexity())
            .map(|k| lists.layer(&view, k))
            .collect();
        shader.shade_layers_shadowed(&view, &layers, shadows)
    } else {
        shader.shade_shadowed(&view, &rendered.visible, shadows)
    };
    let shade_ms = shade_start.elapsed().as_secs_f64() * 1e3;
    raster_io::write_image(&out, &shaded.image)?;
    out!(
        "rendered {} with {} at {}x{} in {:.1} ms (first run): {}",
        s.name,
        method.name(),
        view.width(),
        view.height(),
        first_ms,
        rendered.report
    );
    out!(
        "shaded {:?} in {shade_ms:.1} ms: {}",
        a.shading,
        shaded.report
    );
    out!("wrote {}", out.display());
    if a.facing == FacingArg::Angle
        && let Some(n) = rendered
            .report
            .get("facing_disagreements")
            .filter(|&n| n > 0)
    {
        eprintln!(
            "warning: the angle test with one view direction misjudged {n} faces the plane test \
             decides otherwise; the image is wrong there"
        );
    }
    write_maps(a, &view, &rendered.visible)?;
    Ok(ExitCode::SUCCESS)
}

/// The scanline z-buffer with `--band`.
fn scanline_zbuffer(a: &RenderArgs) -> visibility_image::ScanlineZBuffer {
    visibility_image::ScanlineZBuffer::with_band(
        a.band
            .and_then(std::num::NonZeroU32::new)
            .unwrap_or(visibility_image::scanline_zbuffer::DEFAULT_BAND),
    )
}

/// The method `--method` names, with its flags (`--band`, `--facing`).
fn configured(a: &RenderArgs) -> Box<dyn raster_core::HiddenSurface> {
    match (a.method, a.facing) {
        (Method::ConvexBackface, FacingArg::Angle) => Box::new(visibility_object::ConvexBackface {
            facing: visibility_object::Facing::Angle,
        }),
        (Method::ScanlineZBuffer, _) => Box::new(scanline_zbuffer(a)),
        _ => a.method.instance(),
    }
}

/// Whether a scanline z-buffer render streams (bands rasterized, shaded and written as PNG
/// rows one after another, the whole frame never held): a PNG output without `--time`,
/// `--ids`, `--depth` or `--shadows`, which need the whole visible set (as EXR output does;
/// the lights' O-buffers gather every shading point; those take the whole-frame path).
fn streams(a: &RenderArgs) -> bool {
    let png = a.output.as_ref().is_none_or(|o| {
        o.extension()
            .and_then(|e| e.to_str())
            .is_some_and(|e| e.eq_ignore_ascii_case("png"))
    });
    png && a.time.is_none() && a.ids.is_none() && a.depth.is_none() && a.shadows == ShadowsArg::None
}

/// Adds `r`'s counters to `total`'s by name (appended where new), but for those that are
/// settings of the shading rather than counts (`lights`, `samples`, `specular_evaluated`):
/// those keep their value.
fn add_counters(total: &mut raster_core::Report, r: &raster_core::Report) {
    for &(k, v) in &r.counters {
        match total.counters.iter_mut().find(|c| c.0 == k) {
            Some(c) if matches!(k, "lights" | "samples" | "specular_evaluated") => c.1 = v,
            Some(c) => c.1 += v,
            None => total.add(k, v),
        }
    }
}

/// `render --method scanline-zbuffer` to a PNG: each band's visible set is shaded
/// ([`shading_local::Shader::shade_rows`], the same pixels as the whole frame's) and its
/// rows handed to the PNG encoder ([`raster_io::write_png_streamed`], atomic), so the
/// command holds one band at a time per band in flight, never the frame.
fn run_streamed(
    a: &RenderArgs,
    s: &crate::scenes::NamedShot,
    view: &raster_core::View<'_>,
    shader: &shading_local::Shader,
    szb: &visibility_image::ScanlineZBuffer,
) -> Result<ExitCode> {
    let out = output_path(a, &s.name, "png")?;
    let start = Instant::now();
    let mut shade_ms = 0.0;
    let mut shaded = raster_core::Report::default();
    let mut report = None;
    raster_io::write_png_streamed::<anyhow::Error>(&out, view.width(), view.height(), |rows| {
        // Bands are gathered into groups of whole STEP_BAND rows (where shading's walks start
        // afresh, so band-wise shading is the whole frame's), shaded and written as each
        // group completes: at most STEP_BAND + band rows wait.
        let (w, h) = (view.width(), view.height());
        let step = shading_local::STEP_BAND;
        let mut pending = Pending::default();
        let mut shade = |y0: u32, p: &mut Pending, n_rows: u32| -> Result<()> {
            let vis = p.take_rows(w, n_rows)?;
            let t = Instant::now();
            let sh = shader.shade_rows(view, y0, &vis);
            shade_ms += t.elapsed().as_secs_f64() * 1e3;
            add_counters(&mut shaded, &sh.report);
            Ok(rows.push_linear(sh.image.as_slice())?)
        };
        let mut next = 0u32;
        report = Some(szb.render_bands(view, |y0, band| -> Result<()> {
            pending.push(&band);
            let have = y0 + band.height() - next;
            let ready = if y0 + band.height() == h {
                have
            } else {
                have / step * step
            };
            if ready > 0 {
                shade(next, &mut pending, ready)?;
                next += ready;
            }
            Ok(())
        })?);
        Ok(())
    })?;
    let report = report.context("the bands ran")?;
    out!(
        "rendered {} with {} at {}x{} band by band, shaded and written as they came, in {:.1} ms: {}",
        s.name,
        raster_core::HiddenSurface::name(szb),
        view.width(),
        view.height(),
        start.elapsed().as_secs_f64() * 1e3,
        report
    );
    out!(
        "shaded {:?} in {shade_ms:.1} ms (bands summed): {shaded}",
        a.shading
    );
    out!("wrote {}", out.display());
    Ok(ExitCode::SUCCESS)
}

/// Rows of band visible sets waiting to be shaded (ids, depths, triangles), top first.
#[derive(Default)]
struct Pending {
    ids: Vec<u32>,
    depth: Vec<f32>,
    triangles: Vec<u32>,
}

impl Pending {
    /// Appends `band`'s rows (with its triangles, which the scanline z-buffer always gives).
    fn push(&mut self, band: &raster_core::VisibleSet) {
        self.ids.extend_from_slice(band.ids().as_slice());
        self.depth.extend_from_slice(band.depth().as_slice());
        if let Some(t) = band.triangles() {
            self.triangles.extend_from_slice(t.as_slice());
        }
    }

    /// The first `rows` rows as a visible set (with triangles where every band had them),
    /// the rest kept.
    fn take_rows(&mut self, w: u32, rows: u32) -> Result<raster_core::VisibleSet> {
        let n = (w * rows) as usize;
        let cut = |v: &mut Vec<u32>| -> Vec<u32> {
            let rest = v.split_off(n.min(v.len()));
            std::mem::replace(v, rest)
        };
        let ids = cut(&mut self.ids);
        let rest = self.depth.split_off(n.min(self.depth.len()));
        let depth = std::mem::replace(&mut self.depth, rest);
        let has_triangles = self.triangles.len() >= n;
        let tris = cut(&mut self.triangles);
        let buf = |v| raster_core::Buffer::from_vec(w, rows, v).context("a band's rows");
        let vis = raster_core::VisibleSet::from_parts(
            buf(ids)?,
            raster_core::Buffer::from_vec(w, rows, depth).context("a band's rows")?,
        )
        .context("a band's rows")?;
        Ok(if has_triangles {
            vis.with_triangles(buf(tris)?).context("a band's rows")?
        } else {
            vis
        })
    }
}

/// The arguments of a surface render that need one method: `-o` an image, `--transparency`
/// the O-buffer, `--svg` Weiler-Atherton.
fn check_surface_args(a: &RenderArgs) -> Result<()> {
    check_output(a, &["png", "exr"], IMAGE_TYPES)?;
    if a.transparency {
        anyhow::ensure!(
            a.method == Method::OBuffer,
            "--transparency composites the O-buffer's lists: use --method obuffer"
        );
    }
    if let Some(level) = a.antialias {
        anyhow::ensure!(
            a.method == Method::Warnock,
            "--antialias subdivides Warnock's areas below the pixel: use --method warnock"
        );
        anyhow::ensure!(
            (1..=visibility_image::warnock::MAX_ANTIALIAS_LEVEL).contains(&level),
            "--antialias takes a level of 1 to {}, not {level}",
            visibility_image::warnock::MAX_ANTIALIAS_LEVEL
        );
        anyhow::ensure!(
            !a.transparency,
            "--antialias and --transparency: one image at a time"
        );
    }
    if let Some(b) = a.band {
        anyhow::ensure!(
            a.method == Method::ScanlineZBuffer,
            "--band sets the scanline z-buffer's rows per band: use --method scanline-zbuffer"
        );
        anyhow::ensure!(
            (1..=raster_core::MAX_DIMENSION).contains(&b),
            "--band takes 1 to {} rows, not {b}",
            raster_core::MAX_DIMENSION
        );
    }
    if a.facing == FacingArg::Angle {
        anyhow::ensure!(
            a.method == Method::ConvexBackface,
            "--facing decides back-face removal's test: use --method convex-backface"
        );
    }
    if a.svg.is_some() {
        anyhow::ensure!(
            a.method == Method::WeilerAtherton,
            "--svg writes Weiler-Atherton's visible fragments: use --method weiler-atherton"
        );
    }
    Ok(())
}

/// `--ids`, `--svg` and `--depth`: the id map, the visible fragments and the depth map of
/// a surface render.
fn write_maps(
    a: &RenderArgs,
    view: &raster_core::View<'_>,
    visible: &raster_core::VisibleSet,
) -> Result<()> {
    if let Some(p) = &a.ids {
        raster_io::write_ids_png(p, visible.ids())?;
        out!("wrote {} (id map)", p.display());
    }
    if let Some(p) = &a.svg {
        let (frags, _) = visibility_image::WeilerAtherton::fragments(view);
        let regions: Vec<raster_io::SvgRegion> = frags
            .iter()
            .map(|f| raster_io::SvgRegion {
                face: f.face,
                contours: f.contours_px(),
            })
            .collect();
        raster_io::write_svg_polygons(p, view.width(), view.height(), &regions)?;
        out!("wrote {} ({} fragments)", p.display(), regions.len());
    }
    if let Some(p) = &a.depth {
        raster_io::write_depth(p, visible.depth())?;
        out!("wrote {} (depth, f32 little-endian)", p.display());
    }
    Ok(())
}

/// `render --section`: the sectioned scene's visible set (per pixel from the O-buffer's
/// lists with `--method obuffer`, else the method on the geometrically sectioned scene),
/// shaded, then the files asked for.
fn run_section(a: &RenderArgs, plane: &raster_core::SectionPlane) -> Result<ExitCode> {
    anyhow::ensure!(
        !a.transparency && a.antialias.is_none() && a.svg.is_none() && a.time.is_none(),
        "--section draws one opaque image: not with --transparency, --antialias, --svg or --time"
    );
    let s = resolve(&a.scene)?.sized(a.width, a.height);
    let cap = match &a.section_material {
        None => raster_core::default_cap_material(),
        Some(name) => s
            .shot
            .scene
            .materials()
            .iter()
            .find(|m| &m.name == name)
            .cloned()
            .with_context(|| {
                let names: Vec<&str> = s
                    .shot
                    .scene
                    .materials()
                    .iter()
                    .map(|m| m.name.as_str())
                    .collect();
                format!(
                    "--section-material: {name:?} is not a material of {} ({names:?})",
                    s.name
                )
            })?,
    };
    let sec = s
        .shot
        .scene
        .sectioned(plane, &cap)
        .with_context(|| format!("--section on {}", s.name))?;
    let cut = raster_core::Shot {
        scene: sec.scene.clone(),
        camera: s.shot.camera,
        width: s.shot.width,
        height: s.shot.height,
    };
    let view = s.shot.view().with_context(|| format!("scene {}", s.name))?;
    let cut_view = cut.view().with_context(|| format!("scene {}", s.name))?;
    let shader = shading_local::Shader::new(&cut.scene, a.shade_options())
        .map_err(|e| anyhow::anyhow!("--spectral: {e}"))?;
    let start = Instant::now();
    let (name, rendered) = if a.method == Method::OBuffer {
        let r = visibility_image::OBufferSection { sectioned: &sec }.render(&view);
        ("obuffer-section", r)
    } else {
        let m = configured(a);
        (m.name(), m.render_checked(&cut_view)?)
    };
    let ms = start.elapsed().as_secs_f64() * 1e3;
    // Shadows fall in the sectioned scene: the caps cast them, what is removed does not.
    let shaded = shader.shade_shadowed(&cut_view, &rendered.visible, a.shadows.shadows());
    let out = output_path(a, &s.name, "png")?;
    raster_io::write_image(&out, &shaded.image)?;
    let r = sec.report;
    out!(
        "sectioned {}: {} faces split, {} removed, {} caps ({} open objects capped), {} cut objects uncapped, {} open chains, crossing points rounded by up to {:.1e}",
        s.name,
        r.split_faces,
        r.removed_faces,
        r.caps,
        r.open_capped,
        r.uncapped_objects,
        r.open_chains,
        r.max_rounding
    );
    out!(
        "rendered {} with {name} at {}x{} in {ms:.1} ms: {}",
        s.name,
        view.width(),
        view.height(),
        rendered.report
    );
    out!("wrote {}", out.display());
    write_maps(a, &cut_view, &rendered.visible)?;
    Ok(ExitCode::SUCCESS)
}
