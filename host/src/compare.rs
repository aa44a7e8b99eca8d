//! Error figures between the core's image and the reference's.

use crate::reference::RefImage;
use serde::Serialize;

/// How far one image is from another.
#[derive(Clone, Copy, Debug, Serialize, PartialEq)]
pub struct ErrorStats {
    /// Mean absolute error, 8-bit levels, over all channels of the pixels either image draws.
    pub mean: f64,
    /// 99th percentile of the same absolute errors.
    pub p99: u8,
    /// Largest absolute error.
    pub max: u8,
    /// PSNR over the whole image, dB (infinite when equal).
    pub psnr: f64,
    /// Pixels off by more than 16 in any channel.
    pub off16: usize,
    /// Pixels either image draws.
    pub object_pixels: usize,
}

impl ErrorStats {
    /// Whether the figures meet the project's tolerances: mean <= 0.5, p99 <= 2, at most 0.1%
    /// of object pixels off by more than 16.
    pub fn within_tolerance(&self) -> bool {
        self.mean <= 0.5
            && self.p99 <= 2
            && (self.off16 as f64) <= 0.001 * self.object_pixels as f64
    }
}

/// Compares `a` with `b` (same size).
pub fn compare(a: &RefImage, b: &RefImage) -> ErrorStats {
    assert_eq!(
        (a.width, a.height),
        (b.width, b.height),
        "images of different sizes"
    );
    let mut hist = [0usize; 256];
    let mut n = 0usize;
    let mut sum = 0u64;
    let mut sq = 0u64;
    let mut off16 = 0;
    let mut object = 0;
    for i in 0..a.rgb.len() {
        let d = [0, 1, 2].map(|k| (a.rgb[i][k] as i32 - b.rgb[i][k] as i32).unsigned_abs());
        for &e in &d {
            sq += (e * e) as u64;
        }
        if a.covered[i] || b.covered[i] {
            object += 1;
            for &e in &d {
                hist[e as usize] += 1;
                sum += e as u64;
                n += 1;
            }
            if d.iter().any(|&e| e > 16) {
                off16 += 1;
            }
        }
    }
    let percentile = |q: f64| -> u8 {
        if n == 0 {
            return 0;
        }
        let want = (q * n as f64).ceil() as usize;
        let mut acc = 0;
        for (v, &c) in hist.iter().enumerate() {
            acc += c;
            if acc >= want {
                return v as u8;
            }
        }
        255
    };
    let mse = sq as f64 / (a.rgb.len() * 3).max(1) as f64;
    ErrorStats {
        mean: if n == 0 { 0.0 } else { sum as f64 / n as f64 },
        p99: percentile(0.99),
        max: hist.iter().rposition(|&c| c > 0).unwrap_or(0) as u8,
        psnr: if mse == 0.0 {
            f64::INFINITY
        } else {
            10.0 * (255.0f64 * 255.0 / mse).log10()
        },
        off16,
        object_pixels: object,
    }
}

/// An error heat map: black where equal, through red and yellow to white at 16 levels or more.
pub fn heat_map(a: &RefImage, b: &RefImage) -> image::RgbImage {
    let mut img = image::RgbImage::new(a.width as u32, a.height as u32);
    for (i, p) in img.pixels_mut().enumerate() {
        let e = (0..3)
            .map(|k| (a.rgb[i][k] as i32 - b.rgb[i][k] as i32).unsigned_abs())
            .max()
            .unwrap_or(0)
            .min(16) as f32
            / 16.0;
        let base = if a.covered[i] || b.covered[i] {
            24.0
        } else {
            0.0
        };
        *p = image::Rgb([
            (base + (255.0 - base) * (3.0 * e).min(1.0)) as u8,
            (255.0 * (3.0 * e - 1.0).clamp(0.0, 1.0)) as u8,
            (255.0 * (3.0 * e - 2.0).clamp(0.0, 1.0)) as u8,
        ]);
    }
    img
}
