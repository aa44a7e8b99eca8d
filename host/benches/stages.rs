//! Per-stage and whole-frame timings on the course scene (`../shared/scenes/h3.npz`, 512 x 512):
//! `cargo bench -p fixshade`. Stages: vertex normals; the vertex stage (transform, project,
//! light for Gouraud, and the front-to-back sort); clip and fill (coverage only); whole frames;
//! and shading, on `data/square.toml` (two triangles across the course scene's view, so that
//! setup is nothing and every pixel is depth-tested and shaded once): its whole frame against
//! its coverage alone. The shade stage runs even when the course scene is absent.

use criterion::{criterion_group, criterion_main, Criterion};
use fixshade::{CoreBuffers, CoreScene};
use fixshade_core::{vertex_normals, Frame, Options, Shading};
use std::hint::black_box;

fn stages(c: &mut Criterion) {
    shade(c);
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../shared/scenes/h3.npz");
    let Ok(desc) = fixshade::load::load_scene(&path) else {
        eprintln!(
            "notice: {} not found; the course scene's benches skipped",
            path.display()
        );
        return;
    };
    let scene = CoreScene::from_desc(&desc).unwrap();
    let s = scene.scene().unwrap();
    let (w, h) = (scene.width, scene.height);
    let mut buf = CoreBuffers::new(&scene);
    let mut sums = vec![[0i64; 3]; scene.positions.len()];
    let mut normals = scene.normals.clone();
    c.bench_function("normals", |b| {
        b.iter(|| {
            vertex_normals(
                black_box(&scene.positions),
                &scene.triangles,
                &mut normals,
                &mut sums,
            )
            .unwrap()
        })
    });
    for shading in [Shading::Gouraud, Shading::Phong] {
        let o = Options {
            shading,
            ..Options::default()
        };
        c.bench_function(&format!("vertex stage and sort ({shading:?})"), |b| {
            b.iter(|| {
                let f = Frame::new_sorted(&s, o, w, h, &mut buf.vertices, &mut buf.order).unwrap();
                black_box(f.width());
            })
        });
        let mut hits = vec![0u8; w * h];
        c.bench_function(
            &format!("clip and fill, coverage only ({shading:?})"),
            |b| {
                let f = Frame::new(&s, o, w, h, &mut buf.vertices).unwrap();
                b.iter(|| f.count_coverage(0..h, black_box(&mut hits)).unwrap())
            },
        );
        c.bench_function(&format!("whole frame ({shading:?})"), |b| {
            b.iter(|| fixshade::bench::render_frame(&scene, o, black_box(&mut buf), 1).unwrap())
        });
    }
}

/// The shade stage: `data/square.toml`, a square across the whole view of the course scene's
/// camera with its light and material, so that each of the 262 144 pixels is depth-tested and
/// shaded once. The whole frame less its coverage alone is the per-pixel fragment work.
fn shade(c: &mut Criterion) {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../data/square.toml");
    let desc = fixshade::load::load_scene(&path).unwrap();
    let scene = CoreScene::from_desc(&desc).unwrap();
    let s = scene.scene().unwrap();
    let (w, h) = (scene.width, scene.height);
    let mut buf = CoreBuffers::new(&scene);
    let mut hits = vec![0u8; w * h];
    for shading in [Shading::Gouraud, Shading::Phong] {
        let o = Options {
            shading,
            ..Options::default()
        };
        c.bench_function(&format!("square, coverage only ({shading:?})"), |b| {
            let f = Frame::new(&s, o, w, h, &mut buf.vertices).unwrap();
            b.iter(|| f.count_coverage(0..h, black_box(&mut hits)).unwrap())
        });
        c.bench_function(&format!("square, whole frame ({shading:?})"), |b| {
            b.iter(|| fixshade::bench::render_frame(&scene, o, black_box(&mut buf), 1).unwrap())
        });
    }
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(20);
    targets = stages
}
criterion_main!(benches);
