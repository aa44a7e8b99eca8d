//! Frame timing with its error: the `bench` command's engine.
//!
//! A run loads and converts the scene once, allocates every buffer once, then renders `frames`
//! frames (each a full frame of work: the vertex stage, clipping, filling and shading), timing
//! each. The error figures come from one more render compared with the reference, outside the
//! timed loop, so `--frames 3` minus `--frames 1` counts exactly two frames of work.

use crate::compare::{compare, ErrorStats};
use crate::convert::{CoreBuffers, CoreScene, DepthBits, DepthBuffer};
use crate::near_plane;
use crate::plain::PlainRenderer;
use crate::reference::{render_reference, RefImage};
use crate::scene::{SceneDesc, SceneError};
use fixshade_core::{Depth, Frame, Options, Rgb888, RgbColor};
use serde::Serialize;
use std::ops::Range;
use std::time::Instant;

/// The renderer a bench run times.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Renderer {
    /// The fixed-point core.
    Core,
    /// The f32 reference (`crate::reference`), the judge of every error figure.
    Reference,
    /// The straightforward f32 z-buffer renderer (`crate::plain`), a speed baseline.
    Plain,
}

impl Renderer {
    /// How a run's line names it.
    pub fn name(self) -> &'static str {
        match self {
            Renderer::Core => "fixed-point core",
            Renderer::Reference => "f32 reference",
            Renderer::Plain => "plain f32 renderer",
        }
    }
}

/// What one bench run measures.
#[derive(Clone, Copy, Debug)]
pub struct BenchConfig {
    /// Shading, components, culling.
    pub options: Options,
    /// What is timed.
    pub renderer: Renderer,
    /// Frames to render (at least 1).
    pub frames: usize,
    /// Threads (horizontal bands of one frame); 1 renders on the calling thread. A frame has
    /// at most one band a row, so a frame of H rows uses at most H threads.
    pub threads: usize,
    /// The core's depth buffer entries.
    pub depth_bits: DepthBits,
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
    /// Threads each frame was drawn on: the asked number, at most one a row (1 for the f32
    /// renderers).
    pub threads: usize,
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
    let threads = band_count(h, threads);
    match &mut buf.depth {
        DepthBuffer::Bits32(d) => render_bands(&frame, &mut buf.colors, d, w, threads),
        DepthBuffer::Bits16(d) => render_bands(&frame, &mut buf.colors, d, w, threads),
    }
}

/// The bands `threads` threads draw a frame of `height` rows in: as many as asked, at most one
/// a row, and at least one.
pub fn band_count(height: usize, threads: usize) -> usize {
    threads.clamp(1, height.max(1))
}

/// The rows of band `k` of `bands` (`bands` in `1..=height`): `height` rows split as evenly as
/// possible, the first `height % bands` bands one row taller than the rest.
fn band_rows(height: usize, bands: usize, k: usize) -> Range<usize> {
    let (rows, taller) = (height / bands, height % bands);
    let y0 = k * rows + k.min(taller);
    y0..y0 + rows + usize::from(k < taller)
}

/// `frame` into `colors` and `depth` (rows of `w` pixels) in `bands` bands, one a thread
/// (`bands` in `1..=frame.height()`).
fn render_bands<D: Depth + Send>(
    frame: &Frame<'_, u32>,
    mut colors: &mut [Rgb888],
    mut depth: &mut [D],
    w: usize,
    bands: usize,
) -> Result<(), SceneError> {
    // Buffers not of the frame's size go to the core whole, which names the one that is wrong.
    let n = frame.height() * w;
    if bands == 1 || colors.len() != n || depth.len() != n {
        return frame
            .render(colors, depth)
            .map_err(|e| SceneError(format!("render: {e}")));
    }
    std::thread::scope(|sc| {
        let jobs: Vec<_> = (0..bands)
            .map(|k| {
                let rows = band_rows(frame.height(), bands, k);
                let (c, rest) = std::mem::take(&mut colors).split_at_mut(rows.len() * w);
                colors = rest;
                let (d, rest) = std::mem::take(&mut depth).split_at_mut(rows.len() * w);
                depth = rest;
                sc.spawn(move || frame.render_band(rows, c, d))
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
        covered: buf.depth.covered(),
    }
}

/// One renderer set up to draw frames of one scene: converted and with its buffers allocated
/// once, as a product would be. (One or two exist in a run: their sizes do not matter.)
#[allow(clippy::large_enum_variant)]
enum Runner<'a> {
    Core {
        scene: CoreScene,
        buf: CoreBuffers,
        threads: usize,
    },
    Reference {
        desc: &'a SceneDesc,
        near: f64,
        last: Option<RefImage>,
    },
    Plain(PlainRenderer),
}

impl<'a> Runner<'a> {
    /// `renderer` on `desc`, clipped at `near` (scene units: the core's near plane).
    fn new(
        desc: &'a SceneDesc,
        cfg: &BenchConfig,
        renderer: Renderer,
        near: f64,
    ) -> Result<Self, SceneError> {
        Ok(match renderer {
            Renderer::Core => {
                let scene = CoreScene::from_desc(desc)?;
                Runner::Core {
                    buf: CoreBuffers::with_depth(&scene, cfg.depth_bits),
                    scene,
                    threads: cfg.threads,
                }
            }
            Renderer::Reference => Runner::Reference {
                desc,
                near,
                last: None,
            },
            Renderer::Plain => Runner::Plain(PlainRenderer::new(desc, near)),
        })
    }

    /// One frame of work, timed (milliseconds).
    fn frame(&mut self, options: Options) -> Result<f64, SceneError> {
        let t = Instant::now();
        match self {
            Runner::Core {
                scene,
                buf,
                threads,
            } => {
                render_frame(scene, options, buf, *threads)?;
                std::hint::black_box(&buf.colors);
            }
            Runner::Reference { desc, near, last } => {
                *last = Some(std::hint::black_box(render_reference(desc, options, *near)));
            }
            Runner::Plain(p) => {
                p.render(options);
                std::hint::black_box(p.image());
            }
        }
        Ok(t.elapsed().as_secs_f64() * 1e3)
    }

    /// The last frame drawn, if it is the reference's.
    fn reference(&self) -> Option<&RefImage> {
        match self {
            Runner::Reference { last, .. } => last.as_ref(),
            _ => None,
        }
    }

    /// The figures of `times` and the last frame, against `reference`.
    fn result(&self, times: &[f64], reference: &RefImage) -> BenchResult {
        let image = match self {
            Runner::Core { scene, buf, .. } => core_to_image(scene, buf),
            Runner::Reference { .. } => reference.clone(),
            Runner::Plain(p) => p.image().clone(),
        };
        let error = compare(&image, reference);
        let object_pixels = image.covered.iter().filter(|&&c| c).count();
        let median = median(times);
        let threads = match self {
            Runner::Core { scene, threads, .. } => band_count(scene.height, *threads),
            _ => 1,
        };
        BenchResult {
            ms_median: median,
            ms_min: times.iter().copied().fold(f64::INFINITY, f64::min),
            ms_max: times.iter().copied().fold(0.0, f64::max),
            frames: times.len(),
            threads,
            object_pixels,
            pixels_per_second: object_pixels as f64 / (median / 1e3),
            error,
        }
    }
}

/// The middle value of `v` (the upper one of an even count); `v` is not empty.
fn median(v: &[f64]) -> f64 {
    let mut sorted = v.to_vec();
    sorted.sort_by(f64::total_cmp);
    sorted[sorted.len() / 2]
}

/// The reference image of the last frames: `runners`' own when one is the reference, else one
/// more render, outside the timed frames.
fn reference_of(desc: &SceneDesc, options: Options, near: f64, runners: &[&Runner]) -> RefImage {
    match runners.iter().find_map(|r| r.reference()) {
        Some(img) => img.clone(),
        None => render_reference(desc, options, near),
    }
}

/// Runs `cfg` on `desc`.
pub fn bench(desc: &SceneDesc, cfg: BenchConfig) -> Result<BenchResult, SceneError> {
    let near = near_plane(desc)?;
    let mut runner = Runner::new(desc, &cfg, cfg.renderer, near)?;
    let times = (0..cfg.frames.max(1))
        .map(|_| runner.frame(cfg.options))
        .collect::<Result<Vec<_>, _>>()?;
    let reference = reference_of(desc, cfg.options, near, &[&runner]);
    Ok(runner.result(&times, &reference))
}

/// Two renderers timed in one run, frame by frame in turn.
#[derive(Clone, Debug, Serialize)]
pub struct PairResult {
    /// The first renderer's figures (`cfg.renderer`).
    pub first: BenchResult,
    /// The second's.
    pub second: BenchResult,
    /// The median of the frames' time ratios, first to second (each frame of the first over
    /// the second's frame that follows it).
    pub ratio_median: f64,
    /// The smallest of those ratios.
    pub ratio_min: f64,
    /// The largest.
    pub ratio_max: f64,
}

/// Times `cfg.renderer` and `second` on `desc` in one run, a frame of each in turn, so that
/// both see the machine in the same state (this machine changes speed from second to second):
/// the ratio of each pair of frames, with each renderer's own figures.
pub fn bench_pair(
    desc: &SceneDesc,
    cfg: BenchConfig,
    second: Renderer,
) -> Result<PairResult, SceneError> {
    let near = near_plane(desc)?;
    let mut a = Runner::new(desc, &cfg, cfg.renderer, near)?;
    let mut b = Runner::new(desc, &cfg, second, near)?;
    let (mut ta, mut tb) = (Vec::new(), Vec::new());
    for _ in 0..cfg.frames.max(1) {
        ta.push(a.frame(cfg.options)?);
        tb.push(b.frame(cfg.options)?);
    }
    let reference = reference_of(desc, cfg.options, near, &[&a, &b]);
    let ratios: Vec<f64> = ta.iter().zip(&tb).map(|(x, y)| x / y).collect();
    Ok(PairResult {
        first: a.result(&ta, &reference),
        second: b.result(&tb, &reference),
        ratio_median: median(&ratios),
        ratio_min: ratios.iter().copied().fold(f64::INFINITY, f64::min),
        ratio_max: ratios.iter().copied().fold(0.0, f64::max),
    })
}

/// The named precision configurations, fastest last.
pub const PRECISIONS: [(&str, fixshade_core::Precision); 4] = [
    ("default", fixshade_core::Precision::Default),
    ("fast", fixshade_core::Precision::Fast),
    ("affine", fixshade_core::Precision::Affine),
    ("facet", fixshade_core::Precision::Facet),
];

/// The named configuration `name` (its table name and value), or an error listing the names.
pub fn precision_named(name: &str) -> Result<(&'static str, fixshade_core::Precision), SceneError> {
    PRECISIONS
        .iter()
        .find(|(p, _)| *p == name)
        .copied()
        .ok_or_else(|| {
            let names: Vec<&str> = PRECISIONS.iter().map(|(p, _)| *p).collect();
            SceneError(format!(
                "--precision {name}: unknown ({})",
                names.join(", ")
            ))
        })
}

/// One point of a sweep.
#[derive(Clone, Debug, Serialize)]
pub struct SweepPoint {
    /// Precision name.
    pub precision: String,
    /// Shader name.
    pub shader: String,
    /// The run's figures.
    pub result: BenchResult,
    /// Whether no other point is both faster and more accurate (by mean and p99).
    pub pareto: bool,
}

/// Marks the Pareto front of each shader: a point is dominated when another point of the same
/// shader is at least as fast and at least as accurate (mean and p99), and strictly better in
/// one.
pub fn mark_pareto(points: &mut [SweepPoint]) {
    let keys: Vec<_> = points
        .iter()
        .map(|p| {
            let r = &p.result;
            (
                p.shader.clone(),
                [r.ms_median, r.error.mean, r.error.p99 as f64],
            )
        })
        .collect();
    for (i, p) in points.iter_mut().enumerate() {
        let (shader, a) = &keys[i];
        p.pareto = !keys.iter().enumerate().any(|(j, (s, b))| {
            let no_worse = (0..3).all(|k| b[k] <= a[k]);
            let better = (0..3).any(|k| b[k] < a[k]);
            j != i && s == shader && no_worse && better
        });
    }
}

/// Milliseconds per frame against error (mean and p99), Pareto points ringed, as SVG.
pub fn plot(points: &[SweepPoint], path: &std::path::Path) -> Result<(), SceneError> {
    crate::output::check_extension(path, "svg", "plots")?;
    // Drawn into memory, then written as any output file is (`output::write_file`).
    let mut svg = String::new();
    draw_plot(points, &mut svg)
        .map_err(|e| SceneError(format!("{}: cannot plot: {e}", path.display())))?;
    crate::output::write_file(path, svg.as_bytes())
}

/// [`plot`]'s drawing, into `svg`.
fn draw_plot(points: &[SweepPoint], svg: &mut String) -> Result<(), String> {
    use plotters::prelude::*;
    let fail = |e: &dyn std::fmt::Display| e.to_string();
    let root = SVGBackend::with_string(svg, (900, 520)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| fail(&e))?;
    let max_ms = points
        .iter()
        .map(|p| p.result.ms_median)
        .fold(0.0, f64::max)
        * 1.15
        + 0.1;
    let max_err = points
        .iter()
        .map(|p| p.result.error.mean.max(p.result.error.p99 as f64))
        .fold(0.0, f64::max)
        * 1.15
        + 0.1;
    let mut chart = ChartBuilder::on(&root)
        .caption(
            "fixshade: milliseconds per frame against error",
            ("sans-serif", 22),
        )
        .margin(16)
        .x_label_area_size(40)
        .y_label_area_size(56)
        .build_cartesian_2d(0.0..max_ms, 0.0..max_err)
        .map_err(|e| fail(&e))?;
    chart
        .configure_mesh()
        .x_desc("ms per frame (median)")
        .y_desc("error, 8-bit levels")
        .draw()
        .map_err(|e| fail(&e))?;
    for (label, colour, f) in [
        (
            "mean error",
            BLUE,
            (|p: &SweepPoint| p.result.error.mean) as fn(&SweepPoint) -> f64,
        ),
        ("p99 error", RED, |p: &SweepPoint| p.result.error.p99 as f64),
    ] {
        chart
            .draw_series(
                points
                    .iter()
                    .map(|p| Circle::new((p.result.ms_median, f(p)), 5, colour.filled())),
            )
            .map_err(|e| fail(&e))?
            .label(label)
            .legend(move |(x, y)| Circle::new((x, y), 5, colour.filled()));
        chart
            .draw_series(
                points
                    .iter()
                    .filter(|p| p.pareto)
                    .map(|p| Circle::new((p.result.ms_median, f(p)), 10, colour.stroke_width(2))),
            )
            .map_err(|e| fail(&e))?;
        chart
            .draw_series(points.iter().map(|p| {
                Text::new(
                    format!("{} {}", p.shader, p.precision),
                    (p.result.ms_median, f(p)),
                    ("sans-serif", 13),
                )
            }))
            .map_err(|e| fail(&e))?;
    }
    chart
        .configure_series_labels()
        .background_style(WHITE)
        .border_style(BLACK)
        .draw()
        .map_err(|e| fail(&e))?;
    root.present().map_err(|e| fail(&e))?;
    Ok(())
}

/// A smooth sphere of about `triangles` triangles, framed like an OBJ given alone.
pub fn sphere_scene(triangles: usize) -> SceneDesc {
    let nlon = ((triangles as f64 / 2.0).sqrt() * 1.4).round().max(4.0) as usize;
    let nlat = (triangles / (2 * nlon)).max(2);
    let mut m = crate::load::obj::ObjMesh::default();
    for i in 0..=nlat {
        let th = std::f64::consts::PI * i as f64 / nlat as f64;
        for j in 0..nlon {
            let ph = std::f64::consts::TAU * j as f64 / nlon as f64;
            m.positions
                .push([th.sin() * ph.cos(), th.cos(), th.sin() * ph.sin()]);
            m.colors
                .push([0.5 + 0.4 * ph.cos(), 0.6, 0.5 + 0.4 * th.cos()]);
        }
    }
    let at = |i: usize, j: usize| (i * nlon + j % nlon) as u32;
    for i in 0..nlat {
        for j in 0..nlon {
            m.triangles.push([at(i, j), at(i + 1, j), at(i + 1, j + 1)]);
            m.triangles.push([at(i, j), at(i + 1, j + 1), at(i, j + 1)]);
        }
    }
    crate::load::framed_scene(m)
}

/// What `growth` grows.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Growth {
    /// The triangle count: generated spheres of about 1e3 to 1e6 triangles at 512 x 512.
    Triangles,
    /// The image: the scene at 128 x 128 to 2048 x 2048.
    Size,
}

/// One row of a cost-growth table.
#[derive(Clone, Debug, Serialize)]
pub struct GrowthRow {
    /// What grew: the triangles drawn, or the image's pixels.
    pub count: usize,
    /// The image's width and height.
    pub image: [usize; 2],
    /// The run's figures, its error among them.
    pub result: BenchResult,
}

/// Frame time, with its error, as the triangle count or the image grows: one `cfg` run a row.
/// `desc` is the scene that grows with [`Growth::Size`] (a sphere stands in for it with
/// [`Growth::Triangles`]).
pub fn growth(
    desc: &SceneDesc,
    cfg: BenchConfig,
    what: Growth,
) -> Result<Vec<GrowthRow>, SceneError> {
    // Each row's scene is made when it is timed: the largest sphere alone holds 36 MB (500 940
    // vertices of f64 positions and colours, 999 900 triangles of u32 indices).
    let sizes: &[usize] = match what {
        Growth::Triangles => &[1_000, 10_000, 100_000, 1_000_000],
        Growth::Size => &[128, 256, 512, 1024, 2048],
    };
    sizes
        .iter()
        .map(|&n| {
            let (count, d) = match what {
                Growth::Triangles => {
                    let d = sphere_scene(n);
                    (d.triangles.len(), d)
                }
                Growth::Size => {
                    let mut d = desc.clone();
                    d.image = [n, n];
                    (n * n, d)
                }
            };
            Ok(GrowthRow {
                count,
                image: d.image,
                result: bench(&d, cfg)?,
            })
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every height split into every number of bands it allows: that many bands, none empty,
    /// in order, covering every row once, their heights at most one row apart.
    #[test]
    fn bands_split_the_rows_evenly() {
        for height in 1..=64 {
            for bands in 1..=height {
                let all: Vec<Range<usize>> =
                    (0..bands).map(|k| band_rows(height, bands, k)).collect();
                assert_eq!(all[0].start, 0);
                assert_eq!(all[bands - 1].end, height);
                assert!(all.windows(2).all(|p| p[0].end == p[1].start));
                let (least, most) = all.iter().fold((usize::MAX, 0), |(a, b), r| {
                    (a.min(r.len()), b.max(r.len()))
                });
                assert!(
                    least >= 1 && most - least <= 1,
                    "{height} rows, {bands} bands"
                );
            }
        }
        assert_eq!(band_count(512, 300), 300);
        assert_eq!(band_count(16, 40), 16);
        assert_eq!(band_count(16, 0), 1);
    }
}
