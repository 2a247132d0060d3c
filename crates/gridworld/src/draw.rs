//! Drawing: the one colour type, font and raster canvas behind every picture of the workspace
//! (the map and run pictures of [`render`](crate::render), the replays of
//! [`animation`](crate::animation), the experiment charts).

use ab_glyph::{Font, FontRef, PxScale, ScaleFont};

use crate::error::{GridError, Result};

static FONT_BYTES: &[u8] = include_bytes!("../assets/DejaVuSans.ttf");

/// An RGB colour.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Rgb(pub u8, pub u8, pub u8);

impl Rgb {
    /// `#rrggbb`.
    pub fn hex(self) -> String {
        format!("#{:02x}{:02x}{:02x}", self.0, self.1, self.2)
    }
}

/// An 8-bit RGB picture, row-major, three bytes a pixel: what [`render_raster`](crate::render_raster) draws and
/// [`AnimatedPng`](crate::animation::AnimatedPng) takes as a frame.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Raster {
    /// Width, pixels.
    pub width: usize,
    /// Height, pixels.
    pub height: usize,
    /// `width * height * 3` bytes, red, green, blue.
    pub rgb: Vec<u8>,
}

/// An RGB raster with alpha blending: every picture (maps, runs, charts) is painted on one.
/// Colours accumulate as floating point and are rounded once, by [`Canvas::to_raster`].
pub struct Canvas {
    w: usize,
    h: usize,
    px: Vec<[f32; 3]>,
}

impl Canvas {
    /// Width, pixels.
    pub fn width(&self) -> usize {
        self.w
    }

    /// Height, pixels.
    pub fn height(&self) -> usize {
        self.h
    }

    /// A `w` x `h` canvas filled with `bg`.
    pub fn new(w: usize, h: usize, bg: Rgb) -> Self {
        Canvas {
            w,
            h,
            px: vec![[bg.0 as f32, bg.1 as f32, bg.2 as f32]; w * h],
        }
    }

    /// Set pixel (`x`, `y`) (inside the canvas) to `c`.
    pub fn set(&mut self, x: usize, y: usize, c: Rgb) {
        self.px[y * self.w + x] = [c.0 as f32, c.1 as f32, c.2 as f32];
    }

    /// Copy `other` onto this canvas with its top-left corner at (`x0`, `y0`), clipped.
    pub fn paste(&mut self, other: &Canvas, x0: usize, y0: usize) {
        for y in 0..other.h {
            for x in 0..other.w {
                let (ox, oy) = (x0 + x, y0 + y);
                if ox < self.w && oy < self.h {
                    self.px[oy * self.w + ox] = other.px[y * other.w + x];
                }
            }
        }
    }

    /// Blend colour `c` at opacity `a` (0 ..= 1) into pixel (`x`, `y`); outside: nothing.
    pub fn blend(&mut self, x: i64, y: i64, c: Rgb, a: f32) {
        if x < 0 || y < 0 || x as usize >= self.w || y as usize >= self.h || a <= 0.0 {
            return;
        }
        let a = a.min(1.0);
        let p = &mut self.px[y as usize * self.w + x as usize];
        p[0] += (c.0 as f32 - p[0]) * a;
        p[1] += (c.1 as f32 - p[1]) * a;
        p[2] += (c.2 as f32 - p[2]) * a;
    }

    /// Fill the pixels of [`x0`, `x1`) x [`y0`, `y1`) (rounded) at opacity `a`.
    pub fn rect(&mut self, x0: f64, y0: f64, x1: f64, y1: f64, c: Rgb, a: f32) {
        for y in y0.round() as i64..y1.round() as i64 {
            for x in x0.round() as i64..x1.round() as i64 {
                self.blend(x, y, c, a);
            }
        }
    }

    /// Anti-aliased shape given by a signed-distance-like coverage function over a pixel box.
    pub fn cover(&mut self, bx: (f64, f64, f64, f64), c: Rgb, a: f32, f: impl Fn(f64, f64) -> f64) {
        let x0 = (bx.0.floor() as i64).max(0);
        let y0 = (bx.1.floor() as i64).max(0);
        let x1 = (bx.2.ceil() as i64).min(self.w as i64 - 1);
        let y1 = (bx.3.ceil() as i64).min(self.h as i64 - 1);
        for y in y0..=y1 {
            for x in x0..=x1 {
                let cov = f(x as f64 + 0.5, y as f64 + 0.5).clamp(0.0, 1.0) as f32;
                if cov > 0.0 {
                    self.blend(x, y, c, a * cov);
                }
            }
        }
    }

    /// A filled disc of radius `r` pixels with a one-pixel soft edge.
    pub fn disc(&mut self, cx: f64, cy: f64, r: f64, c: Rgb, a: f32) {
        self.cover(
            (cx - r - 1.0, cy - r - 1.0, cx + r + 1.0, cy + r + 1.0),
            c,
            a,
            |x, y| r + 0.5 - (x - cx).hypot(y - cy),
        );
    }

    /// A circle of radius `r` drawn `width` pixels wide.
    pub fn ring(&mut self, cx: f64, cy: f64, r: f64, width: f64, c: Rgb, a: f32) {
        let hw = width / 2.0;
        self.cover(
            (
                cx - r - hw - 1.0,
                cy - r - hw - 1.0,
                cx + r + hw + 1.0,
                cy + r + hw + 1.0,
            ),
            c,
            a,
            |x, y| hw + 0.5 - ((x - cx).hypot(y - cy) - r).abs(),
        );
    }

    /// Polyline of `width` pixels, blended once per pixel (no darker joints).
    pub fn polyline(&mut self, pts: &[(f64, f64)], width: f64, c: Rgb, a: f32) {
        if pts.is_empty() {
            return;
        }
        let hw = width / 2.0;
        let pad = hw + 1.5;
        let (mut x0, mut y0, mut x1, mut y1) = (f64::MAX, f64::MAX, f64::MIN, f64::MIN);
        for &(x, y) in pts {
            x0 = x0.min(x);
            y0 = y0.min(y);
            x1 = x1.max(x);
            y1 = y1.max(y);
        }
        let bx0 = ((x0 - pad).floor() as i64).max(0);
        let by0 = ((y0 - pad).floor() as i64).max(0);
        let bx1 = ((x1 + pad).ceil() as i64).min(self.w as i64 - 1);
        let by1 = ((y1 + pad).ceil() as i64).min(self.h as i64 - 1);
        if bx1 < bx0 || by1 < by0 {
            return;
        }
        let bw = (bx1 - bx0 + 1) as usize;
        let mut cov = vec![0f32; bw * (by1 - by0 + 1) as usize];
        let segs: Vec<((f64, f64), (f64, f64))> = if pts.len() == 1 {
            vec![(pts[0], pts[0])]
        } else {
            pts.windows(2).map(|w| (w[0], w[1])).collect()
        };
        for (p, q) in segs {
            let sx0 = ((p.0.min(q.0) - pad).floor() as i64).max(bx0);
            let sy0 = ((p.1.min(q.1) - pad).floor() as i64).max(by0);
            let sx1 = ((p.0.max(q.0) + pad).ceil() as i64).min(bx1);
            let sy1 = ((p.1.max(q.1) + pad).ceil() as i64).min(by1);
            let (dx, dy) = (q.0 - p.0, q.1 - p.1);
            let len2 = dx * dx + dy * dy;
            for y in sy0..=sy1 {
                for x in sx0..=sx1 {
                    let (fx, fy) = (x as f64 + 0.5, y as f64 + 0.5);
                    let t = if len2 > 0.0 {
                        (((fx - p.0) * dx + (fy - p.1) * dy) / len2).clamp(0.0, 1.0)
                    } else {
                        0.0
                    };
                    let d = (fx - p.0 - t * dx).hypot(fy - p.1 - t * dy);
                    let v = (hw + 0.5 - d).clamp(0.0, 1.0) as f32;
                    let i = (y - by0) as usize * bw + (x - bx0) as usize;
                    if v > cov[i] {
                        cov[i] = v;
                    }
                }
            }
        }
        for (i, &v) in cov.iter().enumerate() {
            if v > 0.0 {
                self.blend(bx0 + (i % bw) as i64, by0 + (i / bw) as i64, c, a * v);
            }
        }
    }

    /// Text set in `font` at `size` pixels from `x`, its baseline at `baseline` (kerned).
    pub fn text(&mut self, font: &FontRef, x: f64, baseline: f64, size: f32, s: &str, c: Rgb) {
        let scale = PxScale::from(size);
        let sf = font.as_scaled(scale);
        let mut pen = x as f32;
        let mut prev = None;
        for ch in s.chars() {
            let id = font.glyph_id(ch);
            if let Some(p) = prev {
                pen += sf.kern(p, id);
            }
            let g = id.with_scale_and_position(scale, ab_glyph::point(pen, baseline as f32));
            pen += sf.h_advance(id);
            prev = Some(id);
            if let Some(og) = font.outline_glyph(g) {
                let b = og.px_bounds();
                og.draw(|gx, gy, v| {
                    self.blend(b.min.x as i64 + gx as i64, b.min.y as i64 + gy as i64, c, v);
                });
            }
        }
    }

    /// PNG bytes (RGB, 8 bit).
    pub fn to_png(&self) -> Result<Vec<u8>> {
        let mut out = Vec::new();
        {
            let mut enc = png::Encoder::new(&mut out, self.w as u32, self.h as u32);
            enc.set_color(png::ColorType::Rgb);
            enc.set_depth(png::BitDepth::Eight);
            let err = |e: png::EncodingError| GridError::ImageEncode {
                path: "<memory>".into(),
                reason: e.to_string(),
            };
            let mut wr = enc.write_header().map_err(err)?;
            wr.write_image_data(&self.to_raster().rgb).map_err(err)?;
        }
        Ok(out)
    }

    /// The pixels, rounded to 8 bit.
    pub fn to_raster(&self) -> Raster {
        Raster {
            width: self.w,
            height: self.h,
            rgb: self
                .px
                .iter()
                .flat_map(|p| p.map(|v| v.round().clamp(0.0, 255.0) as u8))
                .collect(),
        }
    }
}

/// The width (pixels) of `s` set at `size`.
pub fn text_width(font: &FontRef, size: f32, s: &str) -> f32 {
    let sf = font.as_scaled(PxScale::from(size));
    let mut w = 0.0;
    let mut prev = None;
    for ch in s.chars() {
        let id = font.glyph_id(ch);
        if let Some(p) = prev {
            w += sf.kern(p, id);
        }
        w += sf.h_advance(id);
        prev = Some(id);
    }
    w
}

/// The embedded DejaVu Sans font (`assets/`), the one font of every picture.
pub fn font() -> Result<FontRef<'static>> {
    FontRef::try_from_slice(FONT_BYTES).map_err(|e| GridError::ImageEncode {
        path: "<font>".into(),
        reason: e.to_string(),
    })
}
