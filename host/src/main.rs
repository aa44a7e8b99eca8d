//! The `fixshade` command-line tool. Every failure prints one line on stderr naming the file and
//! the problem, and exits with code 2.

use clap::{Parser, Subcommand, ValueEnum};
use fixshade::bench::Renderer;
use fixshade::compare::{compare, heat_map, ErrorStats};
use fixshade::load::{default_scene, load_scene, scene_name};
use fixshade::output::{check_output, save_png, sheet, to_image, write_file};
use fixshade::{core_image_with_depth, reference_image, DepthBits, SceneDesc, SceneError};
use fixshade_core::{Components, Culling, Options, Precision, Shading};
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(Parser)]
#[command(
    name = "fixshade",
    version,
    about = "Fixed-point Phong/Gouraud renderer"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Clone, Copy, ValueEnum, PartialEq, Eq)]
enum ShaderArg {
    Phong,
    Gouraud,
}

impl ShaderArg {
    /// Its name in a report's line, and the core's shading.
    fn named(self) -> (&'static str, Shading) {
        match self {
            ShaderArg::Phong => ("phong", Shading::Phong),
            ShaderArg::Gouraud => ("gouraud", Shading::Gouraud),
        }
    }
}

/// What `bench --growth` grows.
#[derive(Clone, Copy, ValueEnum, PartialEq, Eq)]
enum GrowthArg {
    /// The triangle count (generated spheres).
    Triangles,
    /// The image size.
    Size,
}

/// The renderer `bench --against` times the core with.
#[derive(Clone, Copy, ValueEnum, PartialEq, Eq)]
enum AgainstArg {
    /// The plain f32 renderer.
    Plain,
    /// The f32 reference.
    Reference,
}

#[derive(clap::Args)]
struct RenderOpts {
    /// Scene file (.npz, .obj or .toml); the built-in scene when omitted.
    scene: Option<PathBuf>,
    /// Shading.
    #[arg(long, value_enum, default_value = "phong")]
    shader: ShaderArg,
    /// Light components: all, or a comma-separated list of ambient, diffuse, specular.
    #[arg(long, default_value = "all")]
    light: String,
    /// Skip back faces.
    #[arg(long)]
    cull: bool,
    /// Bits of a depth buffer entry: 32 (float-like keys) or 16 (linear over the scene's
    /// depth range, half the RAM).
    #[arg(long, value_parser = depth_bits, default_value = "32")]
    depth_bits: DepthBits,
    /// The core's precision configuration (default, fast, affine, facet).
    #[arg(long, default_value = "default")]
    precision: String,
    #[command(flatten)]
    size: ImageSize,
}

/// The image size, overriding the scene's.
#[derive(clap::Args)]
struct ImageSize {
    /// Image width (default: the scene's).
    #[arg(long)]
    width: Option<usize>,
    /// Image height (default: the scene's).
    #[arg(long)]
    height: Option<usize>,
}

fn depth_bits(s: &str) -> Result<DepthBits, String> {
    match s {
        "32" => Ok(DepthBits::Bits32),
        "16" => Ok(DepthBits::Bits16),
        _ => Err(format!("'{s}': a depth buffer entry is 16 or 32 bits")),
    }
}

#[derive(Subcommand)]
enum Command {
    /// Render a scene to PNG (or the report's eight figures with --figures).
    Render {
        #[command(flatten)]
        opts: RenderOpts,
        /// Output PNG.
        #[arg(short, long, default_value = "fixshade.png")]
        output: PathBuf,
        /// Render with the f32 reference instead of the fixed-point core (the core's
        /// --precision and --depth-bits do not apply to it).
        #[arg(long, conflicts_with_all = ["precision", "depth_bits"])]
        reference: bool,
        /// Write {gouraud,phong}-{ambient,diffuse,specular,all}.png and sheet.png into DIR
        /// (every shader and component: no -o, --shader or --light).
        #[arg(long, value_name = "DIR", conflicts_with_all = ["output", "shader", "light"])]
        figures: Option<PathBuf>,
    },
    /// Time frames (median, spread, pixels per second) with their error against the reference.
    Bench {
        /// Scene file (.npz, .obj or .toml); the built-in scene when omitted.
        scene: Option<PathBuf>,
        /// Shading.
        #[arg(long, value_enum, default_value = "phong")]
        shader: ShaderArg,
        /// Light components.
        #[arg(long, default_value = "all")]
        light: String,
        /// Frames to time (one frame of work each).
        #[arg(long, default_value_t = 20)]
        frames: usize,
        /// Time the f32 reference renderer instead of the core (the core's --precision and
        /// --depth-bits do not apply to it).
        #[arg(long, conflicts_with_all = ["precision", "depth_bits"])]
        reference: bool,
        /// Time the plain f32 renderer (a straightforward z-buffer renderer, the speed
        /// baseline) instead of the core (nor to it).
        #[arg(long, conflicts_with_all = ["reference", "precision", "depth_bits"])]
        plain: bool,
        /// Time the core and this renderer (plain or reference) in one run, a frame of each in
        /// turn, and print the ratio of their times.
        #[arg(long, value_enum, conflicts_with_all = ["reference", "plain", "plot", "growth"])]
        against: Option<AgainstArg>,
        /// Render each frame in this many horizontal bands on as many threads (at most one a row).
        #[arg(long, default_value_t = 1)]
        threads: usize,
        /// Skip back faces.
        #[arg(long)]
        cull: bool,
        /// Also write the figures as JSON to this file.
        #[arg(long, value_name = "FILE")]
        json: Option<PathBuf>,
        /// Precision configuration (default, fast, affine, facet), or `all` to sweep them and both
        /// shaders.
        #[arg(long, default_value = "default")]
        precision: String,
        /// With a sweep: draw ms per frame against error (SVG) with the Pareto front ringed.
        #[arg(long, value_name = "FILE.svg")]
        plot: Option<PathBuf>,
        /// Report how frame time grows, with its error: `triangles` (generated spheres of 1e3
        /// to 1e6 triangles at 512x512, in place of a scene) or `size` (the scene at 128x128 to
        /// 2048x2048).
        #[arg(long, value_enum, conflicts_with_all = ["plot", "width", "height"])]
        growth: Option<GrowthArg>,
        #[command(flatten)]
        size: ImageSize,
        /// Bits of the core's depth buffer entries: 32 or 16.
        #[arg(long, value_parser = depth_bits, default_value = "32")]
        depth_bits: DepthBits,
    },
    /// Write a scene as a no_std Rust module of core-typed static data, for firmware.
    Bake {
        /// Scene file (.npz, .obj or .toml); the built-in scene when omitted.
        scene: Option<PathBuf>,
        /// Output .rs file.
        #[arg(short, long)]
        output: PathBuf,
        #[command(flatten)]
        size: ImageSize,
        /// Precision configuration (default, fast, affine, facet), written as the module's
        /// `PRECISION`.
        #[arg(long, default_value = "default")]
        precision: String,
        /// Rows per band the firmware draws: vertices are numbered by first use band by band,
        /// for its vertex cache (any band height still renders the same image).
        #[arg(long, default_value_t = 11)]
        band: usize,
    },
    /// What a scene needs: counts, bounds, fixed-point scaling, flash and RAM.
    Info {
        /// Scene file (.npz, .obj or .toml); the built-in scene when omitted.
        scene: Option<PathBuf>,
        #[command(flatten)]
        size: ImageSize,
        /// Rows per band for the band figures.
        #[arg(long, default_value_t = 11)]
        band: usize,
    },
    /// Compare the core's image with the f32 reference's, per shader and light component.
    Compare {
        /// Scene file (.npz, .obj or .toml); the built-in scene when omitted.
        scene: Option<PathBuf>,
        /// Only this shading (default: both).
        #[arg(long, value_enum)]
        shader: Option<ShaderArg>,
        /// Only these components (default: ambient, diffuse, specular and all, one row each).
        #[arg(long)]
        light: Option<String>,
        /// Skip back faces.
        #[arg(long)]
        cull: bool,
        /// Print one JSON object.
        #[arg(long)]
        json: bool,
        /// Write an error heat map PNG of the last configuration compared (Phong, all
        /// components, when every one is).
        #[arg(long, value_name = "OUT.png")]
        diff: Option<PathBuf>,
        /// Bits of the core's depth buffer entries: 32 or 16.
        #[arg(long, value_parser = depth_bits, default_value = "32")]
        depth_bits: DepthBits,
        /// The core's precision configuration (default, fast, affine, facet).
        #[arg(long, default_value = "default")]
        precision: String,
        #[command(flatten)]
        size: ImageSize,
    },
}

fn main() -> ExitCode {
    // A last line of defence: should a bug panic anyway, say so in one line and exit with 2
    // like any other failure, instead of a backtrace.
    std::panic::set_hook(Box::new(|info| {
        let msg = info
            .payload()
            .downcast_ref::<&str>()
            .map(|s| s.to_string())
            .or_else(|| info.payload().downcast_ref::<String>().cloned())
            .unwrap_or_default();
        eprintln!("fixshade: internal error (a bug; please report it): {msg}");
        std::process::exit(2);
    }));
    let cli = Cli::parse();
    let name = cli.command.scene().map(|p| p.display().to_string());
    match run(cli).map_err(|e| match &name {
        // Every message names the file: loader messages already start with it.
        Some(n) if !e.0.starts_with(n.as_str()) => SceneError(format!("{n}: {}", e.0)),
        _ => e,
    }) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            // One line, whatever the message holds.
            let line = e
                .to_string()
                .split_whitespace()
                .collect::<Vec<_>>()
                .join(" ");
            eprintln!("fixshade: {line}");
            ExitCode::from(2)
        }
    }
}

impl Command {
    /// The scene file the command reads, if any.
    fn scene(&self) -> Option<&PathBuf> {
        match self {
            Command::Render { opts, .. } => opts.scene.as_ref(),
            Command::Bake { scene, .. }
            | Command::Info { scene, .. }
            | Command::Bench { scene, .. }
            | Command::Compare { scene, .. } => scene.as_ref(),
        }
    }
}

fn load(path: Option<&PathBuf>) -> Result<SceneDesc, SceneError> {
    match path {
        Some(p) => load_scene(p),
        None => default_scene(),
    }
}

fn parse_components(s: &str) -> Result<Components, SceneError> {
    let mut c = Components::NONE;
    for part in s.split(',') {
        c = c | match part.trim() {
            "all" => Components::ALL,
            "ambient" => Components::AMBIENT,
            "diffuse" => Components::DIFFUSE,
            "specular" => Components::SPECULAR,
            other => {
                return Err(SceneError(format!(
                    "--light: unknown component '{other}' (all, ambient, diffuse, specular)"
                )))
            }
        };
    }
    Ok(c)
}

fn options(
    shader: ShaderArg,
    light: &str,
    cull: bool,
    precision: Precision,
) -> Result<Options, SceneError> {
    Ok(Options {
        shading: shader.named().1,
        components: parse_components(light)?,
        culling: if cull {
            Culling::BackFaces
        } else {
            Culling::None
        },
        precision,
    })
}

/// The report's figures: shader x component.
const FIGURES: [(&str, Shading); 2] = [("gouraud", Shading::Gouraud), ("phong", Shading::Phong)];
const COMPONENTS: [(&str, Components); 4] = [
    ("ambient", Components::AMBIENT),
    ("diffuse", Components::DIFFUSE),
    ("specular", Components::SPECULAR),
    ("all", Components::ALL),
];

fn run(cli: Cli) -> Result<(), SceneError> {
    match cli.command {
        Command::Render {
            opts,
            output,
            reference,
            figures,
        } => {
            let (_, precision) = fixshade::bench::precision_named(&opts.precision)?;
            let base = options(opts.shader, &opts.light, opts.cull, precision)?;
            if figures.is_none() {
                check_output(&output, Some(("png", "images")))?;
            }
            let mut desc = load(opts.scene.as_ref())?;
            resize(&mut desc, &opts.size)?;
            if !reference {
                warn_if_grid_coarse(&desc, opts.scene.as_ref());
            }
            let draw = |o: Options| {
                if reference {
                    reference_image(&desc, o)
                } else {
                    core_image_with_depth(&desc, o, opts.depth_bits)
                }
            };
            if let Some(dir) = figures {
                std::fs::create_dir_all(&dir)
                    .map_err(|e| SceneError(format!("{}: cannot create: {e}", dir.display())))?;
                let mut all = Vec::new();
                for (sname, shading) in FIGURES {
                    for (cname, components) in COMPONENTS {
                        let img = to_image(&draw(Options {
                            shading,
                            components,
                            ..base
                        })?);
                        save_png(&img, &dir.join(format!("{sname}-{cname}.png")))?;
                        all.push(img);
                    }
                }
                save_png(&sheet(&all, 4), &dir.join("sheet.png"))?;
                println!("wrote 9 images to {}", dir.display());
            } else {
                save_png(&to_image(&draw(base)?), &output)?;
                println!(
                    "rendered {} ({}) to {}",
                    scene_name(opts.scene.as_ref()),
                    if reference {
                        "f32 reference"
                    } else {
                        "fixed-point core"
                    },
                    output.display()
                );
            }
            Ok(())
        }
        Command::Bake {
            scene,
            output,
            size,
            precision,
            band,
        } => {
            let (_, pv) = fixshade::bench::precision_named(&precision)?;
            check_band(band)?;
            check_output(&output, None)?;
            let mut desc = load(scene.as_ref())?;
            resize(&mut desc, &size)?;
            warn_if_grid_coarse(&desc, scene.as_ref());
            let text = fixshade::bake::bake(&desc, &scene_name(scene.as_ref()), pv, band)?;
            write_file(&output, text.as_bytes())?;
            println!(
                "baked {} to {}",
                scene_name(scene.as_ref()),
                output.display()
            );
            Ok(())
        }
        Command::Info { scene, size, band } => {
            check_band(band)?;
            let mut desc = load(scene.as_ref())?;
            resize(&mut desc, &size)?;
            print!("{}", fixshade::bake::info(&desc, band)?);
            Ok(())
        }
        Command::Bench {
            scene,
            shader,
            light,
            frames,
            reference,
            plain,
            against,
            threads,
            cull,
            json,
            precision,
            plot,
            growth,
            size,
            depth_bits,
        } => {
            if frames == 0 || threads == 0 {
                return Err(SceneError(
                    "--frames and --threads must be at least 1".into(),
                ));
            }
            let renderer = match (reference, plain) {
                (true, _) => Renderer::Reference,
                (_, true) => Renderer::Plain,
                _ => Renderer::Core,
            };
            if renderer != Renderer::Core && threads > 1 {
                return Err(SceneError(format!(
                    "--threads {threads}: only the core renders in bands on threads"
                )));
            }
            if against.is_some() && threads > 1 {
                return Err(SceneError(format!(
                    "--threads {threads} with --against: the two renderers are compared on one thread each"
                )));
            }
            if let Some(path) = &plot {
                check_output(path, Some(("svg", "plots")))?;
            }
            if let Some(path) = &json {
                check_output(path, None)?;
            }
            if growth.is_some() && precision == "all" {
                return Err(SceneError(
                    "--growth times one configuration: name one --precision".into(),
                ));
            }
            if growth == Some(GrowthArg::Triangles) && scene.is_some() {
                return Err(SceneError(
                    "--growth triangles draws generated spheres: it takes no scene".into(),
                ));
            }
            let mut desc = load(scene.as_ref())?;
            resize(&mut desc, &size)?;
            warn_if_grid_coarse(&desc, scene.as_ref());
            if let Some(what) = growth {
                let (pname, pv) = fixshade::bench::precision_named(&precision)?;
                let cfg = fixshade::bench::BenchConfig {
                    options: options(shader, &light, cull, pv)?,
                    renderer,
                    frames,
                    threads,
                    depth_bits,
                };
                let (what, unit) = match what {
                    GrowthArg::Triangles => (fixshade::bench::Growth::Triangles, "triangle"),
                    GrowthArg::Size => (fixshade::bench::Growth::Size, "pixel"),
                };
                let rows = fixshade::bench::growth(&desc, cfg, what)?;
                println!(
                    "{} {} {light}{} ({}{}), the median of {} a row:",
                    if what == fixshade::bench::Growth::Size {
                        scene_name(scene.as_ref())
                    } else {
                        "generated spheres".into()
                    },
                    shader.named().0,
                    precision_words(renderer, pname),
                    renderer.name(),
                    depth_words(depth_bits),
                    counted(frames, "frame"),
                );
                println!("| {unit}s | image | threads | ms/frame | ns per {unit} | error mean | p99 | max |");
                println!("|---|---|---|---|---|---|---|---|");
                for row in &rows {
                    let (r, [w, h]) = (&row.result, row.image);
                    println!(
                        "| {} | {w}x{h} | {} | {:.3} | {:.1} | {:.4} | {} | {} |",
                        row.count,
                        r.threads,
                        r.ms_median,
                        r.ms_median * 1e6 / row.count as f64,
                        r.error.mean,
                        r.error.p99,
                        r.error.max
                    );
                }
                if let Some(path) = json {
                    let text = serde_json::to_string_pretty(&rows)
                        .map_err(|e| SceneError(e.to_string()))?;
                    write_file(&path, text.as_bytes())?;
                }
                return Ok(());
            }
            // Each configuration sets its own precision (and, in a sweep, shading).
            let base = options(shader, &light, cull, Precision::Default)?;
            let name = scene_name(scene.as_ref());
            if let Some(other) = against {
                let second = match other {
                    AgainstArg::Plain => Renderer::Plain,
                    AgainstArg::Reference => Renderer::Reference,
                };
                if precision == "all" {
                    return Err(SceneError(
                        "--against times one configuration: name one --precision".into(),
                    ));
                }
                let (pname, pv) = fixshade::bench::precision_named(&precision)?;
                let cfg = fixshade::bench::BenchConfig {
                    options: Options {
                        precision: pv,
                        ..base
                    },
                    renderer: Renderer::Core,
                    frames,
                    threads,
                    depth_bits,
                };
                let r = fixshade::bench::bench_pair(&desc, cfg, second)?;
                let line = |who: Renderer, b: &fixshade::bench::BenchResult| {
                    format!(
                        "{:.3} ms/frame median (min {:.3}, max {:.3}), error mean {:.4} p99 {} max {} ({})",
                        b.ms_median, b.ms_min, b.ms_max, b.error.mean, b.error.p99, b.error.max,
                        who.name()
                    )
                };
                println!(
                    "{name} {} {light} precision {pname}{}, {} of each in turn:\n  {}\n  {}\n  time ratio {:.3} median (min {:.3}, max {:.3}): the core against the {}",
                    shader.named().0,
                    depth_words(depth_bits),
                    counted(frames, "frame"),
                    line(Renderer::Core, &r.first),
                    line(second, &r.second),
                    r.ratio_median, r.ratio_min, r.ratio_max,
                    second.name()
                );
                if let Some(path) = json {
                    let text =
                        serde_json::to_string_pretty(&r).map_err(|e| SceneError(e.to_string()))?;
                    write_file(&path, text.as_bytes())?;
                }
                return Ok(());
            }
            let configs: Vec<(&str, Precision, &str, Shading)> = if precision == "all" {
                fixshade::bench::PRECISIONS
                    .iter()
                    .flat_map(|&(p, pv)| FIGURES.iter().map(move |&(s, sv)| (p, pv, s, sv)))
                    .collect()
            } else {
                let (p, pv) = fixshade::bench::precision_named(&precision)?;
                let (s, sv) = shader.named();
                vec![(p, pv, s, sv)]
            };
            let bar = (configs.len() > 1).then(|| {
                let b = indicatif::ProgressBar::new(configs.len() as u64);
                b.set_style(
                    indicatif::ProgressStyle::with_template("{bar:30} {pos}/{len} {msg}")
                        .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
                );
                b
            });
            let mut points = Vec::new();
            for (pname, pv, sname, sv) in configs {
                if let Some(b) = &bar {
                    b.set_message(format!("{sname} {pname}"));
                }
                let r = fixshade::bench::bench(
                    &desc,
                    fixshade::bench::BenchConfig {
                        options: Options {
                            shading: sv,
                            precision: pv,
                            ..base
                        },
                        renderer,
                        frames,
                        threads,
                        depth_bits,
                    },
                )?;
                if let Some(b) = &bar {
                    b.inc(1);
                }
                points.push(fixshade::bench::SweepPoint {
                    precision: pname.into(),
                    shader: sname.into(),
                    result: r,
                    pareto: false,
                });
            }
            if let Some(b) = bar {
                b.finish_and_clear();
            }
            fixshade::bench::mark_pareto(&mut points);
            let who = renderer.name();
            for p in &points {
                let r = &p.result;
                println!(
                    "{name} {} {light}{} ({who}, {}{}): {:.3} ms/frame median (min {:.3}, max {:.3}, {}), {:.1} M object pixels/s; error mean {:.4} p99 {} max {} off>16 {} of {} pixels{}",
                    p.shader,
                    precision_words(renderer, &p.precision),
                    counted(r.threads, "thread"),
                    depth_words(depth_bits),
                    r.ms_median, r.ms_min, r.ms_max,
                    counted(frames, "frame"),
                    r.pixels_per_second / 1e6,
                    r.error.mean, r.error.p99, r.error.max, r.error.off16, r.error.object_pixels,
                    if points.len() > 1 && p.pareto { "  [Pareto]" } else { "" }
                );
            }
            if let Some(path) = json {
                let text =
                    serde_json::to_string_pretty(&points).map_err(|e| SceneError(e.to_string()))?;
                write_file(&path, text.as_bytes())?;
            }
            if let Some(path) = plot {
                fixshade::bench::plot(&points, &path)?;
            }
            Ok(())
        }
        Command::Compare {
            scene,
            shader,
            light,
            cull,
            json,
            diff,
            depth_bits,
            precision,
            size,
        } => {
            let (_, precision) = fixshade::bench::precision_named(&precision)?;
            if let Some(path) = &diff {
                check_output(path, Some(("png", "images")))?;
            }
            let mut desc = load(scene.as_ref())?;
            resize(&mut desc, &size)?;
            warn_if_grid_coarse(&desc, scene.as_ref());
            let shadings: Vec<(&str, Shading)> = match shader {
                Some(s) => vec![s.named()],
                None => FIGURES.to_vec(),
            };
            let components: Vec<(String, Components)> = match &light {
                Some(l) => vec![(l.clone(), parse_components(l)?)],
                None => COMPONENTS
                    .iter()
                    .map(|(n, c)| (n.to_string(), *c))
                    .collect(),
            };
            let name = scene_name(scene.as_ref());
            let (mut rows, mut last) = (Vec::new(), None);
            for &(sname, shading) in &shadings {
                for (cname, comps) in &components {
                    let o = Options {
                        shading,
                        components: *comps,
                        culling: if cull {
                            Culling::BackFaces
                        } else {
                            Culling::None
                        },
                        precision,
                    };
                    let core = core_image_with_depth(&desc, o, depth_bits)?;
                    let reference = reference_image(&desc, o)?;
                    let stats = compare(&core, &reference);
                    if !json {
                        println!(
                            "{name} {sname:<7} {cname:<8} mean {:.4}  p99 {}  max {:>3}  PSNR {:>5.1} dB  off>16 {:>4}  object pixels {}  {}",
                            stats.mean,
                            stats.p99,
                            stats.max,
                            stats.psnr,
                            stats.off16,
                            stats.object_pixels,
                            if stats.within_tolerance() { "within tolerance" } else { "OUT OF TOLERANCE" }
                        );
                    }
                    rows.push(stats_json(sname, cname, &stats));
                    last = Some((core, reference));
                }
            }
            if let (Some(path), Some((core, reference))) = (&diff, &last) {
                save_png(&heat_map(core, reference), path)?;
            }
            if json {
                println!("{}", serde_json::json!({ "scene": name, "results": rows }));
            }
            Ok(())
        }
    }
}

/// A band height of `bake` and `info`: at least one row (one taller than the image is the
/// whole image).
fn check_band(band: usize) -> Result<(), SceneError> {
    if band == 0 {
        return Err(SceneError("--band 0: a band has at least one row".into()));
    }
    Ok(())
}

/// Warns on stderr where the core's grid may visibly move the vertices in view (see
/// `convert::grid_error`): the image is still drawn, and `compare` measures how far off.
fn warn_if_grid_coarse(desc: &SceneDesc, scene: Option<&PathBuf>) {
    if let Some(g) = fixshade::convert::grid_error(desc).filter(|g| g.is_visible()) {
        eprintln!(
            "fixshade: warning: {}: {} of {} vertices in view may move by more than half a pixel \
             (up to {:.1}) on the core's grid, whose step of {:e} units the scene's extent sets; \
             `fixshade compare` measures the error",
            scene_name(scene),
            g.moved,
            g.in_view,
            g.max_pixels,
            g.step
        );
    }
}

/// `n` of `noun`, as a line says it: "1 frame", "20 frames".
fn counted(n: usize, noun: &str) -> String {
    format!("{n} {noun}{}", if n == 1 { "" } else { "s" })
}

/// How a bench line names the precision: only the core has precision configurations.
fn precision_words(renderer: Renderer, name: &str) -> String {
    if renderer == Renderer::Core {
        format!(" precision {name}")
    } else {
        String::new()
    }
}

/// How a bench line names the core's depth buffer when it is not the 32-bit default (the f32
/// renderers refuse `--depth-bits`).
fn depth_words(bits: DepthBits) -> &'static str {
    match bits {
        DepthBits::Bits16 => ", 16-bit depth",
        DepthBits::Bits32 => "",
    }
}

/// Overrides the image size, checked like a scene's own.
fn resize(desc: &mut SceneDesc, size: &ImageSize) -> Result<(), SceneError> {
    if let Some(w) = size.width {
        desc.image[0] = w;
    }
    if let Some(h) = size.height {
        desc.image[1] = h;
    }
    desc.validate()
}

fn stats_json(shader: &str, light: &str, s: &ErrorStats) -> serde_json::Value {
    serde_json::json!({
        "shader": shader,
        "light": light,
        "mean": s.mean,
        "p99": s.p99,
        "max": s.max,
        "psnr": if s.psnr.is_finite() { serde_json::json!(s.psnr) } else { serde_json::json!(null) },
        "off16": s.off16,
        "object_pixels": s.object_pixels,
        "within_tolerance": s.within_tolerance(),
    })
}
