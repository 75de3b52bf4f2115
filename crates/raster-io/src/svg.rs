//! SVG output in the pixel coordinates of an image (CONVENTIONS.md: line drawings and
//! polygon fragments as SVG, `viewBox="0 0 W H"`, y down as in the image).
//!
//! [`write_svg_polygons`] writes one element per region: a `<polygon>` for a region of one
//! contour, a `<path>` with `fill-rule="evenodd"` for one with holes, each carrying its face
//! id as `data-face` and a fill colour derived from it (so neighbouring faces differ).
//! [`write_svg_lines`] writes polylines into `<g id="visible">` and `<g id="hidden">`
//! (dashed). Coordinates are written with 3 decimals (1/1000 pixel, inside the edge tie
//! band). Files are written atomically.

use std::fmt::Write as _;
use std::path::Path;

use glam::DVec2;

use crate::error::IoError;
use crate::images::write_atomic;

/// A region to draw: its face id and its contours in pixel coordinates.
#[derive(Debug, Clone, PartialEq)]
pub struct SvgRegion {
    /// Face id (`data-face`).
    pub face: u32,
    /// Closed contours (outer and holes, read by the even-odd rule).
    pub contours: Vec<Vec<DVec2>>,
}

fn header(width: u32, height: u32) -> String {
    format!(
        "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{width}\" height=\"{height}\" viewBox=\"0 0 {width} {height}\">\n"
    )
}

fn points(c: &[DVec2]) -> String {
    let mut s = String::with_capacity(c.len() * 16);
    for (i, p) in c.iter().enumerate() {
        if i > 0 {
            s.push(' ');
        }
        let _ = write!(s, "{:.3},{:.3}", p.x, p.y);
    }
    s
}

/// A stable colour for face `face`.
fn colour(face: u32) -> String {
    let h = face.wrapping_mul(2_654_435_761);
    format!(
        "#{:02x}{:02x}{:02x}",
        96 + (h >> 24) % 128,
        96 + (h >> 16 & 0xff) % 128,
        96 + (h >> 8 & 0xff) % 128
    )
}

/// Writes `regions` as an SVG of a `width` x `height` image.
///
/// # Errors
/// As [`crate::write_atomic`].
pub fn write_svg_polygons(
    path: &Path,
    width: u32,
    height: u32,
    regions: &[SvgRegion],
) -> Result<(), IoError> {
    let mut s = header(width, height);
    for r in regions {
        let contours: Vec<&Vec<DVec2>> = r.contours.iter().filter(|c| c.len() >= 3).collect();
        match contours.len() {
            0 => {}
            1 => {
                let _ = writeln!(
                    s,
                    "<polygon data-face=\"{}\" fill=\"{}\" points=\"{}\"/>",
                    r.face,
                    colour(r.face),
                    points(contours[0])
                );
            }
            _ => {
                let mut d = String::new();
                for c in contours {
                    let _ = write!(d, "M{}Z", points(c).replace(' ', " L"));
                }
                let _ = writeln!(
                    s,
                    "<path data-face=\"{}\" fill=\"{}\" fill-rule=\"evenodd\" d=\"{d}\"/>",
                    r.face,
                    colour(r.face)
                );
            }
        }
    }
    s.push_str("</svg>\n");
    write_atomic(path, s.as_bytes())
}

/// Writes polylines as an SVG of a `width` x `height` image: `visible` in `<g
/// id="visible">`, and `hidden`, when given, dashed in `<g id="hidden">`.
///
/// # Errors
/// As [`crate::write_atomic`].
pub fn write_svg_lines(
    path: &Path,
    width: u32,
    height: u32,
    visible: &[Vec<DVec2>],
    hidden: Option<&[Vec<DVec2>]>,
) -> Result<(), IoError> {
    let mut s = header(width, height);
    s.push_str("<g id=\"visible\" fill=\"none\" stroke=\"black\" stroke-width=\"1\" stroke-linecap=\"round\" stroke-linejoin=\"round\">\n");
    for l in visible {
        let _ = writeln!(s, "<polyline points=\"{}\"/>", points(l));
    }
    s.push_str("</g>\n");
    if let Some(hidden) = hidden {
        s.push_str("<g id=\"hidden\" fill=\"none\" stroke=\"gray\" stroke-width=\"0.7\" stroke-dasharray=\"3,2\">\n");
        for l in hidden {
            let _ = writeln!(s, "<polyline points=\"{}\"/>", points(l));
        }
        s.push_str("</g>\n");
    }
    s.push_str("</svg>\n");
    write_atomic(path, s.as_bytes())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn polygons_and_paths_with_their_faces() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("a.svg");
        let sq = |x: f64, s: f64| {
            vec![
                DVec2::new(x, x),
                DVec2::new(x + s, x),
                DVec2::new(x + s, x + s),
                DVec2::new(x, x + s),
            ]
        };
        write_svg_polygons(
            &p,
            16,
            8,
            &[
                SvgRegion {
                    face: 3,
                    contours: vec![sq(1.0, 2.0)],
                },
                SvgRegion {
                    face: 9,
                    contours: vec![sq(0.0, 8.0), sq(2.0, 2.0)],
                },
            ],
        )
        .unwrap();
        let s = std::fs::read_to_string(&p).unwrap();
        assert!(s.contains("viewBox=\"0 0 16 8\""));
        assert!(s.contains("<polygon data-face=\"3\""));
        assert!(s.contains("points=\"1.000,1.000 3.000,1.000 3.000,3.000 1.000,3.000\""));
        assert!(s.contains("<path data-face=\"9\"") && s.contains("fill-rule=\"evenodd\""));
        let l = dir.path().join("l.svg");
        write_svg_lines(&l, 4, 4, &[vec![DVec2::ZERO, DVec2::ONE]], Some(&[])).unwrap();
        let s = std::fs::read_to_string(&l).unwrap();
        assert!(s.contains("<g id=\"visible\"") && s.contains("<g id=\"hidden\""));
        assert!(s.contains("<polyline points=\"0.000,0.000 1.000,1.000\"/>"));
    }
}
