//! PNG output: images are written to a temporary file beside the target and renamed, so a
//! failed run never leaves a partial file.

use crate::reference::RefImage;
use crate::scene::SceneError;
use fixshade_core::{Rgb888, RgbColor};
use std::path::Path;

/// The channels of a core colour.
pub fn rgb(c: Rgb888) -> [u8; 3] {
    [c.r(), c.g(), c.b()]
}

/// An image as a PNG-ready buffer.
pub fn to_image(img: &RefImage) -> image::RgbImage {
    let mut out = image::RgbImage::new(img.width as u32, img.height as u32);
    for (p, c) in out.pixels_mut().zip(&img.rgb) {
        *p = image::Rgb(*c);
    }
    out
}

/// Refuses an output file named for another format than `ext` (lower case): `what` (images,
/// plots) are written only as that format. A name with no extension is accepted.
pub fn check_extension(path: &Path, ext: &str, what: &str) -> Result<(), SceneError> {
    match path.extension() {
        Some(e) if !e.eq_ignore_ascii_case(ext) => Err(SceneError(format!(
            "{}: {what} are written as {}; name the file .{ext}",
            path.display(),
            ext.to_uppercase()
        ))),
        _ => Ok(()),
    }
}

/// Checks, before any work, that `path` can name an output file: named for `ext` (the
/// extension and what such files hold, see [`check_extension`]) where given, not a directory,
/// and in a directory that exists. So a long run never fails at its end for its file's name.
pub fn check_output(path: &Path, ext: Option<(&str, &str)>) -> Result<(), SceneError> {
    if let Some((ext, what)) = ext {
        check_extension(path, ext, what)?;
    }
    file_name(path)?;
    match path.parent() {
        Some(dir) if !dir.as_os_str().is_empty() && !dir.is_dir() => Err(SceneError(format!(
            "{}: cannot write: no directory {}",
            path.display(),
            dir.display()
        ))),
        _ => Ok(()),
    }
}

/// The file name of an output path; a directory (or a name ending in `/`) is refused.
fn file_name(path: &Path) -> Result<&std::ffi::OsStr, SceneError> {
    let named_dir = path
        .as_os_str()
        .to_string_lossy()
        .ends_with(std::path::MAIN_SEPARATOR);
    match path.file_name() {
        Some(name) if !named_dir && !path.is_dir() => Ok(name),
        _ => Err(SceneError(format!(
            "{}: is a directory, not a file to write",
            path.display()
        ))),
    }
}

/// Writes the file `path` through `write`, which is given a temporary beside it, renamed to
/// `path` once written, so that a failed run never leaves a partial file. A directory (or a
/// name ending in `/`) is refused before anything is written.
pub fn write_atomic(
    path: &Path,
    write: impl FnOnce(&Path) -> Result<(), String>,
) -> Result<(), SceneError> {
    let name = file_name(path)?;
    let tmp = path.with_file_name(format!(".{}.tmp", name.to_string_lossy()));
    let res = write(&tmp).and_then(|_| std::fs::rename(&tmp, path).map_err(|e| e.to_string()));
    if res.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    res.map_err(|e| SceneError(format!("{}: cannot write: {e}", path.display())))
}

/// Writes `bytes` to the file `path` atomically (see [`write_atomic`]).
pub fn write_file(path: &Path, bytes: &[u8]) -> Result<(), SceneError> {
    write_atomic(path, |tmp| {
        std::fs::write(tmp, bytes).map_err(|e| e.to_string())
    })
}

/// Writes `img` as PNG to `path` atomically. A name ending in another image format's extension
/// (`.jpg`, say) is refused rather than given PNG data; a name with no extension is written.
pub fn save_png(img: &image::RgbImage, path: &Path) -> Result<(), SceneError> {
    check_extension(path, "png", "images")?;
    write_atomic(path, |tmp| {
        img.save_with_format(tmp, image::ImageFormat::Png)
            .map_err(|e| e.to_string())
    })
}

/// Images side by side with a gap (all the same height).
pub fn sheet(images: &[image::RgbImage], columns: usize) -> image::RgbImage {
    let (w, h) = images.first().map(|i| i.dimensions()).unwrap_or((1, 1));
    let gap = 8;
    let cols = columns.max(1) as u32;
    let rows = (images.len() as u32).div_ceil(cols);
    let mut out = image::RgbImage::from_pixel(
        cols * w + (cols + 1) * gap,
        rows * h + (rows + 1) * gap,
        image::Rgb([255, 255, 255]),
    );
    for (k, img) in images.iter().enumerate() {
        let (c, r) = (k as u32 % cols, k as u32 / cols);
        image::imageops::replace(
            &mut out,
            img,
            (gap + c * (w + gap)) as i64,
            (gap + r * (h + gap)) as i64,
        );
    }
    out
}
