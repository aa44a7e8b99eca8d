//! The course's `.npz` layout: a zip of `.npy` arrays under the report's key names.

use crate::scene::{err, LightDesc, SceneDesc, SceneError};
use std::io::{Cursor, Read};

/// Most bytes one array may hold (refused before allocating).
const MAX_ARRAY_BYTES: u64 = 1 << 30;

/// A decoded `.npy` array: shape and values, with the kind of number it held.
#[derive(Debug)]
pub struct Array {
    shape: Vec<usize>,
    values: Vec<f64>,
    integer: bool,
}

/// Parses one `.npy` file (versions 1 to 3, little- or big-endian numbers, C or Fortran order).
pub fn parse_npy(bytes: &[u8]) -> Result<Array, String> {
    if bytes.len() < 10 || &bytes[..6] != b"\x93NUMPY" {
        return Err("not an .npy array (bad magic)".into());
    }
    let major = bytes[6];
    let (hlen, start) = match major {
        1 => (u16::from_le_bytes([bytes[8], bytes[9]]) as usize, 10usize),
        2 | 3 => {
            if bytes.len() < 12 {
                return Err("truncated .npy header".into());
            }
            (
                u32::from_le_bytes([bytes[8], bytes[9], bytes[10], bytes[11]]) as usize,
                12,
            )
        }
        v => return Err(format!("unsupported .npy version {v}")),
    };
    let header = bytes
        .get(start..start.saturating_add(hlen))
        .ok_or("truncated .npy header")?;
    let header = std::str::from_utf8(header).map_err(|_| "header is not text")?;
    let descr = dict_value(header, "descr").ok_or("header has no 'descr'")?;
    let descr = descr.trim_matches(|c| c == '\'' || c == '"');
    let fortran = match dict_value(header, "fortran_order") {
        Some("True") => true,
        Some("False") => false,
        _ => return Err("header has no valid 'fortran_order'".into()),
    };
    let shape_text = dict_value(header, "shape").ok_or("header has no 'shape'")?;
    let shape = parse_shape(shape_text)?;
    let (endian, kind, size) = parse_descr(descr)?;
    let count = shape
        .iter()
        .try_fold(1usize, |a, &d| a.checked_mul(d))
        .ok_or("shape too large")?;
    let nbytes = (count as u64).saturating_mul(size as u64);
    if nbytes > MAX_ARRAY_BYTES {
        return Err(format!(
            "array of {nbytes} bytes exceeds the {MAX_ARRAY_BYTES}-byte limit"
        ));
    }
    let data = &bytes[start + hlen..];
    if (data.len() as u64) != nbytes {
        return Err(format!(
            "data holds {} bytes, shape {:?} of {descr} needs {nbytes}",
            data.len(),
            shape
        ));
    }
    let mut values = Vec::with_capacity(count);
    for chunk in data.chunks_exact(size) {
        let mut b = [0u8; 8];
        b[..size].copy_from_slice(chunk);
        if endian == '>' {
            b[..size].reverse();
        }
        let v = match (kind, size) {
            ('f', 4) => f32::from_le_bytes([b[0], b[1], b[2], b[3]]) as f64,
            ('f', 8) => f64::from_le_bytes(b),
            ('i', 1) => b[0] as i8 as f64,
            ('i', 2) => i16::from_le_bytes([b[0], b[1]]) as f64,
            ('i', 4) => i32::from_le_bytes([b[0], b[1], b[2], b[3]]) as f64,
            ('i', 8) => i64::from_le_bytes(b) as f64,
            ('u', 1) | ('b', 1) => b[0] as f64,
            ('u', 2) => u16::from_le_bytes([b[0], b[1]]) as f64,
            ('u', 4) => u32::from_le_bytes([b[0], b[1], b[2], b[3]]) as f64,
            ('u', 8) => u64::from_le_bytes(b) as f64,
            _ => return Err(format!("unsupported dtype {descr}")),
        };
        values.push(v);
    }
    if fortran && shape.len() == 2 {
        let (r, c) = (shape[0], shape[1]);
        let mut t = vec![0.0; values.len()];
        for i in 0..r {
            for j in 0..c {
                t[i * c + j] = values[j * r + i];
            }
        }
        values = t;
    }
    Ok(Array {
        shape,
        values,
        integer: kind != 'f',
    })
}

fn dict_value<'h>(header: &'h str, key: &str) -> Option<&'h str> {
    let pos = header
        .find(&format!("'{key}'"))
        .or_else(|| header.find(&format!("\"{key}\"")))?;
    let rest = &header[pos + key.len() + 2..];
    let rest = rest.trim_start().strip_prefix(':')?.trim_start();
    if rest.starts_with('(') {
        let end = rest.find(')')?;
        Some(&rest[..=end])
    } else {
        let end = rest.find([',', '}']).unwrap_or(rest.len());
        Some(rest[..end].trim())
    }
}

fn parse_shape(text: &str) -> Result<Vec<usize>, String> {
    let inner = text
        .strip_prefix('(')
        .and_then(|t| t.strip_suffix(')'))
        .ok_or("bad shape")?;
    inner
        .split(',')
        .map(str::trim)
        .filter(|s| !s.is_empty())
        .map(|s| {
            s.parse::<usize>()
                .map_err(|_| format!("bad shape entry '{s}'"))
        })
        .collect()
}

fn parse_descr(d: &str) -> Result<(char, char, usize), String> {
    let mut ch = d.chars();
    let endian = ch.next().ok_or("empty dtype")?;
    let (endian, kind) = match endian {
        '<' | '>' | '|' | '=' => (endian, ch.next().ok_or("bad dtype")?),
        k => ('<', k),
    };
    let size: usize = ch
        .as_str()
        .parse()
        .map_err(|_| format!("unsupported dtype {d}"))?;
    if !matches!(
        (kind, size),
        ('f', 4 | 8) | ('i' | 'u', 1 | 2 | 4 | 8) | ('b', 1)
    ) {
        return Err(format!("unsupported dtype {d}"));
    }
    Ok((if endian == '>' { '>' } else { '<' }, kind, size))
}

/// A version-1 `.npy` file: `descr` (`<f8`, `<i8`, ...), `shape` as Python writes it (`(3, 3)`,
/// `()`), and the raw little-endian data (not checked against the shape, so that tests can
/// build malformed files).
pub fn encode_npy(descr: &str, shape: &str, data: &[u8]) -> Vec<u8> {
    let mut h = format!("{{'descr': '{descr}', 'fortran_order': False, 'shape': {shape}, }}");
    while (h.len() + 11) % 64 != 0 {
        h.push(' ');
    }
    h.push('\n');
    let mut out = b"\x93NUMPY\x01\x00".to_vec();
    out.extend((h.len() as u16).to_le_bytes());
    out.extend(h.as_bytes());
    out.extend(data);
    out
}

/// Reads a scene from `.npz` bytes.
pub fn load_npz(bytes: &[u8]) -> Result<SceneDesc, SceneError> {
    let mut zip = zip::ZipArchive::new(Cursor::new(bytes))
        .map_err(|e| SceneError(format!("not a valid .npz (zip) archive: {e}")))?;
    let mut need = |key: &str| fetch(&mut zip, key)?.ok_or_else(|| missing(key));
    let verts = need("verts")?;
    let colors = need("vertex_colors")?;
    let faces = need("face_indices")?;
    for (key, a) in [("verts", &verts), ("face_indices", &faces)] {
        if a.values.len() / 3 > crate::scene::MAX_VERTICES {
            return err(format!(
                "key '{key}': {} rows is too large: at most {} vertices and triangles",
                a.values.len() / 3,
                crate::scene::MAX_VERTICES
            ));
        }
    }
    let positions = rows3(&verts, "verts")?;
    let colors = rows3(&colors, "vertex_colors")?;
    if !faces.integer {
        return err("key 'face_indices': dtype is floating point; integer indices expected");
    }
    let faces3 = rows3(&faces, "face_indices")?;
    let mut triangles = Vec::with_capacity(faces3.len());
    for (t, f) in faces3.iter().enumerate() {
        let mut tri = [0u32; 3];
        for k in 0..3 {
            let i = f[k];
            if i < 0.0 || i >= positions.len() as f64 {
                return err(format!(
                    "key 'face_indices': triangle {t} names vertex {i}, but there are {} vertices",
                    positions.len()
                ));
            }
            tri[k] = i as u32;
        }
        triangles.push(tri);
    }
    let vec3 = |a: Array, key: &str| -> Result<[f64; 3], SceneError> {
        if a.values.len() != 3 || a.shape.iter().product::<usize>() != 3 {
            return err(format!(
                "key '{key}': shape {:?}, 3 values expected",
                a.shape
            ));
        }
        Ok([a.values[0], a.values[1], a.values[2]])
    };
    let scalar = |a: Array, key: &str| -> Result<f64, SceneError> {
        if a.values.len() != 1 {
            return err(format!(
                "key '{key}': shape {:?}, one value expected",
                a.shape
            ));
        }
        Ok(a.values[0])
    };
    let size = |a: Array, key: &str| -> Result<usize, SceneError> {
        let v = scalar(a, key)?;
        if !(v.is_finite() && v >= 1.0 && v.fract() == 0.0) {
            return err(format!(
                "key '{key}': image size must be a positive whole number (got {v})"
            ));
        }
        if v > crate::scene::MAX_IMAGE_DIM as f64 {
            return err(format!(
                "key '{key}': image size {v} exceeds the limit of {} pixels",
                crate::scene::MAX_IMAGE_DIM
            ));
        }
        Ok(v as usize)
    };
    let eye = vec3(need("cam_eye")?, "cam_eye")?;
    let up = vec3(need("cam_up")?, "cam_up")?;
    let lookat = vec3(need("cam_lookat")?, "cam_lookat")?;
    let ka = scalar(need("ka")?, "ka")?;
    let kd = scalar(need("kd")?, "kd")?;
    let ks = scalar(need("ks")?, "ks")?;
    let n = scalar(need("n")?, "n")?;
    let lp = need("light_positions")?;
    let li = need("light_intensities")?;
    let lp = light_rows(&lp, "light_positions")?;
    let li = light_rows(&li, "light_intensities")?;
    if lp.len() != li.len() {
        return err(format!(
            "{} light positions but {} light intensities",
            lp.len(),
            li.len()
        ));
    }
    let ia = vec3(need("Ia")?, "Ia")?;
    let rows = size(need("M")?, "M")?;
    let cols = size(need("N")?, "N")?;
    let sw = scalar(need("W")?, "W")?;
    let sh = scalar(need("H")?, "H")?;
    let bg = vec3(need("bg_color")?, "bg_color")?;
    let focal = match fetch(&mut zip, "focal")? {
        Some(a) => scalar(a, "focal")?,
        None => 70.0,
    };
    let scene = SceneDesc {
        positions,
        colors,
        triangles,
        eye,
        lookat,
        up,
        focal,
        sensor: [sw, sh],
        image: [cols, rows],
        ka,
        kd,
        ks,
        n,
        ambient: ia,
        lights: lp
            .into_iter()
            .zip(li)
            .map(|(position, intensity)| LightDesc {
                position,
                intensity,
            })
            .collect(),
        background: bg,
    };
    scene.validate()?;
    Ok(scene)
}

fn missing(key: &str) -> SceneError {
    SceneError(format!("missing key '{key}'"))
}

/// The array stored under `key`, or `None` when the archive has no such key.
fn fetch(zip: &mut zip::ZipArchive<Cursor<&[u8]>>, key: &str) -> Result<Option<Array>, SceneError> {
    let name = format!("{key}.npy");
    let mut file = match zip.by_name(&name) {
        Ok(f) => f,
        Err(zip::result::ZipError::FileNotFound) => return Ok(None),
        Err(e) => return err(format!("key '{key}': {e}")),
    };
    if file.size() > MAX_ARRAY_BYTES {
        return err(format!("key '{key}': {} bytes is too large", file.size()));
    }
    let mut buf = Vec::with_capacity(file.size() as usize);
    (&mut file)
        .take(MAX_ARRAY_BYTES + 1)
        .read_to_end(&mut buf)
        .map_err(|e| SceneError(format!("key '{key}': {e}")))?;
    parse_npy(&buf)
        .map(Some)
        .map_err(|e| SceneError(format!("key '{key}': {e}")))
}

/// An `L x 3` array as rows.
fn rows3(a: &Array, key: &str) -> Result<Vec<[f64; 3]>, SceneError> {
    let ok = matches!(a.shape.as_slice(), [_, 3]);
    if !ok {
        return err(format!("key '{key}': shape {:?}, N x 3 expected", a.shape));
    }
    Ok(a.values
        .chunks_exact(3)
        .map(|c| [c[0], c[1], c[2]])
        .collect())
}

/// The lights' rows: `L x 3`, or one light's 3 values (shape `(3,)`, as a scene with one light
/// is often saved).
fn light_rows(a: &Array, key: &str) -> Result<Vec<[f64; 3]>, SceneError> {
    match a.shape.as_slice() {
        [3] => Ok(vec![[a.values[0], a.values[1], a.values[2]]]),
        _ => rows3(a, key),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    use encode_npy as npy;

    #[test]
    fn parses_types_and_shapes() {
        let data: Vec<u8> = [1.5f32, -2.0, 3.0]
            .iter()
            .flat_map(|v| v.to_le_bytes())
            .collect();
        let a = parse_npy(&npy("<f4", "(1, 3)", &data)).unwrap();
        assert_eq!(a.shape, [1, 3]);
        assert_eq!(a.values, [1.5, -2.0, 3.0]);
        assert!(!a.integer);
        let data: Vec<u8> = [7i64].iter().flat_map(|v| v.to_le_bytes()).collect();
        let a = parse_npy(&npy("<i8", "()", &data)).unwrap();
        assert_eq!(a.values, [7.0]);
        assert!(a.integer);
        assert!(parse_npy(&npy("<f4", "(2, 3)", &data)).is_err());
        assert!(parse_npy(b"garbage!!!!!").is_err());
        assert!(parse_npy(&npy("<c16", "(1,)", &[0; 16])).is_err());
    }
}
