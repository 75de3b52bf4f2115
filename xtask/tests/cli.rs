//! The runner from the outside: outputs (images compared pixel for pixel with the library's
//! renders of the same scene and options), errors, and that a failing render leaves an
//! existing output file untouched.

use std::process::Command;

fn xtask(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_xtask"))
        .args(args)
        .output()
        .expect("xtask runs")
}

#[test]
fn render_writes_the_png_id_map_and_depth() {
    let dir = tempfile::tempdir().unwrap();
    let png = dir.path().join("c.png");
    let ids = dir.path().join("c.ids.png");
    let depth = dir.path().join("c.f32");
    let o = xtask(&[
        "render",
        "cornell_box",
        "--width",
        "64",
        "--height",
        "48",
        "--method",
        "raycast",
        "-o",
        png.to_str().unwrap(),
        "--ids",
        ids.to_str().unwrap(),
        "--depth",
        depth.to_str().unwrap(),
        "--time",
        "2",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let stdout = String::from_utf8_lossy(&o.stdout);
    let json = stdout
        .lines()
        .find(|l| l.starts_with('{'))
        .expect("a timing line");
    assert!(
        json.contains("\"method\":\"raycast\"") && json.contains("\"median_ms\":"),
        "{json}"
    );
    assert!(stdout.contains("wrote"), "{stdout}");
    let id_map = raster_io::read_ids_png(&ids).unwrap();
    let d = raster_io::read_depth(&depth, 64, 48).unwrap();
    // The id map is the ray-cast visible set of the embedded Cornell box.
    let shot = testkit::scenes::cornell_box(64, 48);
    let view = shot.view().unwrap();
    let want = raster_core::HiddenSurface::render(&visibility_image::RayCast, &view).visible;
    assert_eq!(&id_map, want.ids());
    assert_eq!(&d, want.depth());
    assert_eq!(image_size(&png), (64, 48));
    // The image is that visible set shaded with the default options.
    let shader =
        shading_local::Shader::new(&shot.scene, shading_local::ShadeOptions::default()).unwrap();
    assert_png_is(&png, &shader.shade(&view, &want).image);
}

/// The PNG at `p`, decoded, against the library's linear image `want` encoded as the
/// renderer writes it (8-bit sRGB, clamped): the same pixels, every one.
fn assert_png_is(p: &std::path::Path, want: &raster_core::Buffer<[f32; 3]>) {
    use raster_core::Framebuffer as _;
    let got = raster_io::read_png_rgb8(p).unwrap();
    assert_eq!(
        (got.width(), got.height()),
        (want.width(), want.height()),
        "{}",
        p.display()
    );
    let differ = got
        .as_slice()
        .iter()
        .zip(want.as_slice())
        .filter(|(g, w)| **g != w.map(raster_io::images::linear_to_srgb8))
        .count();
    assert_eq!(
        differ,
        0,
        "{}: {differ} pixels differ from the library's",
        p.display()
    );
}

/// The row of `scene`, `method` against `reference` in a verify table: its equal, tie and
/// mismatch counts.
fn verify_row(stdout: &str, scene: &str, method: &str, reference: &str) -> (u64, u64, u64) {
    let head = format!("| {scene} | {method} | {reference} |");
    let line = stdout
        .lines()
        .find(|l| l.starts_with(&head))
        .unwrap_or_else(|| panic!("no row {head} in {stdout}"));
    let cells: Vec<u64> = line[head.len()..]
        .split('|')
        .take(3)
        .map(|c| c.trim().parse().unwrap())
        .collect();
    (cells[0], cells[1], cells[2])
}

fn image_size(p: &std::path::Path) -> (u32, u32) {
    let img = raster_io::read_ids_png(p).err();
    // A colour PNG is RGB, not an id map: reading it as one fails with a clear error.
    assert!(img.unwrap().to_string().contains("RGBA"));
    let bytes = std::fs::read(p).unwrap();
    let w = u32::from_be_bytes([bytes[16], bytes[17], bytes[18], bytes[19]]);
    let h = u32::from_be_bytes([bytes[20], bytes[21], bytes[22], bytes[23]]);
    (w, h)
}

#[test]
fn a_failing_render_leaves_the_existing_output_untouched() {
    let dir = tempfile::tempdir().unwrap();
    let png = dir.path().join("keep.png");
    std::fs::write(&png, b"precious").unwrap();
    let bad_scene = dir.path().join("bad.toml");
    std::fs::write(&bad_scene, "[camera]\neye = [0.0, 0.0, 1.0]\nbogus = 1\n").unwrap();
    for args in [
        vec![
            "render",
            bad_scene.to_str().unwrap(),
            "-o",
            png.to_str().unwrap(),
        ],
        vec!["render", "no-such-scene.toml", "-o", png.to_str().unwrap()],
        vec![
            "render",
            "cornell_box",
            "--width",
            "100000",
            "-o",
            png.to_str().unwrap(),
        ],
    ] {
        let o = xtask(&args);
        assert!(!o.status.success(), "{args:?} should fail");
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(err.starts_with("error: "), "{err}");
        assert_eq!(std::fs::read(&png).unwrap(), b"precious", "{args:?}");
    }
    let o = xtask(&[
        "render",
        bad_scene.to_str().unwrap(),
        "-o",
        png.to_str().unwrap(),
    ]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("bad.toml:3: unknown field `bogus`"), "{err}");
    let o = xtask(&["render", "cornell_box", "--width", "100000"]);
    assert!(String::from_utf8_lossy(&o.stderr).contains("over the cap"));
    // Only the temp-free original is in the folder.
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 2);
}

#[test]
fn verify_passes_on_an_embedded_scene() {
    let dir = tempfile::tempdir().unwrap();
    let o = xtask(&[
        "verify",
        "cornell_box",
        "platonic_solids",
        "--resolution",
        "96x64",
        "--out",
        dir.path().to_str().unwrap(),
    ]);
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(
        o.status.success(),
        "{stdout}\n{}",
        String::from_utf8_lossy(&o.stderr)
    );
    // Every pixel of the 96 x 64 image is equal or a tie, none a mismatch (exact methods
    // agree everywhere but at ties, CONVENTIONS.md); ray casting is compared with brute
    // force, not with itself.
    for (method, reference) in [("zbuffer", "raycast"), ("raycast", "raycast-brute")] {
        let (equal, ties, mismatches) = verify_row(&stdout, "cornell_box", method, reference);
        assert_eq!(
            (equal + ties, mismatches),
            (96 * 64, 0),
            "{method} against {reference}"
        );
    }
    // The lights' O-buffer shadows against ray-cast shadows: one sample per pixel and light
    // (the Cornell box has one light), all equal.
    let (equal, ties, mismatches) =
        verify_row(&stdout, "cornell_box", "shadows-obuffer", "shadows-raycast");
    assert_eq!((equal, ties, mismatches), (96 * 64, 0, 0));
    assert!(dir.path().join("report.md").exists());
}

/// `--shadows raycast|obuffer`: on the embedded Cornell box (opaque) the two PNGs are the
/// same and the library's shadowed image, with shadows where the plain image has none; on a
/// scene file (the mirror-and-glass box) each is the library's image; the flag is refused
/// where no local model shades a visible set.
#[test]
fn render_shades_shadows_by_ray_casting_and_by_the_lights_obuffer() {
    let dir = tempfile::tempdir().unwrap();
    let file = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../scenes/cornell_mirror_glass.toml"
    );
    for (scene, method) in [
        ("cornell_box", "zbuffer"),
        ("cornell_box", "scanline"),
        (file, "zbuffer"),
    ] {
        let mut pngs = Vec::new();
        for mode in ["none", "raycast", "obuffer"] {
            let p = dir.path().join(format!("{method}-{mode}.png"));
            let o = xtask(&[
                "render",
                scene,
                "--width",
                "64",
                "--height",
                "48",
                "--method",
                method,
                "--shading",
                "phong",
                "--shadows",
                mode,
                "-o",
                p.to_str().unwrap(),
            ]);
            assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
            pngs.push(p);
        }
        let mut shot = if scene == file {
            raster_io::load_scene(std::path::Path::new(file))
                .unwrap()
                .shot
        } else {
            testkit::scenes::cornell_box(64, 48)
        };
        (shot.width, shot.height) = (64, 48);
        let view = shot.view().unwrap();
        let vis = raster_core::HiddenSurface::render(&visibility_image::ZBuffer::default(), &view)
            .visible;
        let shader = shading_local::Shader::new(
            &shot.scene,
            shading_local::ShadeOptions {
                shading: shading_local::Shading::Phong,
                ..Default::default()
            },
        )
        .unwrap();
        for (p, mode) in pngs[1..].iter().zip([
            shading_local::Shadows::Raycast,
            shading_local::Shadows::OBuffer,
        ]) {
            assert_png_is(p, &shader.shade_shadowed(&view, &vis, mode).image);
        }
        let read = |p: &std::path::Path| raster_io::read_png_rgb8(p).unwrap();
        let (plain, ray, ob) = (read(&pngs[0]), read(&pngs[1]), read(&pngs[2]));
        let darker = plain
            .as_slice()
            .iter()
            .zip(ray.as_slice())
            .filter(|(a, b)| {
                a.iter()
                    .zip(b.iter())
                    .any(|(x, y)| u16::from(*y) + 8 < u16::from(*x))
            })
            .count();
        assert!(darker > 100, "{scene}: {darker} pixels in shadow");
        if scene != file {
            assert_eq!(ray, ob, "{scene} {method}: raycast and obuffer differ");
        }
    }
    for (args, why) in [
        (
            &["--global", "raytrace"][..],
            "--global raytrace traces its own",
        ),
        (&["--lines", "appel"][..], "--lines draws lines"),
    ] {
        let mut all = vec![
            "render",
            "cornell_box",
            "--width",
            "16",
            "--height",
            "16",
            "--shadows",
            "obuffer",
        ];
        all.extend_from_slice(args);
        let o = xtask(&all);
        assert!(!o.status.success());
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(err.contains(why), "{err}");
    }
}

#[test]
fn render_shades_three_ways_and_writes_exr_unclamped() {
    let dir = tempfile::tempdir().unwrap();
    let exr = dir.path().join("c.exr");
    let o = xtask(&[
        "render",
        "cornell_box",
        "--width",
        "48",
        "--height",
        "48",
        "--shading",
        "phong",
        "--normals",
        "area",
        "--crease",
        "30",
        "--spectral",
        "5",
        "-o",
        exr.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(
        stdout.contains("shaded Phong") && stdout.contains("samples 5"),
        "{stdout}"
    );
    // EXR holds the linear values unchanged: the light quad's emission is far above 1.
    let img = raster_io::read_exr(&exr).unwrap();
    let brightest = img
        .as_slice()
        .iter()
        .flatten()
        .copied()
        .fold(0.0f32, f32::max);
    assert!(brightest > 2.0, "{brightest}");
    for shading in ["flat", "gouraud"] {
        let png = dir.path().join(format!("{shading}.png"));
        let o = xtask(&[
            "render",
            "spot",
            "--width",
            "32",
            "--height",
            "32",
            "--shading",
            shading,
            "-o",
            png.to_str().unwrap(),
        ]);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        // The library's render: the default method's visible set, shaded so.
        let shot = testkit::scenes::embedded("spot", 32, 32).unwrap();
        let view = shot.view().unwrap();
        let vis = raster_core::HiddenSurface::render(&visibility_image::ZBuffer::default(), &view)
            .visible;
        let options = shading_local::ShadeOptions {
            shading: if shading == "flat" {
                shading_local::Shading::Flat
            } else {
                shading_local::Shading::Gouraud
            },
            ..shading_local::ShadeOptions::default()
        };
        let shader = shading_local::Shader::new(&shot.scene, options).unwrap();
        assert_png_is(&png, &shader.shade(&view, &vis).image);
    }
}

#[test]
fn bad_shading_arguments_are_clear_errors_and_write_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("c.png");
    for (args, want) in [
        (
            vec!["--spectral", "12"],
            "--spectral: spectral samples: 12 is not in 3..=9",
        ),
        (
            vec!["--crease", "200"],
            "--crease must be an angle in degrees, 0 to 180, not 200",
        ),
    ] {
        let mut all = vec!["render", "cornell_box", "-o", out.to_str().unwrap()];
        all.extend(args);
        let o = xtask(&all);
        assert!(!o.status.success());
        let stderr = String::from_utf8_lossy(&o.stderr);
        assert!(stderr.contains(want), "{stderr}");
        assert!(!out.exists());
    }
    let bad = dir.path().join("c.jpg");
    let o = xtask(&["render", "cornell_box", "-o", bad.to_str().unwrap()]);
    assert!(!o.status.success());
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(stderr.contains("unsupported image type"), "{stderr}");
    assert!(!bad.exists());
}

#[test]
fn render_draws_lines_as_svg_with_visible_and_hidden_groups() {
    let dir = tempfile::tempdir().unwrap();
    let svg = dir.path().join("p.svg");
    let o = xtask(&[
        "render",
        "platonic_solids",
        "--lines",
        "roberts",
        "--edges",
        "all",
        "--hidden",
        "--width",
        "128",
        "--height",
        "128",
        "--time",
        "2",
        "-o",
        svg.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(stdout.contains("\"method\":\"roberts\""), "{stdout}");
    let text = std::fs::read_to_string(&svg).unwrap();
    assert!(text.contains("viewBox=\"0 0 128 128\""));
    assert!(text.contains("<g id=\"visible\"") && text.contains("<g id=\"hidden\""));
    assert!(text.matches("<polyline").count() > 10);
    // Roberts refuses a non-convex scene, naming the requirement, and writes nothing.
    let bad = dir.path().join("spot.svg");
    let o = xtask(&[
        "render",
        "spot",
        "--lines",
        "roberts",
        "-o",
        bad.to_str().unwrap(),
    ]);
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("convex"));
    assert!(!bad.exists());
}

#[test]
fn render_ray_traces_with_counts_and_refuses_bad_options() {
    let dir = tempfile::tempdir().unwrap();
    let png = dir.path().join("w.png");
    let o = xtask(&[
        "render",
        "cornell-mirror-glass",
        "--global",
        "raytrace",
        "--width",
        "48",
        "--height",
        "48",
        "--spp",
        "4",
        "--adaptive",
        "-o",
        png.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let stdout = String::from_utf8_lossy(&o.stdout);
    for kind in ["primary", "shadow", "reflection", "refraction"] {
        assert!(stdout.contains(&format!("{kind}_rays")), "{stdout}");
    }
    assert!(stdout.contains("self_hits 0"), "{stdout}");
    assert_eq!(image_size(&png), (48, 48));
    // The library's trace with the same options (the defaults, 4 samples, adaptive).
    let shot = testkit::scenes::cornell_mirror_glass(48, 48);
    let tracer = raytrace::Tracer::new(
        &shot.scene,
        raytrace::TraceOptions {
            spp: 4,
            adaptive: true,
            ..raytrace::TraceOptions::default()
        },
    )
    .unwrap();
    assert_png_is(&png, &tracer.render(&shot.view().unwrap()).image);
    let bad = dir.path().join("bad.png");
    let o = xtask(&[
        "render",
        "cornell-mirror-glass",
        "--global",
        "raytrace",
        "--spp",
        "0",
        "-o",
        bad.to_str().unwrap(),
    ]);
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("samples per pixel"));
    assert!(!bad.exists());
}

#[test]
fn radiosity_solves_saves_and_displays_from_another_view() {
    let dir = tempfile::tempdir().unwrap();
    let (png, sol, csv) = (
        dir.path().join("r.png"),
        dir.path().join("r.sol"),
        dir.path().join("r.csv"),
    );
    let o = xtask(&[
        "render",
        "cornell_box",
        "--global",
        "radiosity",
        "--max-area",
        "20000",
        "--hemicube-resolution",
        "16",
        "--width",
        "32",
        "--height",
        "32",
        "-o",
        png.to_str().unwrap(),
        "--save",
        sol.to_str().unwrap(),
        "--faces",
        csv.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(
        stdout.contains("residual") && stdout.contains("reciprocity"),
        "{stdout}"
    );
    // The library's solution with the same options, displayed from the scene's camera.
    let shot = testkit::scenes::cornell_box(32, 32);
    let solution = radiosity::Solution::solve(
        &shot.scene,
        &radiosity::Options {
            mesh: radiosity::MeshOptions {
                max_area: 20000.0,
                ..radiosity::MeshOptions::default()
            },
            form_factors: radiosity::FormFactors::Hemicube { resolution: 16 },
            ..radiosity::Options::default()
        },
    )
    .unwrap();
    assert_png_is(&png, &solution.render(&shot.camera, 32, 32).unwrap());
    let rows = std::fs::read_to_string(&csv).unwrap();
    assert!(rows.starts_with("face,area,r,g,b\n"));
    assert_eq!(rows.lines().count(), 1 + 16, "{rows}");
    let other = dir.path().join("o.png");
    let o = xtask(&[
        "render",
        "cornell_box",
        "--global",
        "radiosity",
        "--load",
        sol.to_str().unwrap(),
        "--eye",
        "100,400,-300",
        "--target",
        "300,150,400",
        "--width",
        "32",
        "--height",
        "32",
        "-o",
        other.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(String::from_utf8_lossy(&o.stdout).contains("without solving"));
    assert_eq!(image_size(&other), (32, 32));
    // The saved solution is the solved one: displayed from the other view by the library,
    // the same pixels.
    let c = &shot.camera;
    let moved = raster_core::Camera::new(
        glam::DVec3::new(100.0, 400.0, -300.0),
        glam::DVec3::new(300.0, 150.0, 400.0),
        c.up(),
        c.projection(),
        c.near(),
        c.far(),
    )
    .unwrap();
    assert_png_is(&other, &solution.render(&moved, 32, 32).unwrap());
    // A broken solution file is refused with its line.
    let text = std::fs::read_to_string(&sol)
        .unwrap()
        .replacen("\nv ", "\nv x ", 1);
    std::fs::write(&sol, text).unwrap();
    let o = xtask(&[
        "render",
        "cornell_box",
        "--global",
        "radiosity",
        "--load",
        sol.to_str().unwrap(),
    ]);
    assert!(!o.status.success());
    assert!(
        String::from_utf8_lossy(&o.stderr).contains("r.sol:4:"),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
}

/// `--facing angle`: back-face removal by the lecture's angle test, whose id map differs from
/// the plane test's on the wide view of a slanted box (the faces it misjudges, warned of), and
/// refused for any other method.
#[test]
fn facing_angle_misjudges_the_edge_of_a_wide_view_and_belongs_to_backface_removal() {
    let dir = tempfile::tempdir().unwrap();
    let ids = |facing: &str| {
        let p = dir.path().join(format!("{facing}.ids.png"));
        let o = xtask(&[
            "render",
            "wide-angle-box",
            "--width",
            "64",
            "--height",
            "64",
            "--method",
            "convex-backface",
            "--facing",
            facing,
            "-o",
            dir.path().join(format!("{facing}.png")).to_str().unwrap(),
            "--ids",
            p.to_str().unwrap(),
        ]);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        (
            std::fs::read(&p).unwrap(),
            String::from_utf8_lossy(&o.stderr).into_owned(),
        )
    };
    let (plane, plane_err) = ids("plane");
    let (angle, angle_err) = ids("angle");
    assert_ne!(plane, angle, "the two tests gave the same id map");
    assert!(!plane_err.contains("misjudged"), "{plane_err}");
    assert!(angle_err.contains("misjudged 4 faces"), "{angle_err}");
    let o = xtask(&["render", "wide-angle-box", "--facing", "angle"]);
    assert!(!o.status.success());
    assert!(
        String::from_utf8_lossy(&o.stderr).contains("use --method convex-backface"),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
}

/// `--method warnock --antialias 2`: the image is the library's antialiased image of the
/// same view (every pixel), it differs from the aliased render only where edges pass, and the
/// flag is refused for other methods and for levels outside 1 to 4.
#[test]
fn render_antialiases_by_warnock_below_the_pixel() {
    let dir = tempfile::tempdir().unwrap();
    let (aa, plain) = (dir.path().join("aa.png"), dir.path().join("plain.png"));
    for (p, extra) in [(&aa, &["--antialias", "2"][..]), (&plain, &[][..])] {
        let mut args = vec![
            "render",
            "cornell_box",
            "--width",
            "64",
            "--height",
            "48",
            "--method",
            "warnock",
            "-o",
            p.to_str().unwrap(),
        ];
        args.extend_from_slice(extra);
        let o = xtask(&args);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    }
    let mut shot = testkit::scenes::cornell_box(64, 48);
    (shot.width, shot.height) = (64, 48);
    let view = shot.view().unwrap();
    let shader =
        shading_local::Shader::new(&shot.scene, shading_local::ShadeOptions::default()).unwrap();
    let (want, _) =
        visibility_image::Warnock::antialias(&view, 2, |v, vis| shader.shade(v, vis).image)
            .unwrap();
    assert_png_is(&aa, &want);
    let (a, p) = (
        raster_io::read_png_rgb8(&aa).unwrap(),
        raster_io::read_png_rgb8(&plain).unwrap(),
    );
    let differ = a
        .as_slice()
        .iter()
        .zip(p.as_slice())
        .filter(|(x, y)| x != y)
        .count();
    assert!(
        differ > 50 && differ < 64 * 48 / 2,
        "{differ} pixels differ"
    );
    for (args, why) in [
        (&["--antialias", "2"][..], "use --method warnock"),
        (
            &["--method", "warnock", "--antialias", "0"][..],
            "level of 1 to 4",
        ),
    ] {
        let mut all = vec!["render", "cornell_box", "--width", "16", "--height", "16"];
        all.extend_from_slice(args);
        let o = xtask(&all);
        assert!(!o.status.success());
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(err.contains(why), "{err}");
    }
}

/// `--section`: on the embedded Cornell box and on a scene file, the O-buffer's per-pixel
/// section and the z-buffer of the sectioned scene write the same id map, and it is the
/// library's (caps included); bad planes and materials are clear errors that write nothing.
#[test]
fn render_sections_by_the_obuffer_and_by_the_sectioned_scene() {
    let dir = tempfile::tempdir().unwrap();
    let plane = "0,1,-0.6,-60";
    for scene in ["cornell_box", "../scenes/cornell_mirror_glass.toml"] {
        let scene_arg = if scene.ends_with(".toml") {
            format!("{}/{scene}", env!("CARGO_MANIFEST_DIR"))
        } else {
            scene.to_owned()
        };
        let mut maps = Vec::new();
        for method in ["obuffer", "zbuffer"] {
            let ids = dir.path().join(format!("{method}.ids.png"));
            let png = dir.path().join(format!("{method}.png"));
            let o = xtask(&[
                "render",
                &scene_arg,
                "--width",
                "64",
                "--height",
                "48",
                "--method",
                method,
                "--section",
                plane,
                "-o",
                png.to_str().unwrap(),
                "--ids",
                ids.to_str().unwrap(),
            ]);
            assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
            assert!(String::from_utf8_lossy(&o.stdout).contains("sectioned "));
            maps.push(raster_io::read_ids_png(&ids).unwrap());
        }
        assert_eq!(maps[0], maps[1], "{scene}");
        if scene == "cornell_box" {
            let shot = testkit::scenes::cornell_box(64, 48);
            let sec = shot
                .scene
                .sectioned(
                    &plane.parse().unwrap(),
                    &raster_core::default_cap_material(),
                )
                .unwrap();
            let cut = raster_core::Shot {
                scene: sec.scene.clone(),
                ..shot.clone()
            };
            let want = raster_core::HiddenSurface::render(
                &visibility_image::ZBuffer::default(),
                &cut.view().unwrap(),
            );
            assert_eq!(&maps[1], want.visible.ids());
            let caps = maps[0]
                .as_slice()
                .iter()
                .filter(|f| sec.caps.iter().any(|c| c.face == **f))
                .count();
            assert!(caps > 20, "{caps} cap pixels");
        }
    }
    let out = dir.path().join("bad.png");
    for (args, why) in [
        (&["--section", "1,2,3"][..], "four comma-separated numbers"),
        (&["--section", "0,0,0,1"][..], "must not be zero"),
        (&["--section", "1,0,0,inf"][..], "must be finite"),
        (
            &["--section", "0,1,0,-100", "--section-material", "nope"][..],
            "is not a material",
        ),
        (
            &[
                "--section",
                "0,1,0,-100",
                "--transparency",
                "--method",
                "obuffer",
            ][..],
            "one opaque image",
        ),
        (&["--section", "0,1,0,1000"][..], "no faces"),
    ] {
        let mut all = vec![
            "render",
            "cornell_box",
            "--width",
            "16",
            "--height",
            "16",
            "-o",
            out.to_str().unwrap(),
        ];
        all.extend_from_slice(args);
        let o = xtask(&all);
        assert!(!o.status.success(), "{args:?}");
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(err.contains(why), "{args:?}: {err}");
        assert!(!out.exists());
    }
}

/// `--method scanline-zbuffer` streams a PNG band by band: the image is the z-buffer's
/// whole-frame image shaded by the library (every pixel), for flat and Phong shading and at
/// bands of 1 and of 7 rows (not dividing the height); `--band` is refused for other methods
/// and 0; a missing output folder is made, as for every render.
#[test]
fn render_streams_the_scanline_zbuffer_band_by_band() {
    let dir = tempfile::tempdir().unwrap();
    let shot = testkit::scenes::embedded("spot", 64, 45).unwrap();
    let view = shot.view().unwrap();
    let z = raster_core::HiddenSurface::render(&visibility_image::ZBuffer::default(), &view);
    for (shading, opts) in [
        ("flat", shading_local::ShadeOptions::default()),
        (
            "phong",
            shading_local::ShadeOptions {
                shading: shading_local::Shading::Phong,
                ..shading_local::ShadeOptions::default()
            },
        ),
    ] {
        let want = shading_local::Shader::new(&shot.scene, opts)
            .unwrap()
            .shade(&view, &z.visible)
            .image;
        for band in ["1", "7"] {
            let p = dir.path().join(format!("s-{shading}-{band}.png"));
            let o = xtask(&[
                "render",
                "spot",
                "--width",
                "64",
                "--height",
                "45",
                "--method",
                "scanline-zbuffer",
                "--band",
                band,
                "--shading",
                shading,
                "-o",
                p.to_str().unwrap(),
            ]);
            assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
            let stdout = String::from_utf8_lossy(&o.stdout);
            assert!(stdout.contains("band by band"), "{stdout}");
            assert!(stdout.contains(&format!("band_rows {band},")), "{stdout}");
            assert_png_is(&p, &want);
        }
    }
    for (args, why) in [
        (&["--band", "4"][..], "use --method scanline-zbuffer"),
        (
            &["--method", "scanline-zbuffer", "--band", "0"][..],
            "--band takes 1 to",
        ),
    ] {
        let mut all = vec!["render", "cornell_box", "--width", "16", "--height", "16"];
        all.extend_from_slice(args);
        let o = xtask(&all);
        assert!(!o.status.success());
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(err.contains(why), "{err}");
    }
    let missing = dir.path().join("no").join("such.png");
    let o = xtask(&[
        "render",
        "cornell_box",
        "--width",
        "16",
        "--height",
        "16",
        "--method",
        "scanline-zbuffer",
        "-o",
        missing.to_str().unwrap(),
    ]);
    // The folder is made (as for every render); the file is complete.
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert_eq!(image_size(&missing), (16, 16));
}

/// The peak memory of the whole render command (`peak-rss`, as `bench memory` reads it):
/// the scanline z-buffer's streamed render of spot at 2048x2048 peaks at under 0.6x the
/// z-buffer's (the target at 4096x4096, where the gap is wider); a failing child
/// fails `peak-rss`.
#[cfg(target_os = "linux")]
#[test]
fn the_scanline_zbuffer_render_peaks_under_six_tenths_of_the_zbuffer_render() {
    let dir = tempfile::tempdir().unwrap();
    let png = dir.path().join("m.png");
    let peak = |method: &str| -> u64 {
        let o = xtask(&[
            "peak-rss",
            "--",
            "render",
            "spot",
            "--width",
            "2048",
            "--height",
            "2048",
            "--method",
            method,
            "-o",
            png.to_str().unwrap(),
        ]);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let out = String::from_utf8_lossy(&o.stdout);
        out.split_whitespace()
            .nth(1)
            .and_then(|v| v.parse().ok())
            .unwrap_or_else(|| panic!("no peak in {out:?}"))
    };
    let (z, s) = (peak("zbuffer"), peak("scanline-zbuffer"));
    assert!(
        z > 0 && (s as f64) < 0.6 * z as f64,
        "scanline-zbuffer {s} KB, zbuffer {z} KB"
    );
    let o = xtask(&["peak-rss", "--", "render", "no-such-scene"]);
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("failed"));
}
