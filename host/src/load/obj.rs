//! Wavefront OBJ meshes: `v x y z [r g b]` and `f` (polygons fanned; `i`, `i/t`, `i/t/n`,
//! `i//n` and negative, relative indices). Other statements (`vn`, `vt`, `o`, `g`, `s`,
//! `usemtl`, `mtllib`, ...) are ignored. A line ending in `\` continues on the next; `#` starts
//! a comment to the end of its line.

use std::borrow::Cow;

use crate::scene::{err, SceneError};

/// Colour given to vertices that have none.
pub const DEFAULT_COLOR: [f64; 3] = [0.8, 0.8, 0.8];

/// Most vertices or triangles accepted from one file (refused before they are stored).
pub const MAX_ELEMENTS: usize = crate::scene::MAX_VERTICES;

/// A mesh read from OBJ text.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ObjMesh {
    /// Positions.
    pub positions: Vec<[f64; 3]>,
    /// Colours (the default where the file gives none).
    pub colors: Vec<[f64; 3]>,
    /// Triangles.
    pub triangles: Vec<[u32; 3]>,
}

/// Parses OBJ text; messages name the line.
pub fn parse_obj(text: &str) -> Result<ObjMesh, SceneError> {
    let mut m = ObjMesh::default();
    // Face corners as written (1-based or negative), resolved when all vertices are known.
    let mut faces: Vec<(usize, [i64; 3])> = Vec::new();
    // A byte-order mark (as some Windows tools write) would hide the first line's tag.
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    for (line_no, line) in statements(text) {
        let mut parts = line.split_whitespace();
        let Some(tag) = parts.next() else { continue };
        match tag {
            "v" => {
                let nums: Result<Vec<f64>, _> = parts.map(str::parse::<f64>).collect();
                let nums = nums.map_err(|_| {
                    SceneError(format!(
                        "line {line_no}: vertex has a value that is not a number"
                    ))
                })?;
                if nums.iter().any(|v| !v.is_finite()) {
                    return err(format!(
                        "line {line_no}: vertex has a value that is not finite"
                    ));
                }
                let (p, c) = match nums.len() {
                    3 => ([nums[0], nums[1], nums[2]], DEFAULT_COLOR),
                    4 => ([nums[0], nums[1], nums[2]], DEFAULT_COLOR), // x y z w
                    6 => ([nums[0], nums[1], nums[2]], [nums[3], nums[4], nums[5]]),
                    k => {
                        return err(format!(
                            "line {line_no}: vertex has {k} numbers; 3 (x y z), 4 (x y z w; w is ignored, as for any polygon mesh) or 6 (x y z r g b) expected"
                        ))
                    }
                };
                if m.positions.len() >= MAX_ELEMENTS {
                    return err(format!("line {line_no}: more than {MAX_ELEMENTS} vertices"));
                }
                m.positions.push(p);
                m.colors.push(c);
            }
            "f" => {
                let corners: Vec<&str> = parts.collect();
                if corners.len() < 3 {
                    return err(format!(
                        "line {line_no}: face has {} vertices; at least 3 needed",
                        corners.len()
                    ));
                }
                let mut idx = Vec::with_capacity(corners.len());
                for c in corners {
                    let first = c.split('/').next().unwrap_or("");
                    let i: i64 = first.parse().map_err(|_| {
                        SceneError(format!(
                            "line {line_no}: face index '{c}' is not a whole number"
                        ))
                    })?;
                    if i == 0 {
                        return err(format!(
                            "line {line_no}: face index 0 (OBJ indices start at 1)"
                        ));
                    }
                    // A negative index counts back from the vertices read so far.
                    let abs = if i < 0 {
                        m.positions.len() as i64 + i + 1
                    } else {
                        i
                    };
                    if abs < 1 {
                        return err(format!(
                            "line {line_no}: face index {i} reaches before the first vertex ({} read so far)",
                            m.positions.len()
                        ));
                    }
                    idx.push(abs);
                }
                for k in 1..idx.len() - 1 {
                    if faces.len() >= MAX_ELEMENTS {
                        return err(format!(
                            "line {line_no}: more than {MAX_ELEMENTS} triangles"
                        ));
                    }
                    faces.push((line_no, [idx[0], idx[k], idx[k + 1]]));
                }
            }
            _ => {}
        }
    }
    let nv = m.positions.len() as i64;
    for (line_no, f) in faces {
        let mut t = [0u32; 3];
        for k in 0..3 {
            if f[k] > nv {
                return err(format!(
                    "line {line_no}: face index {} is past the last vertex ({nv} vertices)",
                    f[k]
                ));
            }
            t[k] = (f[k] - 1) as u32;
        }
        m.triangles.push(t);
    }
    Ok(m)
}

/// The statements of OBJ text with the line each starts on (1-based): comments removed, and a
/// line whose text (before any comment) ends in `\` joined to the next, as the format allows
/// for long faces. Borrowed unless joined.
fn statements<'a>(text: &'a str) -> impl Iterator<Item = (usize, Cow<'a, str>)> {
    let mut lines = text.lines().enumerate();
    core::iter::from_fn(move || {
        // A line's text before any comment.
        let code = |l: &'a str| l.split('#').next().unwrap_or("").trim_end();
        let (n, line) = lines.next()?;
        let first = code(line);
        let Some(mut joined) = first.strip_suffix('\\').map(str::to_owned) else {
            return Some((n + 1, Cow::Borrowed(first)));
        };
        // Continued: each next line is appended, with a space, until one does not end in `\`.
        for (_, next) in lines.by_ref() {
            let next = code(next);
            joined.push(' ');
            match next.strip_suffix('\\') {
                Some(more) => joined.push_str(more),
                None => {
                    joined.push_str(next);
                    break;
                }
            }
        }
        Some((n + 1, Cow::Owned(joined)))
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_fans_colours_and_relative_indices() {
        let m =
            parse_obj("v 0 0 0 1 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3 4\nf -4/1 -3//2 -2/3/4\n")
                .unwrap();
        assert_eq!(m.positions.len(), 4);
        assert_eq!(m.colors[0], [1.0, 0.0, 0.0]);
        assert_eq!(m.colors[1], DEFAULT_COLOR);
        assert_eq!(m.triangles, vec![[0, 1, 2], [0, 2, 3], [0, 1, 2]]);
    }

    #[test]
    fn a_byte_order_mark_is_skipped() {
        let m = parse_obj("\u{feff}v 0 0 0\r\nv 1 0 0\r\nv 0 1 0\r\nf 1 2 3\r\n").unwrap();
        assert_eq!(m.positions.len(), 3);
        assert_eq!(m.triangles, vec![[0, 1, 2]]);
    }

    #[test]
    fn a_vertex_weight_is_ignored() {
        // `v x y z w`: w weighs rational curves; polygon meshes ignore it.
        let m = parse_obj("v 2 0 0 2\nv 0 1 0 0.5\nv 0 0 1\nf 1 2 3\n").unwrap();
        assert_eq!(
            m.positions,
            vec![[2.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]
        );
        let e = parse_obj("v 0 0 0 1 1\n").unwrap_err().0;
        assert!(e.contains("5 numbers") && e.contains("w is ignored"), "{e}");
    }

    #[test]
    fn continued_lines_are_joined() {
        let text =
            "v 0 0 0\nv 1 \\\n  0 0 # a comment \\\nv 1 1 0\nv 0 1 0\nf 1 2 \\\n3 4 \\\n\nf 1 x\n";
        let e = parse_obj(text).unwrap_err().0;
        // The face that starts on line 6 continues through 7 and the empty line 8; line 9's
        // bad face is named by its own line.
        assert!(e.contains("line 9"), "{e}");
        let m = parse_obj(&text.replace("f 1 x\n", "")).unwrap();
        assert_eq!(m.positions[1], [1.0, 0.0, 0.0]);
        assert_eq!(m.positions.len(), 4);
        assert_eq!(m.triangles, vec![[0, 1, 2], [0, 2, 3]]);
        // A backslash inside a comment continues nothing.
        let m = parse_obj("v 0 0 0 # \\\nv 1 0 0\nv 0 1 0\nf 1 2 3\n").unwrap();
        assert_eq!(m.triangles, vec![[0, 1, 2]]);
    }

    #[test]
    fn bad_lines_are_named() {
        let e = |t: &str| parse_obj(t).unwrap_err().0;
        assert!(e("v 1 2\n").contains("line 1"));
        assert!(e("v 0 0 0\nv 1 x 0\n").contains("line 2"));
        assert!(e("v 0 0 0\nf 1 2\n").contains("at least 3"));
        assert!(e("v 0 0 0\nv 0 0 0\nv 0 0 0\nf 0 1 2\n").contains("index 0"));
        assert!(e("v 0 0 0\nv 0 0 0\nv 0 0 0\nf 1 2 4\n").contains("past the last"));
        assert!(e("v 0 0 0\nv 0 0 0\nv 0 0 0\nf -5 1 2\n").contains("before the first"));
        assert!(e("v 0 0 nan\n").contains("not finite"));
    }
}
