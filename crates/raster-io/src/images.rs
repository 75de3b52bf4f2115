//! Image files: colour PNG (8-bit sRGB), id-map PNG (RGBA = little-endian u32 face id),
//! raw f32 depth, and linear OpenEXR. Every file is written atomically: the bytes go to a
//! temporary file beside the target, which is renamed over it only when complete, so a
//! failed write never leaves a half-written file nor touches an existing one.

use std::io::{Cursor, Write};
use std::path::{Path, PathBuf};

use image::{DynamicImage, ImageBuffer, ImageFormat, Rgb, Rgba};
use raster_core::{Buffer, Framebuffer};

use crate::error::{IoError, IoErrorKind};

/// Writes `bytes` to `path` atomically (temporary file in the same folder, then rename).
///
/// # Errors
/// [`IoErrorKind::Invalid`] when `path` has no file name, the operating system's kind
/// (not found for a missing folder, permission denied, ...) when the file cannot be written;
/// the temporary file is removed and an existing file at `path` is left untouched.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), IoError> {
    let tmp = temp_beside(path)?;
    let result = (|| -> std::io::Result<()> {
        let mut f = std::fs::File::create(&tmp)?;
        f.write_all(bytes)?;
        f.sync_all()?;
        std::fs::rename(&tmp, path)
    })();
    result.map_err(|e| {
        let _ = std::fs::remove_file(&tmp);
        IoError::os(path, "cannot write", &e)
    })
}

/// The temporary file beside `path` that an atomic write goes to first.
fn temp_beside(path: &Path) -> Result<PathBuf, IoError> {
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => PathBuf::from("."),
    };
    let name = path
        .file_name()
        .ok_or_else(|| IoError::file(path, "not a file path"))?
        .to_string_lossy()
        .into_owned();
    Ok(dir.join(format!(".{name}.{}.tmp", std::process::id())))
}

/// The rows of a PNG being written by [`write_png_streamed`]: linear RGB rows in, 8-bit
/// sRGB out (as [`write_png_linear`] encodes them), straight into the compressor, so only
/// the rows handed over at a time are ever held.
pub struct PngRows<'a> {
    path: &'a Path,
    stream: &'a mut dyn Write,
    width: u32,
    rows_left: u32,
    bytes: Vec<u8>,
}

impl std::fmt::Debug for PngRows<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("PngRows")
            .field("path", &self.path)
            .field("width", &self.width)
            .field("rows_left", &self.rows_left)
            .finish_non_exhaustive()
    }
}

impl PngRows<'_> {
    /// Appends whole rows of linear RGB (`pixels.len()` a multiple of the width), each
    /// channel clamped and sRGB-encoded by [`linear_to_srgb8`].
    ///
    /// # Errors
    /// [`IoErrorKind::Invalid`] when `pixels` is not whole rows or goes past the image's
    /// last row; the operating system's kind when the file cannot be written.
    pub fn push_linear(&mut self, pixels: &[[f32; 3]]) -> Result<(), IoError> {
        let w = self.width as usize;
        let rows = pixels.len() / w;
        if !pixels.len().is_multiple_of(w) || rows > self.rows_left as usize {
            return Err(IoError::file(
                self.path,
                format!(
                    "{} pixels are not whole rows of {w} within the {} rows left",
                    pixels.len(),
                    self.rows_left
                ),
            )
            .with_kind(IoErrorKind::Invalid));
        }
        self.bytes.clear();
        self.bytes
            .extend(pixels.iter().flat_map(|p| p.map(linear_to_srgb8)));
        self.stream
            .write_all(&self.bytes)
            .map_err(|e| IoError::os(self.path, "cannot write", &e))?;
        self.rows_left -= rows as u32;
        Ok(())
    }

    /// Rows still to come.
    #[must_use]
    pub fn rows_left(&self) -> u32 {
        self.rows_left
    }
}

fn png_error(path: &Path, e: &png::EncodingError) -> IoError {
    match e {
        png::EncodingError::IoError(io) => IoError::os(path, "cannot write", io),
        other => IoError::file(path, format!("cannot encode PNG: {other}")),
    }
}

/// Writes an 8-bit sRGB PNG of `width x height` row by row: `produce` hands linear RGB
/// rows, top first, to [`PngRows::push_linear`] and the encoder compresses them as they
/// come, so a caller that makes its image a band at a time never holds the whole image
/// (the scanline z-buffer's render). The file has the pixels [`write_png_linear`] writes for
/// the same image. Atomic as [`write_atomic`]: the rows go to a temporary file beside
/// `path`, renamed over it only when every row came and the file is complete.
///
/// # Errors
/// What `produce` returns (the temporary file removed, `path` untouched);
/// [`IoErrorKind::Invalid`] (as `E`) when `produce` gave fewer rows than `height`; the
/// operating system's kind when the file cannot be written.
pub fn write_png_streamed<E: From<IoError>>(
    path: &Path,
    width: u32,
    height: u32,
    produce: impl FnOnce(&mut PngRows<'_>) -> Result<(), E>,
) -> Result<(), E> {
    let tmp = temp_beside(path)?;
    let result = (|| -> Result<(), E> {
        let file =
            std::fs::File::create(&tmp).map_err(|e| IoError::os(path, "cannot write", &e))?;
        let mut out = std::io::BufWriter::with_capacity(1 << 16, file);
        {
            let mut enc = png::Encoder::new(&mut out, width, height);
            enc.set_color(png::ColorType::Rgb);
            enc.set_depth(png::BitDepth::Eight);
            let mut writer = enc.write_header().map_err(|e| png_error(path, &e))?;
            let mut stream = writer.stream_writer().map_err(|e| png_error(path, &e))?;
            let mut rows = PngRows {
                path,
                stream: &mut stream,
                width,
                rows_left: height,
                bytes: Vec::new(),
            };
            produce(&mut rows)?;
            let rows_left = rows.rows_left;
            if rows_left > 0 {
                return Err(IoError::file(
                    path,
                    format!("{rows_left} of {height} rows never came"),
                )
                .with_kind(IoErrorKind::Invalid)
                .into());
            }
            stream.finish().map_err(|e| png_error(path, &e))?;
            writer.finish().map_err(|e| png_error(path, &e))?;
        }
        out.flush()
            .and_then(|()| out.get_ref().sync_all())
            .and_then(|()| std::fs::rename(&tmp, path))
            .map_err(|e| IoError::os(path, "cannot write", &e).into())
    })();
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result
}

fn encode(path: &Path, img: DynamicImage, format: ImageFormat) -> Result<Vec<u8>, IoError> {
    let mut out = Cursor::new(Vec::new());
    img.write_to(&mut out, format)
        .map_err(|e| IoError::image(path, "cannot encode", &e))?;
    Ok(out.into_inner())
}

/// Linear to sRGB-encoded 8 bits (IEC 61966-2-1), clamping to [0, 1].
#[must_use]
pub fn linear_to_srgb8(v: f32) -> u8 {
    let v = if v.is_nan() { 0.0 } else { v.clamp(0.0, 1.0) };
    let s = if v <= 0.003_130_8 {
        12.92 * v
    } else {
        1.055 * v.powf(1.0 / 2.4) - 0.055
    };
    (s * 255.0 + 0.5) as u8
}

/// Writes linear RGB as an 8-bit sRGB PNG.
///
/// # Errors
/// As [`write_atomic`].
pub fn write_png_linear(path: &Path, img: &Buffer<[f32; 3]>) -> Result<(), IoError> {
    write_png_rgb8(path, &img.map(|p| p.map(linear_to_srgb8)))
}

/// Writes a linear RGB image by the file's extension: `.png` as 8-bit sRGB (each channel
/// clamped to [0, 1], then encoded with the sRGB transfer function of IEC 61966-2-1), `.exr`
/// as OpenEXR with the linear values unchanged (f32, unclamped). Any other extension is an
/// error that names the file, and nothing is written.
///
/// # Errors
/// [`IoErrorKind::Unsupported`] for another extension (or `.exr` without the `exr`
/// feature); otherwise as [`write_atomic`].
pub fn write_image(path: &Path, img: &Buffer<[f32; 3]>) -> Result<(), IoError> {
    match path
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase)
        .as_deref()
    {
        Some("png") => write_png_linear(path, img),
        Some("exr") => write_exr(path, img),
        _ => Err(IoError::file(
            path,
            "unsupported image type: use .png (8-bit sRGB, clamped) or .exr (linear)",
        )
        .with_kind(IoErrorKind::Unsupported)),
    }
}

/// Writes 8-bit RGB (already encoded) as a PNG.
///
/// # Errors
/// As [`write_atomic`].
///
/// # Panics
/// Never: the raw buffer always has `width * height` pixels.
pub fn write_png_rgb8(path: &Path, img: &Buffer<[u8; 3]>) -> Result<(), IoError> {
    let raw: Vec<u8> = img.as_slice().iter().flatten().copied().collect();
    let buf = ImageBuffer::<Rgb<u8>, _>::from_raw(img.width(), img.height(), raw).expect("size");
    write_atomic(
        path,
        &encode(path, DynamicImage::ImageRgb8(buf), ImageFormat::Png)?,
    )
}

/// Reads an 8-bit RGB PNG (a colour image as [`write_png_rgb8`] and [`write_png_linear`]
/// write it), its values as stored (sRGB-encoded).
///
/// # Errors
/// The operating system's kind when the file cannot be read, [`IoErrorKind::Syntax`] when
/// it is not a valid PNG, [`IoErrorKind::Unsupported`] when it is not RGB 8-bit.
///
/// # Panics
/// Never: the decoded buffer always has `width * height` pixels.
pub fn read_png_rgb8(path: &Path) -> Result<Buffer<[u8; 3]>, IoError> {
    let img = image::open(path).map_err(|e| IoError::image(path, "cannot read PNG", &e))?;
    if img.color() != image::ColorType::Rgb8 {
        return Err(IoError::file(
            path,
            format!(
                "a colour image must be RGB 8-bit, this is {:?}",
                img.color()
            ),
        )
        .with_kind(IoErrorKind::Unsupported));
    }
    let img = img.to_rgb8();
    let (w, h) = img.dimensions();
    let px = img.pixels().map(|p| p.0).collect();
    Ok(Buffer::from_vec(w, h, px).expect("size"))
}

/// Writes an id map: RGBA 8-bit, each pixel's id as little-endian u32 (BACKGROUND is white).
///
/// # Errors
/// As [`write_atomic`].
///
/// # Panics
/// Never: the raw buffer always has `width * height` pixels.
pub fn write_ids_png(path: &Path, ids: &Buffer<u32>) -> Result<(), IoError> {
    let raw: Vec<u8> = ids
        .as_slice()
        .iter()
        .flat_map(|i| i.to_le_bytes())
        .collect();
    let buf = ImageBuffer::<Rgba<u8>, _>::from_raw(ids.width(), ids.height(), raw).expect("size");
    write_atomic(
        path,
        &encode(path, DynamicImage::ImageRgba8(buf), ImageFormat::Png)?,
    )
}

/// Reads an id map written by [`write_ids_png`] (or any RGBA8 PNG in that encoding).
///
/// # Errors
/// The operating system's kind when the file cannot be read, [`IoErrorKind::Syntax`] when
/// it is not a valid PNG, [`IoErrorKind::Unsupported`] when it is not RGBA 8-bit.
///
/// # Panics
/// Never: the decoded buffer always has `width * height` pixels.
pub fn read_ids_png(path: &Path) -> Result<Buffer<u32>, IoError> {
    let img = image::open(path).map_err(|e| IoError::image(path, "cannot read PNG", &e))?;
    if img.color() != image::ColorType::Rgba8 {
        return Err(IoError::file(
            path,
            format!("an id map must be RGBA 8-bit, this is {:?}", img.color()),
        )
        .with_kind(IoErrorKind::Unsupported));
    }
    let img = img.to_rgba8();
    let (w, h) = img.dimensions();
    let ids = img.pixels().map(|p| u32::from_le_bytes(p.0)).collect();
    Ok(Buffer::from_vec(w, h, ids).expect("size"))
}

/// Writes a depth map: raw little-endian f32, rows top first.
///
/// # Errors
/// As [`write_atomic`]; nothing is written on error.
pub fn write_depth(path: &Path, depth: &Buffer<f32>) -> Result<(), IoError> {
    let raw: Vec<u8> = depth
        .as_slice()
        .iter()
        .flat_map(|d| d.to_le_bytes())
        .collect();
    write_atomic(path, &raw)
}

/// Reads a raw f32 depth map of a known size.
///
/// # Errors
/// The operating system's kind when the file cannot be read, [`IoErrorKind::Invalid`] when
/// its size is not `4 * width * height` bytes.
///
/// # Panics
/// Never: the size is checked before the buffer is made.
pub fn read_depth(path: &Path, width: u32, height: u32) -> Result<Buffer<f32>, IoError> {
    let raw = std::fs::read(path).map_err(|e| IoError::os(path, "cannot read", &e))?;
    let n = width as usize * height as usize;
    if raw.len() != 4 * n {
        return Err(IoError::file(
            path,
            format!(
                "a {width}x{height} depth map has {} bytes, this file has {}",
                4 * n,
                raw.len()
            ),
        ));
    }
    let d = raw
        .chunks_exact(4)
        .map(|c| f32::from_le_bytes([c[0], c[1], c[2], c[3]]))
        .collect();
    Ok(Buffer::from_vec(width, height, d).expect("size"))
}

/// Writes linear RGB as OpenEXR (f32).
///
/// # Errors
/// Of kind [`IoErrorKind::Unsupported`] when raster-io was built without its `exr`
/// feature; otherwise as [`write_atomic`].
pub fn write_exr(path: &Path, img: &Buffer<[f32; 3]>) -> Result<(), IoError> {
    #[cfg(not(feature = "exr"))]
    {
        let _ = img;
        Err(no_exr(path))
    }
    #[cfg(feature = "exr")]
    {
        write_exr_with(path, img)
    }
}

/// The error of the EXR functions in a build without the `exr` feature.
#[cfg(not(feature = "exr"))]
fn no_exr(path: &Path) -> IoError {
    IoError::file(
        path,
        "OpenEXR: raster-io was built without its `exr` feature",
    )
    .with_kind(IoErrorKind::Unsupported)
}

#[cfg(feature = "exr")]
fn write_exr_with(path: &Path, img: &Buffer<[f32; 3]>) -> Result<(), IoError> {
    let raw: Vec<f32> = img.as_slice().iter().flatten().copied().collect();
    let buf = ImageBuffer::<Rgb<f32>, _>::from_raw(img.width(), img.height(), raw).expect("size");
    write_atomic(
        path,
        &encode(path, DynamicImage::ImageRgb32F(buf), ImageFormat::OpenExr)?,
    )
}

/// Reads an OpenEXR file as linear RGB.
///
/// # Errors
/// The operating system's kind when the file cannot be read, [`IoErrorKind::Syntax`] when
/// it is not a valid OpenEXR file, [`IoErrorKind::Unsupported`] for a layout the decoder
/// does not support or in a build without the `exr` feature.
pub fn read_exr(path: &Path) -> Result<Buffer<[f32; 3]>, IoError> {
    #[cfg(not(feature = "exr"))]
    {
        Err(no_exr(path))
    }
    #[cfg(feature = "exr")]
    {
        read_exr_with(path)
    }
}

#[cfg(feature = "exr")]
fn read_exr_with(path: &Path) -> Result<Buffer<[f32; 3]>, IoError> {
    let img = image::open(path).map_err(|e| IoError::image(path, "cannot read EXR", &e))?;
    let img = img.to_rgb32f();
    let (w, h) = img.dimensions();
    Ok(Buffer::from_vec(w, h, img.pixels().map(|p| p.0).collect()).expect("size"))
}

#[cfg(test)]
mod tests {
    use super::*;
    use raster_core::BACKGROUND;

    #[test]
    fn round_trips_are_exact() {
        let dir = tempfile::tempdir().unwrap();
        let ids = Buffer::from_vec(3, 2, vec![0, 1, 0x0102_0304, BACKGROUND, 7, 65536]).unwrap();
        let p = dir.path().join("ids.png");
        write_ids_png(&p, &ids).unwrap();
        assert_eq!(read_ids_png(&p).unwrap(), ids);
        let depth = Buffer::from_vec(3, 2, vec![0.5, 1.0, f32::INFINITY, 3.25, 1e-7, 9e9]).unwrap();
        let p = dir.path().join("d.f32");
        write_depth(&p, &depth).unwrap();
        assert_eq!(read_depth(&p, 3, 2).unwrap(), depth);
        assert!(read_depth(&p, 2, 2).is_err());
        let rgb =
            Buffer::from_vec(2, 2, vec![[0, 1, 2], [255, 128, 7], [9, 9, 9], [3, 200, 0]]).unwrap();
        let p = dir.path().join("c.png");
        write_png_rgb8(&p, &rgb).unwrap();
        assert_eq!(read_png_rgb8(&p).unwrap(), rgb);
        // An id map is RGBA, not a colour image, and the other way round.
        assert_eq!(
            read_png_rgb8(&dir.path().join("ids.png")).unwrap_err().kind,
            IoErrorKind::Unsupported
        );
        assert!(read_ids_png(&p).is_err());
        let hdr = Buffer::from_vec(2, 1, vec![[0.0, 0.5, 1.0], [2.0, 10.0, 0.125]]).unwrap();
        let p = dir.path().join("c.exr");
        if cfg!(feature = "exr") {
            write_exr(&p, &hdr).unwrap();
            assert_eq!(read_exr(&p).unwrap(), hdr);
        } else {
            assert_eq!(
                write_exr(&p, &hdr).unwrap_err().kind,
                IoErrorKind::Unsupported
            );
            assert_eq!(read_exr(&p).unwrap_err().kind, IoErrorKind::Unsupported);
        }
        // No temporary files left behind.
        let files = if cfg!(feature = "exr") { 4 } else { 3 };
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), files);
    }

    #[test]
    fn failed_write_leaves_existing_file_untouched() {
        let dir = tempfile::tempdir().unwrap();
        let missing = dir.path().join("no-such-dir").join("x.png");
        let img = Buffer::new(2, 2, [1u8, 2, 3]);
        let err = write_png_rgb8(&missing, &img).unwrap_err();
        assert!(err.to_string().contains("x.png"), "{err}");
        let p = dir.path().join("keep.png");
        std::fs::write(&p, b"old").unwrap();
        // Writing over a directory fails at rename; the old file elsewhere is untouched.
        let d = dir.path().join("adir");
        std::fs::create_dir(&d).unwrap();
        assert!(write_png_rgb8(&d, &img).is_err());
        assert_eq!(std::fs::read(&p).unwrap(), b"old");
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 2);
    }

    /// A linear image with values below 0, above 1 and NaN, different in every pixel.
    fn linear_image(w: u32, h: u32) -> Buffer<[f32; 3]> {
        Buffer::par_from_fn(w, h, |x, y| {
            let v = (x * 7 + y * 13) as f32 / 97.0;
            [
                v - 0.1,
                (v * 3.1).fract(),
                if (x + y) % 11 == 0 { f32::NAN } else { 1.2 - v },
            ]
        })
    }

    #[test]
    fn a_streamed_png_has_the_pixels_of_write_image() {
        let dir = tempfile::tempdir().unwrap();
        let (w, h) = (37, 29);
        let img = linear_image(w, h);
        let whole = dir.path().join("whole.png");
        write_image(&whole, &img).unwrap();
        // Rows handed over in uneven groups: 1, then 5, then 4 at a time.
        for group in [1usize, 5, 4] {
            let p = dir.path().join(format!("streamed{group}.png"));
            write_png_streamed::<IoError>(&p, w, h, |rows| {
                for chunk in img.as_slice().chunks(group * w as usize) {
                    rows.push_linear(chunk)?;
                }
                assert_eq!(rows.rows_left(), 0);
                Ok(())
            })
            .unwrap();
            assert_eq!(
                read_png_rgb8(&p).unwrap(),
                read_png_rgb8(&whole).unwrap(),
                "{group}"
            );
        }
    }

    #[test]
    fn a_streamed_png_that_fails_leaves_no_file() {
        let dir = tempfile::tempdir().unwrap();
        let (w, h) = (8, 6);
        let img = linear_image(w, h);
        let p = dir.path().join("out.png");
        std::fs::write(&p, b"old").unwrap();
        // Too few rows.
        let e =
            write_png_streamed::<IoError>(&p, w, h, |rows| rows.push_linear(&img.as_slice()[..16]))
                .unwrap_err();
        assert_eq!(e.kind, IoErrorKind::Invalid, "{e}");
        assert!(e.to_string().contains("4 of 6 rows never came"), "{e}");
        // Not whole rows, and rows past the last.
        let e =
            write_png_streamed::<IoError>(&p, w, h, |rows| rows.push_linear(&img.as_slice()[..5]))
                .unwrap_err();
        assert_eq!(e.kind, IoErrorKind::Invalid, "{e}");
        let e = write_png_streamed::<IoError>(&p, w, h, |rows| {
            rows.push_linear(img.as_slice())?;
            rows.push_linear(&img.as_slice()[..8])
        })
        .unwrap_err();
        assert_eq!(e.kind, IoErrorKind::Invalid, "{e}");
        // The producer's own error.
        let e = write_png_streamed::<IoError>(&p, w, h, |_| Err(IoError::file(&p, "no rows")))
            .unwrap_err();
        assert!(e.to_string().contains("no rows"), "{e}");
        // A missing folder.
        assert!(
            write_png_streamed::<IoError>(&dir.path().join("no/such.png"), w, h, |rows| {
                rows.push_linear(img.as_slice())
            })
            .is_err()
        );
        assert_eq!(std::fs::read(&p).unwrap(), b"old");
        assert_eq!(
            std::fs::read_dir(dir.path()).unwrap().count(),
            1,
            "no temporary file left"
        );
    }

    #[test]
    fn srgb_encoding() {
        assert_eq!(linear_to_srgb8(0.0), 0);
        assert_eq!(linear_to_srgb8(1.0), 255);
        assert_eq!(linear_to_srgb8(0.5), 188);
        assert_eq!(linear_to_srgb8(f32::NAN), 0);
    }
}
