//! Frame timing with its error: the `bench` command's engine.
//!
//! A run loads and converts the scene once, allocates every buffer once, then renders `frames`
//! frames (each a full frame of work: the vertex stage, clipping, filling and shading), timing
//! each. The error figures come from one more render compared with the reference, outside the
//! timed loop, so `--frames 3` minus `--frames 1` counts exactly two frames of work.

use crate::compare::{compare, ErrorStats};
use crate::convert::{CoreBuffers, CoreScene};
use crate::reference::{render_reference, RefImage};
use crate::scene::{SceneDesc, SceneError};
use fixshade_core::{Frame, Options, RgbColor};
use serde::Serialize;
use std::time::Instant;

/// What one bench run measures.
#[derive(Clone, Copy, Debug)]
pub struct BenchConfig {
    /// Shading, components, culling.
    pub options: Options,
    /// Time the f32 reference instead of the core.
    pub reference: bool,
    /// Frames to render (at least 1).
    pub frames: usize,
    /// Threads (horizontal bands of one frame); 1 renders on the calling thread.
    pub threads: usize,
}

/// The figures of one run.
#[derive(Clone, Debug, Serialize)]
pub struct BenchResult {
    /// Median milliseconds per frame.
    pub ms_median: f64,
    /// Fastest frame.
    pub ms_min: f64,
    /// Slowest frame.
    pub ms_max: f64,
    /// Frames timed.
    pub frames: usize,
    /// Pixels drawn per frame (the object's pixels).
    pub object_pixels: usize,
    /// Object pixels per second at the median frame time.
    pub pixels_per_second: f64,
    /// Error against the reference (zero when timing the reference itself).
    pub error: ErrorStats,
}

/// Renders one frame of `scene` through the core into `buf`, in `threads` bands.
pub fn render_frame(
    scene: &CoreScene,
    options: Options,
    buf: &mut CoreBuffers,
    threads: usize,
) -> Result<(), SceneError> {
    let s = scene.scene()?;
    let (w, h) = (scene.width, scene.height);
    let frame = Frame::new_sorted(&s, options, w, h, &mut buf.vertices, &mut buf.order)
        .map_err(|e| SceneError(format!("frame: {e}")))?;
    let threads = threads.clamp(1, h);
    if threads == 1 {
        return frame
            .render(&mut buf.colors, &mut buf.depth)
            .map_err(|e| SceneError(format!("render: {e}")));
    }
    let rows = h.div_ceil(threads);
    let frame = &frame;
    std::thread::scope(|sc| {
        let jobs: Vec<_> = buf
            .colors
            .chunks_mut(rows * w)
            .zip(buf.depth.chunks_mut(rows * w))
            .enumerate()
            .map(|(k, (c, d))| {
                sc.spawn(move || {
                    let y0 = k * rows;
                    frame.render_band(y0..y0 + c.len() / w, c, d)
                })
            })
            .collect();
        for j in jobs {
            match j.join() {
                Ok(r) => r.map_err(|e| SceneError(format!("render: {e}")))?,
                Err(_) => return Err(SceneError("a render thread failed".into())),
            }
        }
        Ok(())
    })
}

fn core_to_image(scene: &CoreScene, buf: &CoreBuffers) -> RefImage {
    RefImage {
        width: scene.width,
        height: scene.height,
        rgb: buf.colors.iter().map(|c| [c.r(), c.g(), c.b()]).collect(),
        covered: buf.depth.iter().map(|&d| d > 0).collect(),
    }
}

/// Runs `cfg` on `desc`.
pub fn bench(desc: &SceneDesc, cfg: BenchConfig) -> Result<BenchResult, SceneError> {
    let scene = CoreScene::from_desc(desc)?;
    let near = scene.near_in_scene_units();
    let mut buf = CoreBuffers::new(&scene);
    let frames = cfg.frames.max(1);
    let mut times = Vec::with_capacity(frames);
    let mut last_ref = None;
    for _ in 0..frames {
        let t = Instant::now();
        if cfg.reference {
            last_ref = Some(std::hint::black_box(render_reference(
                desc,
                cfg.options,
                near,
            )));
        } else {
            render_frame(&scene, cfg.options, &mut buf, cfg.threads)?;
            std::hint::black_box(&buf.colors);
        }
        times.push(t.elapsed().as_secs_f64() * 1e3);
    }
    let (image, error) = if cfg.reference {
        let img = last_ref.unwrap_or_else(|| render_reference(desc, cfg.options, near));
        let e = compare(&img, &img);
        (img, e)
    } else {
        let img = core_to_image(&scene, &buf);
        let reference = render_reference(desc, cfg.options, near);
        let e = compare(&img, &reference);
        (img, e)
    };
    let object_pixels = image.covered.iter().filter(|&&c| c).count();
    let mut sorted = times.clone();
    sorted.sort_by(f64::total_cmp);
    let median = sorted[sorted.len() / 2];
    Ok(BenchResult {
        ms_median: median,
        ms_min: sorted[0],
        ms_max: sorted[sorted.len() - 1],
        frames,
        object_pixels,
        pixels_per_second: object_pixels as f64 / (median / 1e3),
        error,
    })
}
