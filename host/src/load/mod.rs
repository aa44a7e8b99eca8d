//! Scene loaders: `.npz` (the course's layout), `.obj` (a mesh alone, framed automatically) and
//! `.toml` (a scene file naming a mesh). Every error names the file and the problem.

pub mod npz;
pub mod obj;

use crate::scene::{err, LightDesc, SceneDesc, SceneError};
use serde::Deserialize;
use std::path::{Path, PathBuf};

/// Largest scene file read (refused before reading).
pub const MAX_FILE_BYTES: u64 = 1 << 31;

/// The built-in default scene: `data/default.toml` and its mesh, embedded in the binary.
pub const DEFAULT_SCENE_TOML: &str = include_str!("../../../data/default.toml");
/// The mesh the default scene names.
pub const DEFAULT_SCENE_OBJ: &str = include_str!("../../../data/default.obj");

/// Loads a scene from a file, by its extension; a file with no triangles is refused. Messages
/// start with the file's path.
pub fn load_scene(path: &Path) -> Result<SceneDesc, SceneError> {
    let named = |e: SceneError| SceneError(format!("{}: {}", path.display(), e.0));
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase);
    let bytes = read_file(path).map_err(named)?;
    let scene = match ext.as_deref() {
        Some("npz") => npz::load_npz(&bytes).map_err(named),
        Some("obj") => {
            let text = std::str::from_utf8(&bytes)
                .map_err(|_| named(SceneError("not UTF-8 text".into())))?;
            let mesh = obj::parse_obj(text).map_err(named)?;
            let scene = framed_scene(mesh);
            scene.validate().map_err(named)?;
            Ok(scene)
        }
        Some("toml") => {
            let text = std::str::from_utf8(&bytes)
                .map_err(|_| named(SceneError("not UTF-8 text".into())))?;
            let dir = path.parent().unwrap_or(Path::new("."));
            load_toml(text, &|mesh: &str| {
                let p = dir.join(mesh);
                let b = read_file(&p)
                    .map_err(|e| SceneError(format!("mesh {}: {}", p.display(), e.0)))?;
                String::from_utf8(b)
                    .map_err(|_| SceneError(format!("mesh {}: not UTF-8 text", p.display())))
            })
            .map_err(named)
        }
        _ => Err(named(SceneError(
            "unknown scene type: expected a .npz, .obj or .toml file".into(),
        ))),
    }?;
    // A scene may hold no triangles (it renders the background), but a file of none is
    // never what its user meant to render: an OBJ file of some other text, say.
    if scene.triangles.is_empty() {
        return Err(named(SceneError(
            "the mesh has no triangles (an OBJ mesh's `f` lines): nothing to draw".into(),
        )));
    }
    Ok(scene)
}

/// The built-in default scene.
pub fn default_scene() -> Result<SceneDesc, SceneError> {
    load_toml(DEFAULT_SCENE_TOML, &|_| Ok(DEFAULT_SCENE_OBJ.to_string()))
        .map_err(|e| SceneError(format!("built-in scene: {}", e.0)))
}

fn read_file(path: &Path) -> Result<Vec<u8>, SceneError> {
    let meta = std::fs::metadata(path).map_err(|e| SceneError(io_message(&e)))?;
    if !meta.is_file() {
        return err("not a regular file");
    }
    if meta.len() > MAX_FILE_BYTES {
        return err(format!(
            "{} bytes exceeds the {MAX_FILE_BYTES}-byte limit",
            meta.len()
        ));
    }
    std::fs::read(path).map_err(|e| SceneError(io_message(&e)))
}

fn io_message(e: &std::io::Error) -> String {
    match e.kind() {
        std::io::ErrorKind::NotFound => "no such file".into(),
        std::io::ErrorKind::PermissionDenied => "permission denied".into(),
        _ => format!("cannot read: {e}"),
    }
}

/// Default material, light and image for a mesh given alone (the course's lens and image).
pub fn framed_scene(mesh: obj::ObjMesh) -> SceneDesc {
    let (centre, radius) = bounds(&mesh.positions);
    // Lens as in the course: focal 70, sensor 15 x 15: half-angle atan(7.5 / 70). The bounding
    // sphere fits with a 10% margin.
    let (focal, half) = (70.0f64, 7.5f64);
    let dist = radius * 1.1 * (focal * focal + half * half).sqrt() / half;
    let eye = [centre[0], centre[1], centre[2] + dist];
    SceneDesc {
        positions: mesh.positions,
        colors: mesh.colors,
        triangles: mesh.triangles,
        eye,
        lookat: centre,
        up: [0.0, 1.0, 0.0],
        focal,
        sensor: [2.0 * half, 2.0 * half],
        image: [512, 512],
        ka: 0.2,
        kd: 0.7,
        ks: 0.5,
        n: 20.0,
        ambient: [1.0; 3],
        lights: vec![LightDesc {
            position: [
                centre[0] + 2.0 * radius,
                centre[1] + 4.0 * radius,
                centre[2] + 4.0 * radius,
            ],
            intensity: [1.0; 3],
        }],
        background: [1.0; 3],
    }
}

/// Centre of the bounding box and radius of the sphere around it (1 for an empty mesh).
fn bounds(p: &[[f64; 3]]) -> ([f64; 3], f64) {
    if p.is_empty() {
        return ([0.0; 3], 1.0);
    }
    let mut lo = [f64::INFINITY; 3];
    let mut hi = [f64::NEG_INFINITY; 3];
    for v in p {
        for k in 0..3 {
            lo[k] = lo[k].min(v[k]);
            hi[k] = hi[k].max(v[k]);
        }
    }
    let c = [0, 1, 2].map(|k| (lo[k] + hi[k]) / 2.0);
    let r = p
        .iter()
        .map(|v| (0..3).map(|k| (v[k] - c[k]).powi(2)).sum::<f64>().sqrt())
        .fold(0.0, f64::max);
    (c, if r > 0.0 { r } else { 1.0 })
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct TomlScene {
    mesh: String,
    camera: TomlCamera,
    image: TomlImage,
    material: TomlMaterial,
    #[serde(default)]
    light: Vec<TomlLight>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct TomlCamera {
    eye: [f64; 3],
    lookat: [f64; 3],
    up: [f64; 3],
    focal: f64,
    sensor: [f64; 2],
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct TomlImage {
    width: i64,
    height: i64,
    #[serde(default = "white")]
    background: [f64; 3],
}

fn white() -> [f64; 3] {
    [1.0; 3]
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct TomlMaterial {
    ka: f64,
    kd: f64,
    ks: f64,
    n: f64,
    #[serde(default = "white")]
    ambient: [f64; 3],
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct TomlLight {
    position: [f64; 3],
    intensity: [f64; 3],
}

/// Parses a TOML scene; `mesh` reads the OBJ text the scene names.
pub fn load_toml(
    text: &str,
    mesh: &dyn Fn(&str) -> Result<String, SceneError>,
) -> Result<SceneDesc, SceneError> {
    let t: TomlScene = toml::from_str(text).map_err(|e| {
        let msg = e.message().split_whitespace().collect::<Vec<_>>().join(" ");
        let at = e
            .span()
            .map(|s| {
                format!(
                    " (line {})",
                    text[..s.start.min(text.len())].lines().count().max(1)
                )
            })
            .unwrap_or_default();
        SceneError(format!("{msg}{at}"))
    })?;
    let size = |v: i64, what: &str| -> Result<usize, SceneError> {
        if v < 1 || v > crate::scene::MAX_IMAGE_DIM as i64 {
            return err(format!(
                "image {what} {v}: must be 1..={} pixels",
                crate::scene::MAX_IMAGE_DIM
            ));
        }
        Ok(v as usize)
    };
    let image = [
        size(t.image.width, "width")?,
        size(t.image.height, "height")?,
    ];
    let text = mesh(&t.mesh)?;
    let m = obj::parse_obj(&text).map_err(|e| SceneError(format!("mesh {}: {}", t.mesh, e.0)))?;
    let scene = SceneDesc {
        positions: m.positions,
        colors: m.colors,
        triangles: m.triangles,
        eye: t.camera.eye,
        lookat: t.camera.lookat,
        up: t.camera.up,
        focal: t.camera.focal,
        sensor: t.camera.sensor,
        image,
        ka: t.material.ka,
        kd: t.material.kd,
        ks: t.material.ks,
        n: t.material.n,
        ambient: t.material.ambient,
        lights: t
            .light
            .into_iter()
            .map(|l| LightDesc {
                position: l.position,
                intensity: l.intensity,
            })
            .collect(),
        background: t.image.background,
    };
    scene.validate()?;
    Ok(scene)
}

/// Where a scene came from, for messages.
pub fn scene_name(path: Option<&PathBuf>) -> String {
    path.map(|p| p.display().to_string())
        .unwrap_or_else(|| "built-in scene".into())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The smallest TOML scene: no lights, and the background and ambient light left white.
    #[test]
    fn toml_defaults_are_white() {
        let text = "mesh = \"m.obj\"\n[camera]\neye = [0, 0, 5]\nlookat = [0, 0, 0]\n\
                    up = [0, 1, 0]\nfocal = 1\nsensor = [1, 1]\n[image]\nwidth = 8\nheight = 8\n\
                    [material]\nka = 0.5\nkd = 0.5\nks = 0\nn = 1\n";
        let mesh = |_: &str| Ok("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n".to_string());
        let s = load_toml(text, &mesh).unwrap();
        assert_eq!((s.ambient, s.background), ([1.0; 3], [1.0; 3]));
        assert!(s.lights.is_empty());
        assert_eq!(s.image, [8, 8]);
    }
}
