//! The hidden-line check has teeth on every scene of the suite, Spot and a bunny included:
//! at the check's resolution ([`raster_core::line_check_size`], the median face at least
//! [`raster_core::MIN_FACE_PX`] across) Appel's drawing passes, and the same drawing with its
//! visibility flipped, with one piece dropped, or with one piece shifted by 2 px fails.

use std::path::Path;

use raster_core::{EdgeSelection, HiddenLine, HiddenSurface, LineCheck, Shot, View, VisibleLines};
use rayon::prelude::*;
use visibility_image::ZBuffer;
use visibility_object::Appel;

/// The suite at 128 x 128 and Stanford's res4 bunny (tests/data) at the same size.
fn cases() -> Vec<(String, Shot)> {
    let mut v: Vec<(String, Shot)> = testkit::scenes::suite(128, 128)
        .into_iter()
        .map(|c| (c.name, c.shot))
        .collect();
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("data/bunny_res4.toml");
    let mut bunny = raster_io::load_scene(&path)
        .expect("the test bunny loads")
        .shot;
    (bunny.width, bunny.height) = (128, 128);
    v.push(("bunny-res4".into(), bunny));
    v
}

/// Three visible pieces at least 8 px long, more than 3 px inside the image, with no other
/// visible piece within 2 px of their middle, spread over the drawing (the first such piece from a quarter, a half and three
/// quarters of the way through the list of long pieces). A piece closer than that to
/// another (the two edges of a face thinner than a pixel, coincident edges of two objects)
/// is one line to an id map: dropping one of the two leaves the line drawn; and a piece along
/// the image's border is on no boundary between two ids.
fn chosen_pieces(lines: &VisibleLines) -> Vec<usize> {
    let segs = &lines.segments;
    let (w, h) = (f64::from(lines.width), f64::from(lines.height));
    let inside = |p: glam::DVec2| p.x > 3.0 && p.y > 3.0 && p.x < w - 3.0 && p.y < h - 3.0;
    let long: Vec<usize> = (0..segs.len())
        .filter(|&i| {
            let s = &segs[i];
            s.visible && s.length() >= 8.0 && inside(s.a) && inside(s.b)
        })
        .collect();
    let isolated = |i: usize| {
        let m = (segs[i].a + segs[i].b) * 0.5;
        segs.iter().enumerate().all(|(j, t)| {
            if j == i || !t.visible {
                return true;
            }
            let ab = t.b - t.a;
            let u = if ab.length_squared() > 0.0 {
                ((m - t.a).dot(ab) / ab.length_squared()).clamp(0.0, 1.0)
            } else {
                0.0
            };
            (t.a + ab * u - m).length() > 2.0
        })
    };
    let mut v: Vec<usize> = Vec::new();
    for q in 1..=3 {
        if let Some(&i) = long[long.len() * q / 4..]
            .iter()
            .find(|&&i| isolated(i) && !v.contains(&i))
        {
            v.push(i);
        }
    }
    v
}

/// What is wrong with the check on one scene: the real drawing failing, or a broken one
/// passing.
fn teeth(name: &str, shot: &Shot) -> Result<Option<String>, String> {
    let base = shot.view().map_err(|e| format!("{name}: {e}"))?;
    let (w, h) = raster_core::line_check_size(&base);
    let view = View::new(&shot.scene, &shot.camera, w, h).map_err(|e| format!("{name}: {e}"))?;
    let appel = Appel {
        edges: EdgeSelection::All,
    };
    if let Some(req) = appel.domain().violation_in(&view) {
        return Ok(Some(format!("{name}: outside Appel's domain ({req})")));
    }
    let z = ZBuffer::default().render(&view).visible;
    let lines = appel.render(&view).lines;
    let check = |l: &VisibleLines| raster_core::check_lines(&view, l, &z);
    let real = check(&lines);
    if !real.failures().is_empty() {
        return Err(format!(
            "{name} ({w}x{h}): the real drawing fails: {:?}",
            real.failures()
        ));
    }
    let mut errors = Vec::new();
    let mut expect_fail = |what: String, c: LineCheck| {
        if c.failures().is_empty() {
            errors.push(format!("{name} ({w}x{h}): {what} passes: {c:?}"));
        }
    };
    let mut flipped = lines.clone();
    for s in &mut flipped.segments {
        s.visible = !s.visible;
    }
    expect_fail("visibility flipped".into(), check(&flipped));
    let pieces = chosen_pieces(&lines);
    if pieces.len() < 3 {
        return Err(format!(
            "{name}: only {} visible pieces of 8 px",
            pieces.len()
        ));
    }
    for &i in &pieces {
        let mut dropped = lines.clone();
        let s = dropped.segments.remove(i);
        expect_fail(
            format!("piece {i} ({:.1} px) dropped", s.length()),
            check(&dropped),
        );
        let mut shifted = lines.clone();
        let s = &mut shifted.segments[i];
        let n = (s.b - s.a).perp().normalize() * 2.0;
        (s.a, s.b) = (s.a + n, s.b + n);
        let len = s.length();
        expect_fail(
            format!("piece {i} ({len:.1} px) shifted by 2 px"),
            check(&shifted),
        );
    }
    if errors.is_empty() {
        Ok(None)
    } else {
        Err(errors.join("\n"))
    }
}

#[test]
fn the_line_check_fails_flipped_dropped_and_shifted_pieces_on_every_scene() {
    let cases = cases();
    let results: Vec<(String, Result<Option<String>, String>)> = cases
        .par_iter()
        .map(|(name, shot)| (name.clone(), teeth(name, shot)))
        .collect();
    let errors: Vec<&String> = results.iter().filter_map(|r| r.1.as_ref().err()).collect();
    assert!(errors.is_empty(), "{errors:#?}");
    let skipped: Vec<&String> = results
        .iter()
        .filter_map(|r| r.1.as_ref().ok().and_then(|s| s.as_ref()))
        .collect();
    // Appel refuses only the scenes that cross the near plane.
    assert_eq!(skipped.len(), 2, "{skipped:?}");
    let ran: Vec<&str> = results
        .iter()
        .filter(|r| matches!(r.1, Ok(None)))
        .map(|r| r.0.as_str())
        .collect();
    for must in ["spot", "bunny-res4", "platonic-solids", "random-triangles"] {
        assert!(ran.contains(&must), "{must} did not run: {ran:?}");
    }
}

/// The check runs where faces are large: Spot's faces at 128 x 128 are about 2 px across,
/// so the check's size is several times larger, with the median face at least 8 px.
#[test]
fn the_check_runs_where_the_median_face_is_8_px() {
    let shot = testkit::scenes::embedded("spot", 128, 128).expect("embedded");
    let base = shot.view().unwrap();
    let m = raster_core::median_face_px(&base).unwrap();
    assert!(m < 4.0, "median face {m} px");
    let (w, h) = raster_core::line_check_size(&base);
    assert_eq!(w, h);
    assert_eq!(w % 128, 0);
    let k = f64::from(w / 128);
    assert!(m * k >= raster_core::MIN_FACE_PX, "{m} x {k}");
    assert!(
        m * (k - 1.0) < raster_core::MIN_FACE_PX,
        "not the least factor"
    );
    let big = View::new(&shot.scene, &shot.camera, w, h).unwrap();
    let mb = raster_core::median_face_px(&big).unwrap();
    assert!((mb - m * k).abs() <= 1e-9 * mb, "{mb} against {}", m * k);
}
