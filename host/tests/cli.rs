//! The `fixshade` command line as a user runs it. Every malformed input ends with exit code 2,
//! one line on stderr naming the file and the problem, and no output file; the options that
//! change an image (size, precision, depth format) give the image they promise.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::Command;

fn dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("fixshade-cli-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Runs `fixshade render FILE -o OUT.png` and checks the failure; returns stderr.
fn fails(file: &Path, expect: &[&str]) -> String {
    let out = file.with_extension("out.png");
    let o = Command::new(env!("CARGO_BIN_EXE_fixshade"))
        .arg("render")
        .arg(file)
        .arg("-o")
        .arg(&out)
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr).to_string();
    assert_eq!(o.status.code(), Some(2), "{}: {err}", file.display());
    assert_eq!(err.lines().count(), 1, "one line expected: {err}");
    assert!(
        !err.contains("panicked") && !err.contains("internal error"),
        "{err}"
    );
    let name = file.file_name().unwrap().to_string_lossy().to_string();
    assert!(err.contains(&name), "message does not name {name}: {err}");
    for e in expect {
        assert!(
            err.to_lowercase().contains(&e.to_lowercase()),
            "'{e}' not in: {err}"
        );
    }
    assert!(!out.exists(), "output written despite the error");
    let stray: Vec<_> = std::fs::read_dir(file.parent().unwrap())
        .unwrap()
        .filter_map(|e| e.ok())
        .filter(|e| e.file_name().to_string_lossy().ends_with(".tmp"))
        .collect();
    assert!(stray.is_empty(), "temporary output left behind");
    err
}

fn write(d: &Path, name: &str, text: &str) -> PathBuf {
    let p = d.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

const TRI: &str = "v 0 0 0\nv 1 0 0\nv 0 1 0\n";

#[test]
fn malformed_obj_files() {
    let d = dir("obj");
    for (name, text, expect) in [
        ("short.obj", "v 1 2\n", vec!["line 1", "3 (x y z)"]),
        (
            "word.obj",
            "v 0 0 0\nv 1 x 0\n",
            vec!["line 2", "not a number"],
        ),
        ("nan.obj", "v 0 0 nan\n", vec!["line 1", "not finite"]),
        ("inf.obj", "v 0 inf 0\n", vec!["not finite"]),
        (
            "zero.obj",
            &format!("{TRI}f 0 1 2\n"),
            vec!["line 4", "index 0"],
        ),
        ("neg.obj", &format!("{TRI}f -4 1 2\n"), vec!["line 4", "-4"]),
        (
            "past.obj",
            &format!("{TRI}f 1 2 4\n"),
            vec!["line 4", "past the last vertex"],
        ),
        ("two.obj", &format!("{TRI}f 1 2\n"), vec!["at least 3"]),
        (
            "float_index.obj",
            &format!("{TRI}f 1 2 2.5\n"),
            vec!["whole number"],
        ),
        (
            "truncated.obj",
            "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\nv 0.5 0.",
            vec!["line 5"],
        ),
        (
            "colour.obj",
            "v 0 0 0 1 nan 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n",
            vec!["not finite"],
        ),
        (
            "badcolour.obj",
            "v 0 0 0 -1 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n",
            vec!["colour of vertex 0"],
        ),
        // Files of no faces: other text (every unknown statement is skipped), or vertices alone.
        ("text.obj", "hello\n", vec!["no triangles"]),
        ("points.obj", TRI, vec!["no triangles"]),
    ] {
        fails(&write(&d, name, text), &expect);
    }
    let mut f = std::fs::File::create(d.join("binary.obj")).unwrap();
    f.write_all(&[0xff, 0xfe, 0x00, 0x41]).unwrap();
    fails(&d.join("binary.obj"), &["UTF-8"]);
}

/// An archive's arrays, by key.
type Arrays = Vec<(String, Vec<u8>)>;

use fixshade::load::npz::encode_npy as npy;

fn f8(v: &[f64]) -> Vec<u8> {
    v.iter().flat_map(|x| x.to_le_bytes()).collect()
}
fn i8s(v: &[i64]) -> Vec<u8> {
    v.iter().flat_map(|x| x.to_le_bytes()).collect()
}

/// The arrays of a valid one-triangle scene, by key.
fn valid_npz() -> Arrays {
    let s = |k: &str, d: Vec<u8>| (k.to_string(), d);
    vec![
        s(
            "verts",
            npy("<f8", "(3, 3)", &f8(&[0., 0., 0., 1., 0., 0., 0., 1., 0.])),
        ),
        s("vertex_colors", npy("<f8", "(3, 3)", &f8(&[0.5; 9]))),
        s("face_indices", npy("<i8", "(1, 3)", &i8s(&[0, 1, 2]))),
        s("cam_eye", npy("<f8", "(3,)", &f8(&[0., 0., 5.]))),
        s("cam_up", npy("<f8", "(3,)", &f8(&[0., 1., 0.]))),
        s("cam_lookat", npy("<f8", "(3,)", &f8(&[0., 0., 0.]))),
        s("ka", npy("<f8", "()", &f8(&[0.1]))),
        s("kd", npy("<f8", "()", &f8(&[0.8]))),
        s("ks", npy("<f8", "()", &f8(&[1.0]))),
        s("n", npy("<i8", "()", &i8s(&[1]))),
        s("light_positions", npy("<f8", "(1, 3)", &f8(&[0., 5., 5.]))),
        s(
            "light_intensities",
            npy("<f8", "(1, 3)", &f8(&[1., 1., 1.])),
        ),
        s("Ia", npy("<f8", "(3,)", &f8(&[0.2; 3]))),
        s("M", npy("<i8", "()", &i8s(&[16]))),
        s("N", npy("<i8", "()", &i8s(&[16]))),
        s("W", npy("<i8", "()", &i8s(&[1]))),
        s("H", npy("<i8", "()", &i8s(&[1]))),
        s("bg_color", npy("<f8", "(3,)", &f8(&[1., 1., 1.]))),
    ]
}

fn write_npz(path: &Path, arrays: &[(String, Vec<u8>)]) {
    let f = std::fs::File::create(path).unwrap();
    let mut z = zip::ZipWriter::new(f);
    for (k, data) in arrays {
        z.start_file(format!("{k}.npy"), zip::write::SimpleFileOptions::default())
            .unwrap();
        z.write_all(data).unwrap();
    }
    z.finish().unwrap();
}

fn with(key: &str, data: Vec<u8>) -> Arrays {
    let mut v = valid_npz();
    for e in &mut v {
        if e.0 == key {
            e.1 = data.clone();
        }
    }
    v
}

/// Renders `arrays` as `DIR/NAME.npz` to `DIR/NAME.png` and returns the PNG's bytes.
fn renders(d: &Path, name: &str, arrays: &Arrays) -> Vec<u8> {
    let (npz, png) = (d.join(format!("{name}.npz")), d.join(format!("{name}.png")));
    write_npz(&npz, arrays);
    let o = Command::new(env!("CARGO_BIN_EXE_fixshade"))
        .args([
            "render".as_ref(),
            npz.as_os_str(),
            "-o".as_ref(),
            png.as_os_str(),
        ])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    std::fs::read(&png).unwrap()
}

#[test]
fn the_valid_npz_renders() {
    let d = dir("npz-ok");
    let ok = renders(&d, "ok", &valid_npz());
    // One light may also be given as its 3 values (shape (3,)), as numpy saves a single vector.
    let mut one = valid_npz();
    for e in &mut one {
        match e.0.as_str() {
            "light_positions" => e.1 = npy("<f8", "(3,)", &f8(&[0., 5., 5.])),
            "light_intensities" => e.1 = npy("<f8", "(3,)", &f8(&[1., 1., 1.])),
            _ => {}
        }
    }
    assert_eq!(
        renders(&d, "one", &one),
        ok,
        "a (3,) light renders as a (1, 3) one"
    );
}

#[test]
fn a_fractional_exponent_renders_within_tolerance() {
    let d = dir("npz-frac");
    let whole = renders(&d, "whole", &with("n", npy("<f8", "()", &f8(&[2.0]))));
    let frac = with("n", npy("<f8", "()", &f8(&[2.5])));
    assert_ne!(renders(&d, "frac", &frac), whole, "n = 2.5 draws as n = 2");
    let npz = d.join("frac.npz");
    let o = Command::new(env!("CARGO_BIN_EXE_fixshade"))
        .args(["compare".as_ref(), npz.as_os_str()])
        .output()
        .unwrap();
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert_eq!(out.matches("within tolerance").count(), 8, "{out}");
}

#[test]
fn malformed_npz_files() {
    let d = dir("npz");
    std::fs::write(d.join("text.npz"), "this is not a zip").unwrap();
    fails(&d.join("text.npz"), &["not a valid .npz"]);
    let cases: Vec<(&str, Arrays, Vec<&str>)> = vec![
        (
            "nokey.npz",
            valid_npz()
                .into_iter()
                .filter(|e| e.0 != "cam_up")
                .collect(),
            vec!["missing key 'cam_up'"],
        ),
        (
            "colshape.npz",
            with("vertex_colors", npy("<f8", "(3, 2)", &f8(&[0.5; 6]))),
            vec!["vertex_colors", "N x 3"],
        ),
        (
            "faceshape.npz",
            with("face_indices", npy("<i8", "(3,)", &i8s(&[0, 1, 2]))),
            vec![],
        ),
        (
            "nofaces.npz",
            with("face_indices", npy("<i8", "(0, 3)", &[])),
            vec!["no triangles"],
        ),
        (
            "facefloat.npz",
            with("face_indices", npy("<f8", "(1, 3)", &f8(&[0., 1., 2.]))),
            vec!["face_indices", "integer"],
        ),
        (
            "faceidx.npz",
            with("face_indices", npy("<i8", "(1, 3)", &i8s(&[0, 1, 3]))),
            vec!["face_indices", "vertex 3"],
        ),
        (
            "faceneg.npz",
            with("face_indices", npy("<i8", "(1, 3)", &i8s(&[0, -1, 2]))),
            vec!["face_indices", "-1"],
        ),
        (
            "count.npz",
            with("vertex_colors", npy("<f8", "(2, 3)", &f8(&[0.5; 6]))),
            vec!["3 vertices but 2 vertex colours"],
        ),
        (
            "nan.npz",
            with(
                "verts",
                npy(
                    "<f8",
                    "(3, 3)",
                    &f8(&[0., f64::NAN, 0., 1., 0., 0., 0., 1., 0.]),
                ),
            ),
            vec!["vertex 0", "not finite"],
        ),
        (
            "inflight.npz",
            with(
                "light_positions",
                npy("<f8", "(1, 3)", &f8(&[0., f64::INFINITY, 5.])),
            ),
            vec!["light 0", "not finite"],
        ),
        (
            "dtype.npz",
            with("ka", npy("<c16", "()", &[0; 16])),
            vec!["ka", "dtype"],
        ),
        (
            "truncated.npz",
            with("verts", npy("<f8", "(3, 3)", &f8(&[0.; 8]))),
            vec!["verts", "bytes"],
        ),
        (
            "mszero.npz",
            with("M", npy("<i8", "()", &i8s(&[0]))),
            vec!["'M'", "positive"],
        ),
        (
            "msneg.npz",
            with("N", npy("<i8", "()", &i8s(&[-5]))),
            vec!["'N'", "positive"],
        ),
        (
            "mshuge.npz",
            with("N", npy("<i8", "()", &i8s(&[100_000]))),
            vec!["'N'", "limit"],
        ),
        (
            "msfrac.npz",
            with("M", npy("<f8", "()", &f8(&[16.5]))),
            vec!["'M'", "whole"],
        ),
        (
            "focal.npz",
            {
                let mut v = valid_npz();
                v.push(("focal".into(), npy("<f8", "()", &f8(&[0.0]))));
                v
            },
            vec!["focal length", "positive"],
        ),
        (
            "sensor.npz",
            with("W", npy("<f8", "()", &f8(&[-15.0]))),
            vec!["sensor width", "positive"],
        ),
        (
            "eye.npz",
            with("cam_lookat", npy("<f8", "(3,)", &f8(&[0., 0., 5.]))),
            vec!["eye and lookat coincide"],
        ),
        (
            "up.npz",
            with("cam_up", npy("<f8", "(3,)", &f8(&[0., 0., 2.]))),
            vec!["parallel"],
        ),
        (
            "nneg.npz",
            with("n", npy("<f8", "()", &f8(&[-0.5]))),
            vec!["Phong exponent", "-0.5"],
        ),
        (
            "lights.npz",
            with("light_intensities", npy("<f8", "(2, 3)", &f8(&[1.; 6]))),
            vec!["1 light positions but 2 light intensities"],
        ),
        (
            "badnpy.npz",
            with("kd", b"garbage".to_vec()),
            vec!["kd", "magic"],
        ),
    ];
    for (name, arrays, expect) in cases {
        write_npz(&d.join(name), &arrays);
        fails(&d.join(name), &expect);
    }
}

const SCENE: &str = r#"mesh = "m.obj"
[camera]
eye = [0.0, 0.0, 5.0]
lookat = [0.0, 0.0, 0.0]
up = [0.0, 1.0, 0.0]
focal = 1.0
sensor = [1.0, 1.0]
[image]
width = 16
height = 16
[material]
ka = 0.1
kd = 0.8
ks = 1.0
n = 1
ambient = [0.2, 0.2, 0.2]
[[light]]
position = [0.0, 5.0, 5.0]
intensity = [1.0, 1.0, 1.0]
"#;

#[test]
fn malformed_toml_files() {
    let d = dir("toml");
    write(&d, "m.obj", &format!("{TRI}f 1 2 3\n"));
    let ok = write(&d, "ok.toml", SCENE);
    let o = Command::new(env!("CARGO_BIN_EXE_fixshade"))
        .args([
            "render".as_ref(),
            ok.as_os_str(),
            "-o".as_ref(),
            d.join("ok.png").as_os_str(),
        ])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    for (name, text, expect) in [
        (
            "unknown.toml",
            SCENE.replace("ka = 0.1", "ka = 0.1\nshine = 3"),
            vec!["unknown field `shine`"],
        ),
        (
            "missing.toml",
            SCENE.replace("focal = 1.0\n", ""),
            vec!["missing field `focal`"],
        ),
        (
            "type.toml",
            SCENE.replace("width = 16", "width = \"wide\""),
            vec!["invalid type"],
        ),
        (
            "nomesh.toml",
            SCENE.replace("m.obj", "absent.obj"),
            vec!["absent.obj", "no such file"],
        ),
        (
            "nan.toml",
            SCENE.replace("kd = 0.8", "kd = nan"),
            vec!["kd"],
        ),
        (
            "inf.toml",
            SCENE.replace("eye = [0.0, 0.0, 5.0]", "eye = [0.0, inf, 5.0]"),
            vec!["camera eye", "not finite"],
        ),
        (
            "size0.toml",
            SCENE.replace("width = 16", "width = 0"),
            vec!["width 0"],
        ),
        (
            "sizeneg.toml",
            SCENE.replace("height = 16", "height = -3"),
            vec!["height -3"],
        ),
        (
            "sizebig.toml",
            SCENE.replace("width = 16", "width = 1000000000"),
            vec!["width 1000000000", "8192"],
        ),
        (
            "focal.toml",
            SCENE.replace("focal = 1.0", "focal = -1.0"),
            vec!["focal length"],
        ),
        (
            // 16 pixels across a field of 0.0014 degrees: 640 000 pixels per unit of x/z.
            "narrowlens.toml",
            SCENE.replace("focal = 1.0", "focal = 40000.0"),
            vec!["focal * pixels / sensor", "524288"],
        ),
        (
            // 16 pixels per 1000 units of x/z.
            "widelens.toml",
            SCENE.replace("sensor = [1.0, 1.0]", "sensor = [1000.0, 1.0]"),
            vec!["focal * pixels / sensor", "1/16"],
        ),
        (
            "sensor.toml",
            SCENE.replace("sensor = [1.0, 1.0]", "sensor = [1.0, 0.0]"),
            vec!["sensor height"],
        ),
        (
            "eye.toml",
            SCENE.replace("lookat = [0.0, 0.0, 0.0]", "lookat = [0.0, 0.0, 5.0]"),
            vec!["coincide"],
        ),
        (
            "up.toml",
            SCENE.replace("up = [0.0, 1.0, 0.0]", "up = [0.0, 0.0, -1.0]"),
            vec!["parallel"],
        ),
        (
            "lights.toml",
            SCENE.to_string()
                + &"[[light]]\nposition = [0.0, 1.0, 0.0]\nintensity = [1.0, 1.0, 1.0]\n".repeat(4),
            vec!["5 lights", "at most 4"],
        ),
        (
            "syntax.toml",
            SCENE.replace("[camera]", "[camera"),
            vec!["line"],
        ),
    ] {
        fails(&write(&d, name, &text), &expect);
    }
    write(&d, "badmesh.obj", "v 0 0\n");
    fails(
        &write(&d, "badmesh.toml", &SCENE.replace("m.obj", "badmesh.obj")),
        &["badmesh.obj", "line 1"],
    );
}

#[test]
fn other_bad_invocations() {
    let d = dir("misc");
    fails(&d.join("missing.npz"), &["no such file"]);
    fails(&write(&d, "scene.txt", "hello"), &["unknown scene type"]);
    std::fs::create_dir_all(d.join("folder.obj")).unwrap();
    fails(&d.join("folder.obj"), &["not a regular file"]);
    // An unknown light component and an output into a missing directory.
    let o = Command::new(env!("CARGO_BIN_EXE_fixshade"))
        .args(["render", "--light", "glow"])
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("glow"));
    let o = Command::new(env!("CARGO_BIN_EXE_fixshade"))
        .args([
            "render".as_ref(),
            "-o".as_ref(),
            d.join("no/such/dir/x.png").as_os_str(),
        ])
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("x.png") && err.lines().count() == 1, "{err}");
    // Unknown flags are usage errors, also code 2.
    let o = Command::new(env!("CARGO_BIN_EXE_fixshade"))
        .args(["render", "--bogus"])
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    // A depth entry is 16 or 32 bits.
    let o = Command::new(env!("CARGO_BIN_EXE_fixshade"))
        .args(["compare", "--depth-bits", "24"])
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("16 or 32 bits"));
    // Output named for another format, bands of no rows, and every output named as a
    // directory or in a missing one: one line each, nothing written.
    let p = |f: &str| d.join(f).display().to_string();
    let (jpg, plot, baked) = (p("x.jpg"), p("plot.png"), p("x.rs"));
    let out = |ext: &str| {
        std::fs::create_dir_all(d.join(format!("out.{ext}"))).unwrap();
        p(&format!("out.{ext}"))
    };
    let (png, rs, json, svg) = (out("png"), out("rs"), out("json"), out("svg"));
    let slash = format!("{}/", p("out"));
    let missing = |f: &str| p(&format!("no/such/dir/{f}"));
    let (missing_json, missing_svg) = (missing("x.json"), missing("x.svg"));
    let (missing_png, missing_rs) = (missing("x.png"), missing("x.rs"));
    let dir = "is a directory";
    let cases = [
        (vec!["render", "-o", &jpg], "name the file .png"),
        (
            vec!["bench", "--precision", "all", "--plot", &plot],
            "name the file .svg",
        ),
        (vec!["info", "--band", "0"], "--band 0"),
        (vec!["bake", "--band", "0", "-o", &baked], "--band 0"),
        (vec!["render", "-o", &slash], dir),
        (vec!["render", "-o", &png], dir),
        (
            vec!["bake", "--width", "8", "--height", "8", "-o", &rs],
            dir,
        ),
        (
            vec!["bench", "--frames", "1", "--width", "8", "--json", &json],
            dir,
        ),
        (
            vec!["bench", "--frames", "1", "--width", "8", "--plot", &svg],
            dir,
        ),
        // An output in a missing directory, found before the work (a sweep here).
        (
            vec!["bench", "--precision", "all", "--json", &missing_json],
            "no directory",
        ),
        (
            vec!["bench", "--precision", "all", "--plot", &missing_svg],
            "no directory",
        ),
        (vec!["compare", "--diff", &missing_png], "no directory"),
        (vec!["bake", "-o", &missing_rs], "no directory"),
    ];
    for (args, expect) in cases {
        let o = Command::new(env!("CARGO_BIN_EXE_fixshade"))
            .args(&args)
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
        assert!(
            err.contains(expect) && err.lines().count() == 1,
            "{args:?}: {err}"
        );
    }
    let left: Vec<_> = std::fs::read_dir(&d)
        .unwrap()
        .filter_map(|e| e.ok())
        .map(|e| e.file_name().to_string_lossy().to_string())
        .filter(|n| {
            ["x.jpg", "plot.png", "x.rs", "out"].contains(&n.as_str()) || n.ends_with(".tmp")
        })
        .collect();
    assert!(left.is_empty(), "{left:?} written despite the error");
}

/// An option that would be ignored is refused instead: the core's precision and depth bits for
/// the f32 renderers, and one image's output, shader and light for the report's figures. An
/// f32 renderer's bench line names no precision.
#[test]
fn options_that_would_be_ignored_are_refused() {
    let run = |args: &[&str]| {
        Command::new(env!("CARGO_BIN_EXE_fixshade"))
            .args(args)
            .output()
            .unwrap()
    };
    let figs = dir("ignored").join("figures");
    let figs = figs.to_str().unwrap();
    for args in [
        &["render", "--reference", "--precision", "fast"][..],
        &["render", "--reference", "--depth-bits", "16"],
        &["render", "--figures", figs, "-o", "x.png"],
        &["render", "--figures", figs, "--shader", "gouraud"],
        &["render", "--figures", figs, "--light", "ambient"],
        &["bench", "--reference", "--precision", "all"],
        &["bench", "--reference", "--depth-bits", "16"],
        &["bench", "--plain", "--precision", "affine"],
        &["bench", "--plain", "--depth-bits", "16"],
    ] {
        let o = run(args);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
        assert!(err.contains("cannot be used with"), "{args:?}: {err}");
    }
    assert!(
        !Path::new(figs).exists(),
        "figures written despite the error"
    );
    for (renderer, who) in [
        ("--reference", "f32 reference"),
        ("--plain", "plain f32 renderer"),
    ] {
        let o = run(&["bench", renderer, "--frames", "1", "--width", "16"]);
        let out = String::from_utf8_lossy(&o.stdout);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        assert!(
            out.contains(&format!("phong all ({who}, 1 thread)")),
            "{out}"
        );
    }
}

/// `compare --diff` writes one heat map, the last configuration's (Phong, all components): the
/// image's size, the object's pixels marked, and some pixels of the `fast` precision's error.
#[test]
fn compare_writes_the_last_configurations_heat_map() {
    let png = dir("diff").join("map.png");
    let o = Command::new(env!("CARGO_BIN_EXE_fixshade"))
        .args(["compare", "--width", "48", "--height", "36"])
        .args(["--precision", "fast", "--diff"])
        .arg(&png)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let map = image::open(&png).unwrap().to_rgb8();
    assert_eq!(map.dimensions(), (48, 36));
    let object = map.pixels().filter(|p| p[0] >= 24).count();
    let off = map.pixels().filter(|p| p[0] > 24).count();
    assert!(object > 100 && off > 0, "{object} object pixels, {off} off");
}

/// `compare --depth-bits 16` renders the built-in scene through a 16-bit depth buffer within
/// tolerance, `render --depth-bits 16` writes its image, and `bench --depth-bits 16` times it.
#[test]
fn sixteen_bit_depth_from_the_command_line() {
    let o = Command::new(env!("CARGO_BIN_EXE_fixshade"))
        .args(["compare", "--light", "all", "--depth-bits", "16"])
        .output()
        .unwrap();
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success(), "{out}");
    assert_eq!(out.matches("within tolerance").count(), 2, "{out}");
    let png = dir("depth16").join("d16.png");
    let o = Command::new(env!("CARGO_BIN_EXE_fixshade"))
        .args([
            "render".as_ref(),
            "--depth-bits".as_ref(),
            "16".as_ref(),
            "-o".as_ref(),
            png.as_os_str(),
        ])
        .output()
        .unwrap();
    assert!(o.status.success() && png.exists());
    let o = Command::new(env!("CARGO_BIN_EXE_fixshade"))
        .args(["bench", "--frames", "1", "--depth-bits", "16"])
        .output()
        .unwrap();
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success() && out.contains("16-bit depth"), "{out}");
}

/// `render` and `compare` take the image size and the core's precision, as `bench` does.
#[test]
fn size_and_precision_from_the_command_line() {
    let png = dir("size").join("small.png");
    let o = Command::new(env!("CARGO_BIN_EXE_fixshade"))
        .args([
            "render",
            "--width",
            "40",
            "--height",
            "30",
            "--precision",
            "fast",
            "-o",
        ])
        .arg(&png)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    // The PNG header's width and height (big-endian, after the signature and chunk header).
    let bytes = std::fs::read(&png).unwrap();
    let be = |k: usize| u32::from_be_bytes(bytes[k..k + 4].try_into().unwrap());
    assert_eq!((be(16), be(20)), (40, 30));
    let mean = |precision: &str| {
        let o = Command::new(env!("CARGO_BIN_EXE_fixshade"))
            .args(["compare", "--json", "--shader", "phong", "--light", "all"])
            .args(["--width", "96", "--height", "96", "--precision", precision])
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
        let row = &v["results"][0];
        assert!(row["object_pixels"].as_u64().unwrap() > 1000, "{row}");
        row["mean"].as_f64().unwrap()
    };
    let (default, fast) = (mean("default"), mean("fast"));
    assert!(
        default < fast && fast < 0.5,
        "default {default}, fast {fast}"
    );
}

#[test]
fn a_vertex_of_40000_triangles_renders() {
    // 40000 triangles around one vertex: its normal sum (Q1.30 per face, in i64) holds them,
    // and the fan's normal there is the plane's.
    let d = dir("valence");
    let mut text = String::from("v 0 0 0\n");
    let n = 40_000;
    for k in 0..=n {
        let a = k as f64 * std::f64::consts::TAU / n as f64;
        text.push_str(&format!("v {} {} 0\n", a.cos(), a.sin()));
    }
    for k in 0..n {
        text.push_str(&format!("f 1 {} {}\n", k + 2, k + 3));
    }
    let obj = write(&d, "fan.obj", &text);
    let scene = fixshade::load::obj::parse_obj(&text).unwrap();
    let core = fixshade::CoreScene::from_desc(&fixshade::load::framed_scene(scene)).unwrap();
    assert_eq!(core.normals[0].map(|c| c.to_bits()), [0, 0, 1 << 14]);
    let out = d.join("fan.png");
    let o = Command::new(env!("CARGO_BIN_EXE_fixshade"))
        .args(["render", obj.to_str().unwrap(), "-o", out.to_str().unwrap()])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
}

#[test]
fn a_scene_beyond_the_grid_warns_and_renders() {
    // A sphere of radius 1 on a plane `r` units across: at 10^7 the grid's step (1/16 unit)
    // moves the sphere's vertices by about 2 pixels, and every command that draws with the
    // core says so on stderr, yet draws; at 10^3 it says nothing.
    let d = dir("grid");
    let mut sphere = String::new();
    let (nlat, nlon) = (8, 12);
    for i in 0..=nlat {
        let th = std::f64::consts::PI * i as f64 / nlat as f64;
        for j in 0..nlon {
            let ph = std::f64::consts::TAU * j as f64 / nlon as f64;
            let (x, y, z) = (th.sin() * ph.cos(), th.cos(), th.sin() * ph.sin());
            sphere.push_str(&format!("v {x} {y} {z}\n"));
        }
    }
    for i in 0..nlat {
        for j in 0..nlon {
            let a = i * nlon + j + 1;
            let b = i * nlon + (j + 1) % nlon + 1;
            sphere.push_str(&format!(
                "f {a} {b} {}\nf {b} {} {}\n",
                b + nlon,
                b + nlon,
                a + nlon
            ));
        }
    }
    let base = (nlat + 1) * nlon;
    for (r, warns) in [(1e7, true), (1e3, false)] {
        let mut text = sphere.clone();
        for (x, z) in [(-r, -r), (-r, r), (r, r), (r, -r)] {
            text.push_str(&format!("v {x} -1 {z}\n"));
        }
        text.push_str(&format!(
            "f {} {} {} {}\n",
            base + 1,
            base + 2,
            base + 3,
            base + 4
        ));
        write(&d, "ground.obj", &text);
        let toml = write(
            &d,
            "ground.toml",
            "mesh = \"ground.obj\"\n[camera]\neye = [0.5, 1.0, 4.0]\nlookat = [0.0, 0.0, 0.0]\n\
             up = [0.0, 1.0, 0.0]\nfocal = 50.0\nsensor = [36.0, 36.0]\n[image]\nwidth = 256\n\
             height = 256\n[material]\nka = 0.1\nkd = 0.8\nks = 0.5\nn = 10\n\
             [[light]]\nposition = [3.0, 5.0, 4.0]\nintensity = [1.0, 1.0, 1.0]\n",
        );
        let out = d.join("ground.png");
        let o = Command::new(env!("CARGO_BIN_EXE_fixshade"))
            .args([
                "render",
                toml.to_str().unwrap(),
                "-o",
                out.to_str().unwrap(),
            ])
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(o.status.success(), "{err}");
        assert!(out.exists());
        assert_eq!(
            err.contains("warning") && err.contains("half a pixel"),
            warns,
            "{r}: {err}"
        );
        let info = Command::new(env!("CARGO_BIN_EXE_fixshade"))
            .args(["info", toml.to_str().unwrap()])
            .output()
            .unwrap();
        let text = String::from_utf8_lossy(&info.stdout);
        assert!(text.contains("grid error"), "{text}");
        assert_eq!(text.contains(": visible"), warns, "{text}");
        std::fs::remove_file(&out).unwrap();
    }
}

/// `bench --plain` times the plain f32 renderer and gives its error against the reference; it
/// cannot be asked with `--reference`, nor on threads, which only the core's bands use.
#[test]
fn bench_times_the_plain_renderer() {
    let run = |args: &[&str]| {
        Command::new(env!("CARGO_BIN_EXE_fixshade"))
            .args(["bench", "--frames", "2", "--width", "64", "--height", "64"])
            .args(args)
            .output()
            .unwrap()
    };
    let o = run(&["--plain"]);
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(out.contains("(plain f32 renderer, 1 thread)"), "{out}");
    assert!(
        out.contains("2 frames") && out.contains("error mean"),
        "{out}"
    );
    for bad in [
        &["--plain", "--reference"][..],
        &["--plain", "--threads", "2"],
    ] {
        let o = run(bad);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{bad:?}: {err}");
        assert!(!err.contains("panicked"), "{err}");
    }
    let err = String::from_utf8_lossy(&run(&["--reference", "--threads", "2"]).stderr).to_string();
    assert!(err.contains("only the core renders in bands"), "{err}");
}

/// `bench --threads N` names the threads it drew on: N, or one a row where the frame has fewer
/// rows than N; the JSON gives the same number.
#[test]
fn bench_names_the_threads_it_used() {
    let json = dir("threads").join("bench.json");
    for (threads, used) in [("5", "5 threads"), ("40", "16 threads"), ("1", "1 thread)")] {
        let o = Command::new(env!("CARGO_BIN_EXE_fixshade"))
            .args(["bench", "--frames", "1", "--width", "24", "--height", "16"])
            .args(["--threads", threads, "--json"])
            .arg(&json)
            .output()
            .unwrap();
        let out = String::from_utf8_lossy(&o.stdout);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        assert!(
            out.contains(&format!("(fixed-point core, {used}")),
            "{threads}: {out}"
        );
        assert!(out.contains(", 1 frame), "), "{out}");
        let v: serde_json::Value = serde_json::from_slice(&std::fs::read(&json).unwrap()).unwrap();
        let n = used.split(' ').next().unwrap().parse::<u64>().unwrap();
        assert_eq!(v[0]["result"]["threads"].as_u64(), Some(n), "{v}");
    }
}

/// `bench --growth` gives a row a size, each with its time and error, on the renderer, threads
/// and depth bits asked, as text and JSON; what it would ignore is refused.
#[test]
fn bench_growth_rows_carry_their_error() {
    let json = dir("growth").join("growth.json");
    let run = |args: &[&str]| {
        Command::new(env!("CARGO_BIN_EXE_fixshade"))
            .args(["bench", "--frames", "1"])
            .args(args)
            .output()
            .unwrap()
    };
    let j = json.to_str().unwrap();
    let o = run(&[
        "--growth",
        "size",
        "--threads",
        "2",
        "--depth-bits",
        "16",
        "--json",
        j,
    ]);
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(out.contains("(fixed-point core, 16-bit depth)"), "{out}");
    for (pixels, side) in [(16384, 128), (262144, 512), (4194304, 2048)] {
        assert!(
            out.contains(&format!("| {pixels} | {side}x{side} | 2 | ")),
            "{out}"
        );
    }
    let v: serde_json::Value = serde_json::from_slice(&std::fs::read(&json).unwrap()).unwrap();
    let rows = v.as_array().unwrap();
    assert_eq!(rows.len(), 5, "{v}");
    for r in rows {
        let e = &r["result"]["error"];
        assert!(
            e["mean"].as_f64().unwrap() < 0.5 && e["max"].as_u64().is_some(),
            "{r}"
        );
        assert_eq!(r["result"]["threads"].as_u64(), Some(2), "{r}");
    }
    let o = run(&["--growth", "triangles", "--plain"]);
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(
        out.contains("generated spheres") && out.contains("(plain f32 renderer)"),
        "{out}"
    );
    assert!(out.contains("| 999900 | 512x512 | 1 | "), "{out}");
    for (bad, says) in [
        (
            &["--growth", "size", "--width", "64"][..],
            "cannot be used with",
        ),
        (
            &["--growth", "size", "--precision", "all"],
            "name one --precision",
        ),
        (&["--growth", "triangles", "scene.obj"], "takes no scene"),
        (
            &["--growth", "size", "--plot", "x.svg"],
            "cannot be used with",
        ),
        (&["--growth", "area"], "possible values: triangles, size"),
    ] {
        let o = run(bad);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{bad:?}: {err}");
        assert!(err.contains(says), "{bad:?}: {err}");
    }
}

/// `bench --against R` times the core and R in one run, a frame of each in turn, and gives the
/// ratio, as text and as JSON; a renderer it does not know, a sweep or threads are refused.
#[test]
fn bench_against_times_two_renderers_in_turn() {
    let json = dir("against").join("pair.json");
    let o = Command::new(env!("CARGO_BIN_EXE_fixshade"))
        .args(["bench", "--frames", "3", "--width", "48", "--height", "48"])
        .args(["--against", "plain", "--json"])
        .arg(&json)
        .output()
        .unwrap();
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    for part in [
        "3 frames of each in turn",
        "(fixed-point core)",
        "(plain f32 renderer)",
    ] {
        assert!(out.contains(part), "'{part}' not in: {out}");
    }
    assert!(out.contains("time ratio"), "{out}");
    let v: serde_json::Value = serde_json::from_slice(&std::fs::read(&json).unwrap()).unwrap();
    let ratio = v["ratio_median"].as_f64().unwrap();
    let (a, b) = (
        v["first"]["ms_median"].as_f64().unwrap(),
        v["second"]["ms_median"].as_f64().unwrap(),
    );
    assert!(ratio > 0.0 && a > 0.0 && b > 0.0, "{v}");
    assert_eq!(v["second"]["frames"].as_u64(), Some(3), "{v}");
    for bad in [
        &["--against", "euc"][..],
        &["--against", "plain", "--precision", "all"],
        &["--against", "reference", "--threads", "2"],
        &["--against", "plain", "--reference"],
    ] {
        let o = Command::new(env!("CARGO_BIN_EXE_fixshade"))
            .args(["bench", "--frames", "1", "--width", "16"])
            .args(bad)
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{bad:?}: {err}");
        assert!(!err.contains("panicked"), "{err}");
    }
}

/// Every command with `--precision` names, in its help, each configuration that
/// `fixshade::bench::PRECISIONS` holds: clap's doc comments cannot take the constant, so the
/// names are written by hand, and this keeps them from drifting.
#[test]
fn the_help_names_every_precision() {
    for command in ["render", "bench", "bake", "compare"] {
        let o = Command::new(env!("CARGO_BIN_EXE_fixshade"))
            .args([command, "--help"])
            .output()
            .unwrap();
        assert!(o.status.success(), "{command} --help");
        let help = String::from_utf8_lossy(&o.stdout);
        // The option's paragraph: its line and those after it up to the next option's.
        let mut lines = help
            .lines()
            .skip_while(|l| !l.contains("--precision <PRECISION>"));
        let first = lines.next().expect(command);
        let rest = lines.take_while(|l| !l.trim_start().starts_with('-'));
        let paragraph: Vec<&str> = [first].into_iter().chain(rest).collect();
        // Without clap's `[default: default]`, which names one precision whatever the text.
        let text = paragraph
            .iter()
            .map(|l| l.split("[default:").next().unwrap_or(l));
        let words = text.flat_map(|l| l.split(|c: char| !c.is_alphanumeric()));
        let names: Vec<&str> = words.filter(|w| !w.is_empty()).collect();
        for (name, _) in fixshade::bench::PRECISIONS {
            assert!(
                names.contains(&name),
                "{command} --help: no {name} in {paragraph:?}"
            );
        }
    }
}
