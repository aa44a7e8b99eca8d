//! Band rendering: every band height gives exactly the full frame's pixels (colour and depth),
//! for both shaders and both colour formats, and bands drive an embedded-graphics `DrawTarget`.

use embedded_graphics_core::draw_target::DrawTarget;
use embedded_graphics_core::geometry::{OriginDimensions, Size};
use embedded_graphics_core::pixelcolor::{PixelColor, Rgb565, Rgb888};
use embedded_graphics_core::Pixel;
use fixshade_core::{draw_band, BakedRows, Depth, Frame, ProjectedVertex, VertexSlot};
use fixshade_tests::*;
use std::convert::Infallible;

fn bands_match<C: PixelColor + From<Rgb888> + std::fmt::Debug, D: Depth + Default>(
    scene: &fixshade::SceneDesc,
    black: C,
) {
    let core = fixshade::CoreScene::from_desc(scene).unwrap();
    let s = core.scene().unwrap();
    let (w, h) = (core.width, core.height);
    for shading in SHADERS {
        let mut scratch = vec![ProjectedVertex::default(); core.positions.len()];
        let frame = Frame::new(
            &s,
            opts(shading, fixshade_core::Components::ALL),
            w,
            h,
            &mut scratch,
        )
        .unwrap();
        let mut full = vec![black; w * h];
        let mut full_depth = vec![D::default(); w * h];
        frame.render(&mut full, &mut full_depth).unwrap();
        for k in [1usize, 2, 7, 11, 16, 100, h] {
            let mut band = vec![black; w * k];
            let mut depth = vec![D::default(); w * k];
            let mut y = 0;
            while y < h {
                let end = (y + k).min(h);
                let n = (end - y) * w;
                frame
                    .render_band(y..end, &mut band[..n], &mut depth[..n])
                    .unwrap();
                assert!(
                    band[..n] == full[y * w..end * w],
                    "{shading:?} band {k} rows {y}..{end}"
                );
                assert!(
                    depth[..n] == full_depth[y * w..end * w],
                    "{shading:?} band {k} depth rows {y}..{end}"
                );
                y = end;
            }
        }
    }
}

#[test]
fn every_band_height_gives_the_full_frame_builtin_scene() {
    let mut scene = fixshade::load::default_scene().unwrap();
    scene.image = [160, 120];
    bands_match::<_, u32>(&scene, Rgb888::new(0, 0, 0));
    bands_match::<_, u32>(&scene, Rgb565::new(0, 0, 0));
    bands_match::<_, u16>(&scene, Rgb565::new(0, 0, 0));
}

#[test]
fn every_band_height_gives_the_full_frame_course_scene() {
    let Some(mut scene) = course_scene() else {
        return;
    };
    scene.image = [240, 240];
    bands_match::<_, u32>(&scene, Rgb565::new(0, 0, 0));
    bands_match::<_, u16>(&scene, Rgb565::new(0, 0, 0));
}

/// A display that takes pixels through `fill_contiguous` (the default implementation calls
/// `draw_iter`), as a driver would.
struct Display {
    size: Size,
    pixels: Vec<Rgb565>,
    draws: usize,
}

impl OriginDimensions for Display {
    fn size(&self) -> Size {
        self.size
    }
}

impl DrawTarget for Display {
    type Color = Rgb565;
    type Error = Infallible;
    fn draw_iter<I: IntoIterator<Item = Pixel<Rgb565>>>(
        &mut self,
        pixels: I,
    ) -> Result<(), Infallible> {
        self.draws += 1;
        for Pixel(p, c) in pixels {
            if p.x >= 0
                && p.y >= 0
                && (p.x as u32) < self.size.width
                && (p.y as u32) < self.size.height
            {
                self.pixels[p.y as usize * self.size.width as usize + p.x as usize] = c;
            }
        }
        Ok(())
    }
}

#[test]
fn bands_drive_a_draw_target() {
    let mut scene = fixshade::load::default_scene().unwrap();
    scene.image = [96, 64];
    let core = fixshade::CoreScene::from_desc(&scene).unwrap();
    let s = core.scene().unwrap();
    let mut scratch = vec![ProjectedVertex::ZERO; core.positions.len()];
    let (frame, full, _) = cached_frame(&s, Default::default(), 96, 64, &mut scratch);
    let mut display = Display {
        size: Size::new(96, 64),
        pixels: vec![Rgb565::new(0, 0, 0); 96 * 64],
        draws: 0,
    };
    // Eight rows at a time: 96 * 8 colours and depths, as a small device would hold.
    let mut band = [Rgb565::new(0, 0, 0); 96 * 8];
    let mut band_depth = [0u32; 96 * 8];
    for y in (0..64).step_by(8) {
        frame
            .render_band(y..y + 8, &mut band, &mut band_depth)
            .unwrap();
        draw_band(&mut display, &band, 96, y).unwrap();
    }
    assert_eq!(display.draws, 8);
    assert!(display.pixels == full);
}

/// `draw_band` sends whole rows only, and clips a band whose rows lie past any target's
/// coordinates instead of drawing it elsewhere (a row number past `u32::MAX` once wrapped to a
/// row near the top).
#[test]
fn draw_band_sends_whole_rows_and_clips_far_rows() {
    let blank = Rgb565::new(0, 0, 0);
    let c = Rgb565::new(31, 0, 0);
    let mut display = Display {
        size: Size::new(8, 4),
        pixels: vec![blank; 32],
        draws: 0,
    };
    // Two whole rows and three colours more, from row 1: rows 1 and 2 drawn.
    draw_band(&mut display, &[c; 19], 8, 1).unwrap();
    let drawn: Vec<bool> = display.pixels.iter().map(|&p| p == c).collect();
    let expect: Vec<bool> = (0..32).map(|i| (8..24).contains(&i)).collect();
    assert_eq!(drawn, expect);
    display.pixels.fill(blank);
    // Rows from the last coordinates on, and 2^32 + 1 where a `usize` holds it.
    let past_u32 = usize::try_from((1u64 << 32) + 1).ok();
    let far = [i32::MAX as usize - 1, i32::MAX as usize, usize::MAX];
    for first_row in far.into_iter().chain(past_u32) {
        draw_band(&mut display, &[c; 16], 8, first_row).unwrap();
    }
    // A width past i32::MAX, and no width.
    draw_band(&mut display, &[c; 16], usize::MAX, 0).unwrap();
    draw_band(&mut display, &[c; 16], 0, 0).unwrap();
    assert!(display.pixels.iter().all(|&p| p == blank));
}

/// A cached frame of `s` and its whole image (colours, depth).
fn cached_frame<'a>(
    s: &'a fixshade_core::Scene<'a, u32>,
    o: fixshade_core::Options,
    w: usize,
    h: usize,
    scratch: &'a mut [ProjectedVertex],
) -> (Frame<'a, u32>, Vec<Rgb565>, Vec<u32>) {
    let frame = Frame::new(s, o, w, h, scratch).unwrap();
    let mut colors = vec![Rgb565::new(0, 0, 0); w * h];
    let mut depth = vec![0u32; w * h];
    frame.render(&mut colors, &mut depth).unwrap();
    (frame, colors, depth)
}

/// A cached frame's scratch keeps each vertex's shading attribute once a filled triangle has
/// found it (for the vertex's other triangles, and the frame's next render), and a new frame
/// starts without them: a fresh scratch and one last used for the other shading give the
/// streaming frame's pixels, and so does a frame's second render.
#[test]
fn a_reused_scratch_gives_a_fresh_scratchs_pixels() {
    let mut scene = fixshade::load::default_scene().unwrap();
    scene.image = [96, 72];
    let core = fixshade::CoreScene::from_desc(&scene).unwrap();
    let s = core.scene().unwrap();
    let (w, h) = (core.width, core.height);
    let mut used = vec![ProjectedVertex::ZERO; core.positions.len()];
    for shading in SHADERS.into_iter().chain(SHADERS.into_iter().rev()) {
        let o = opts(shading, fixshade_core::Components::ALL);
        let mut fresh = vec![ProjectedVertex::ZERO; core.positions.len()];
        let (_, want, want_depth) = cached_frame(&s, o, w, h, &mut fresh);
        // The streaming frame keeps each attribute its own way (in its vertex cache).
        let mut rows = vec![0u8; core.positions.len()];
        let streaming = Frame::new_streaming(&s, o, w, h, &mut rows).unwrap();
        let mut cache = vec![VertexSlot::EMPTY; 64];
        let (c, d) = render_in_bands::<u32>(&streaming, (w, h), h, &mut cache);
        assert!(c == want && d == want_depth, "{shading:?} streaming");
        let (frame, colors, depth) = cached_frame(&s, o, w, h, &mut used);
        assert!(colors == want && depth == want_depth, "{shading:?}");
        let mut again = vec![Rgb565::new(0, 0, 0); w * h];
        let mut again_depth = vec![0u32; w * h];
        frame.render(&mut again, &mut again_depth).unwrap();
        assert!(
            again == want && again_depth == want_depth,
            "{shading:?} again"
        );
    }
}

/// The whole image of `frame` (`w x h`) rendered in bands of `band` rows (the last one shorter)
/// through `cache`, stitched together: colours and depth.
fn render_in_bands<D: Depth + Default>(
    frame: &Frame<'_, u32>,
    (w, h): (usize, usize),
    band: usize,
    cache: &mut [VertexSlot],
) -> (Vec<Rgb565>, Vec<D>) {
    let mut c = vec![Rgb565::new(0, 0, 0); w * band];
    let mut d = vec![D::default(); w * band];
    let (mut colors, mut depth) = (Vec::with_capacity(w * h), Vec::with_capacity(w * h));
    for y in (0..h).step_by(band) {
        let end = (y + band).min(h);
        let n = (end - y) * w;
        frame
            .render_band_with_cache(y..end, &mut c[..n], &mut d[..n], cache)
            .unwrap();
        colors.extend_from_slice(&c[..n]);
        depth.extend_from_slice(&d[..n]);
    }
    (colors, depth)
}

/// Streaming frames (one byte per vertex, corners transformed again per band) give the cached
/// frame's pixels exactly, band by band, at the default and facet precisions, including images
/// taller than 254 rows (row groups), with or without a vertex cache of any size (one cache
/// shared by every band and frame, so a stale slot would show).
#[test]
fn streaming_frames_match_cached_frames() {
    let mut scenes = vec![fixshade::load::default_scene().unwrap()];
    if let Some(s) = course_scene() {
        scenes.push(s);
    }
    let mut cache = vec![VertexSlot::EMPTY; 64];
    for (k, mut scene) in scenes.into_iter().enumerate() {
        scene.image = if k == 0 { [120, 300] } else { [240, 240] };
        let core = fixshade::CoreScene::from_desc(&scene).unwrap();
        let s = core.scene().unwrap();
        let (w, h) = (core.width, core.height);
        // The facet precision's triangle directions too: streamed corners find them again.
        let configurations = SHADERS
            .map(|shading| (shading, fixshade_core::Precision::Default))
            .into_iter()
            .chain([(
                fixshade_core::Shading::Phong,
                fixshade_core::Precision::Facet,
            )]);
        for (shading, precision) in configurations {
            let o = fixshade_core::Options {
                precision,
                ..opts(shading, fixshade_core::Components::ALL)
            };
            let mut scratch = vec![ProjectedVertex::default(); core.positions.len()];
            let (cached, full, mut depth) = cached_frame(&s, o, w, h, &mut scratch);
            // A cached frame ignores a vertex cache.
            let mut again = vec![Rgb565::new(0, 0, 0); w * h];
            cached
                .render_band_with_cache(0..h, &mut again, &mut depth, &mut cache)
                .unwrap();
            assert!(
                again == full,
                "{shading:?} cached frame with a vertex cache"
            );
            let mut rows = vec![0u8; core.positions.len()];
            let streaming = Frame::new_streaming(&s, o, w, h, &mut rows).unwrap();
            // The middle row first and last: the next shading's frame draws it first again, with
            // this one's vertices left in the cache.
            let middle = |cache: &mut [VertexSlot]| {
                let (mut c, mut d) = (vec![Rgb565::new(0, 0, 0); w], vec![0u32; w]);
                streaming
                    .render_band_with_cache(h / 2..h / 2 + 1, &mut c, &mut d, cache)
                    .unwrap();
                assert!(
                    c == full[h / 2 * w..(h / 2 + 1) * w],
                    "{shading:?} middle row"
                );
            };
            middle(&mut cache);
            for (band, slots) in [(1usize, 0usize), (1, 32), (8, 0), (8, 1), (8, 5), (37, 64)] {
                let (c, d) = render_in_bands::<u32>(&streaming, (w, h), band, &mut cache[..slots]);
                assert!(
                    c == full && d == depth,
                    "{shading:?} band {band} cache {slots}"
                );
            }
            // 16-bit depth: streamed bands give the cached frame's 16-bit image.
            let mut full16 = vec![Rgb565::new(0, 0, 0); w * h];
            let mut depth16 = vec![0u16; w * h];
            cached.render(&mut full16, &mut depth16).unwrap();
            for (band, slots) in [(1usize, 16usize), (11, 64)] {
                let (c, d) = render_in_bands::<u16>(&streaming, (w, h), band, &mut cache[..slots]);
                assert!(
                    c == full16 && d == depth16,
                    "{shading:?} 16-bit depth, band {band} cache {slots}"
                );
            }
            middle(&mut cache);
        }
    }
}

/// A streaming frame with a vertex cache clips triangles that cross the near plane and the
/// image's sides like a cached frame: cached corners carry no camera coordinates, so the
/// clipper must get them transformed again (see `VertexSlot`).
#[test]
fn streaming_frames_clip_like_cached_frames() {
    // Looking along a floor that runs from behind the eye to far ahead, so that the bottom rows
    // are covered by triangles crossing the near plane; and a sphere.
    let mut scene = empty_scene([96, 64]);
    scene.eye = [0.0, 1.0, 0.0];
    scene.lookat = [0.0, 0.8, -1.0];
    scene.sensor = [1.0, 0.75];
    scene.focal = 0.6;
    // One quad: corners 0 and 1 behind the eye, 2 and 3 far ahead; its second triangle
    // shares corner 2 with the first.
    for p in [
        [-4.0, 0.0, 2.0],
        [4.0, 0.0, 2.0],
        [4.0, 0.0, -12.0],
        [-4.0, 0.0, -12.0],
    ] {
        scene.positions.push(p);
        scene.colors.push([0.3, 0.6, 0.9]);
    }
    scene.triangles.extend([[0, 1, 2], [0, 2, 3]]);
    add_sphere(&mut scene, [0.5, 0.8, -4.0], 0.6, [0.9, 0.5, 0.2]);
    let core = fixshade::CoreScene::from_desc(&scene).unwrap();
    let s = core.scene().unwrap();
    let (w, h) = (core.width, core.height);
    for shading in SHADERS {
        let o = opts(shading, fixshade_core::Components::ALL);
        let mut scratch = vec![ProjectedVertex::default(); core.positions.len()];
        let (_, full, _) = cached_frame(&s, o, w, h, &mut scratch);
        let last_row = &full[(h - 1) * w..];
        assert!(
            last_row.iter().all(|&c| c != full[0]),
            "{shading:?}: the floor does not cover the bottom row"
        );
        let mut rows = vec![0u8; core.positions.len()];
        let streaming = Frame::new_streaming(&s, o, w, h, &mut rows).unwrap();
        let mut cache = vec![VertexSlot::EMPTY; 64];
        for (band, slots) in [(1usize, 64usize), (7, 8), (7, 64), (64, 1)] {
            let (c, _) = render_in_bands::<u32>(&streaming, (w, h), band, &mut cache[..slots]);
            assert!(c == full, "{shading:?} band {band} cache {slots}");
        }
        // With 16-bit depth, whose range here starts at the near plane (the eye is inside the
        // mesh's box): clipped polygons' corners lie at or beyond it, so bands stay exact. (Its
        // levels crowd near the eye, so this image differs from the 32-bit one at 103 of 6 144
        // pixels, as `Depth` says.)
        let mut scratch16 = vec![ProjectedVertex::default(); core.positions.len()];
        let cached = Frame::new(&s, o, w, h, &mut scratch16).unwrap();
        let (mut full16, mut depth16) = (vec![Rgb565::new(0, 0, 0); w * h], vec![0u16; w * h]);
        cached.render(&mut full16, &mut depth16).unwrap();
        assert!(
            full16[(h - 1) * w..].iter().all(|&c| c != full16[0]),
            "{shading:?}: 16-bit depth, the floor does not cover the bottom row"
        );
        for (band, slots) in [(1usize, 64usize), (7, 8)] {
            let (c, d) = render_in_bands::<u16>(&streaming, (w, h), band, &mut cache[..slots]);
            assert!(
                c == full16 && d == depth16,
                "{shading:?} 16-bit depth, band {band} cache {slots}"
            );
        }
    }
}

/// Baked row bytes (`Frame::row_groups`, checked by `BakedRows::new`, then any number of
/// `Frame::new_streaming_baked`) give the streaming frame's pixels at every band height and
/// with either shading from one check, with the walk skipping triangles on their top bytes;
/// bytes of another image size, or one byte changed, are refused with the vertex or triangle
/// named, and a wrong count of row or top bytes is a buffer size error.
#[test]
fn baked_rows_match_and_stale_rows_are_refused() {
    let mut scenes = vec![fixshade::load::default_scene().unwrap()];
    scenes[0].image = [120, 300]; // row groups of two rows
    if let Some(mut course) = course_scene() {
        course.image = [240, 240];
        scenes.push(course);
    }
    for scene in &scenes {
        let core = fixshade::CoreScene::from_desc(scene).unwrap();
        let s = core.scene().unwrap();
        let (w, h) = (core.width, core.height);
        let o = opts(
            fixshade_core::Shading::Gouraud,
            fixshade_core::Components::ALL,
        );
        let (nv, nt) = (core.positions.len(), core.triangles.len());
        let (mut rows, mut tops) = (vec![0u8; nv], vec![0u8; nt]);
        Frame::row_groups(&s, w, h, &mut rows, &mut tops).unwrap();
        let mut computed = vec![0u8; nv];
        let streaming = Frame::new_streaming(&s, o, w, h, &mut computed).unwrap();
        let checked = BakedRows::new(&s, w, h, &rows, &tops).unwrap();
        assert!(std::ptr::eq(checked.scene(), &s));
        let baked = Frame::new_streaming_baked(&checked, o).unwrap();
        // No vertex cache: `render_band`.
        let image =
            |f: &Frame<'_, u32>, band: usize| render_in_bands::<u32>(f, (w, h), band, &mut []).0;
        for band in [1, 3, 7, 8, 64] {
            assert!(
                image(&baked, band) == image(&streaming, band),
                "{w}x{h}: baked rows, other pixels in bands of {band}"
            );
        }
        // Another frame from the same check, with the other shading.
        let phong = opts(
            fixshade_core::Shading::Phong,
            fixshade_core::Components::ALL,
        );
        let mut computed = vec![0u8; nv];
        let streaming = Frame::new_streaming(&s, phong, w, h, &mut computed).unwrap();
        let baked = Frame::new_streaming_baked(&checked, phong).unwrap();
        assert!(
            image(&baked, 7) == image(&streaming, 7),
            "{w}x{h}: baked rows, other Phong pixels"
        );

        // Another image height moves the rows of the scene's vertices.
        let (mut taller, mut taller_tops) = (vec![0u8; nv], vec![0u8; nt]);
        Frame::row_groups(&s, w, h + 40, &mut taller, &mut taller_tops).unwrap();
        let first = taller.iter().zip(&rows).position(|(a, b)| a != b).unwrap();
        assert_eq!(
            BakedRows::new(&s, w, h, &taller, &tops).unwrap_err(),
            fixshade_core::Error::StaleRows { vertex: first }
        );
        let mut changed = rows.clone();
        let k = changed.len() / 2;
        changed[k] ^= 1;
        let err = BakedRows::new(&s, w, h, &changed, &tops).unwrap_err();
        assert_eq!(err, fixshade_core::Error::StaleRows { vertex: k });
        assert!(err.to_string().contains(&format!("vertex {k}")), "{err}");
        let mut changed = tops.clone();
        let t = changed.len() / 3;
        changed[t] = changed[t].wrapping_add(1);
        let err = BakedRows::new(&s, w, h, &rows, &changed).unwrap_err();
        assert_eq!(err, fixshade_core::Error::StaleTops { triangle: t });
        assert!(err.to_string().contains(&format!("triangle {t}")), "{err}");
        // One byte too few is a buffer size error, as for every other buffer.
        assert!(matches!(
            BakedRows::new(&s, w, h, &rows[1..], &tops),
            Err(fixshade_core::Error::BufferSize { .. })
        ));
        assert_eq!(
            BakedRows::new(&s, w, h, &rows, &tops[1..]).unwrap_err(),
            fixshade_core::Error::BufferSize {
                buffer: fixshade_core::BufferKind::TriangleTops,
                expected: nt,
                actual: nt - 1
            }
        );
    }
}

/// `bench --threads N` renders horizontal bands of one frame on N threads: the same pixels as
/// one thread.
#[test]
fn threaded_frames_are_bit_identical() {
    let mut scene = fixshade::load::default_scene().unwrap();
    scene.image = [200, 150];
    let core = fixshade::CoreScene::from_desc(&scene).unwrap();
    for (shading, bits) in SHADERS.into_iter().flat_map(|s| {
        [
            (s, fixshade::DepthBits::Bits32),
            (s, fixshade::DepthBits::Bits16),
        ]
    }) {
        let o = opts(shading, fixshade_core::Components::ALL);
        let mut one = fixshade::CoreBuffers::with_depth(&core, bits);
        fixshade::bench::render_frame(&core, o, &mut one, 1).unwrap();
        for threads in [2, 3, 7, 150, 1000] {
            let mut many = fixshade::CoreBuffers::with_depth(&core, bits);
            fixshade::bench::render_frame(&core, o, &mut many, threads).unwrap();
            assert!(
                many.colors == one.colors && many.depth == one.depth,
                "{bits:?}: {threads} threads"
            );
        }
    }
    // Buffers sized for another image are refused on threads as on one, naming the buffer.
    let mut shorter = scene.clone();
    shorter.image = [200, 149];
    let other = fixshade::CoreScene::from_desc(&shorter).unwrap();
    let o = opts(
        fixshade_core::Shading::Phong,
        fixshade_core::Components::ALL,
    );
    for threads in [1, 2, 7] {
        let mut wrong = fixshade::CoreBuffers::new(&other);
        let e = fixshade::bench::render_frame(&core, o, &mut wrong, threads).unwrap_err();
        assert!(
            e.0.contains("29800 entries, 30000 needed"),
            "{threads}: {}",
            e.0
        );
    }
}
