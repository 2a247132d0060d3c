//! Animated replays: an animated PNG (APNG) written one frame at a time.
//!
//! A replay of a run has one frame a decision, drawn by [`render_raster`](crate::render_raster).
//! Consecutive frames of a run differ only around the robot, the planned samples and the title,
//! so every frame after the first is stored as the smallest rectangle that changed (an APNG
//! sub-frame blended over the previous one): a 150-decision replay of a 10 m map takes a few
//! hundred kilobytes instead of tens of megabytes. Any APNG viewer (every current web browser)
//! plays the file; viewers without APNG support show the first frame.
//!
//! ```
//! use appraise_gridworld::{AnimatedPng, Raster};
//!
//! let blank = Raster { width: 4, height: 3, rgb: vec![255; 4 * 3 * 3] };
//! let mut dot = blank.clone();
//! dot.rgb[(1 * 4 + 2) * 3] = 0; // one pixel less red
//! let mut bytes = Vec::new();
//! let mut apng = AnimatedPng::new(&mut bytes, 4, 3, 2, 100)?;
//! apng.push(&blank)?;
//! apng.push(&dot)?;
//! apng.finish()?;
//! assert_eq!(&bytes[1..4], b"PNG");
//! # Ok::<(), appraise_gridworld::GridError>(())
//! ```

use crate::error::{GridError, Result, io_err};
use crate::render::Raster;
use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

/// An animated PNG being written: [`push`](Self::push) one frame after the other, then
/// [`finish`](Self::finish). The number of frames is fixed when it is created (the APNG `acTL`
/// chunk comes before the first frame).
pub struct AnimatedPng<W: Write> {
    writer: png::Writer<W>,
    previous: Option<Raster>,
    width: usize,
    height: usize,
    frames: u32,
    written: u32,
    path: PathBuf,
}

impl AnimatedPng<BufWriter<File>> {
    /// Creates `path` for `frames` frames of `width` x `height` pixels shown `frame_ms`
    /// milliseconds each, playing once.
    pub fn create(
        path: impl AsRef<Path>,
        width: usize,
        height: usize,
        frames: u32,
        frame_ms: u16,
    ) -> Result<Self> {
        let path = path.as_ref();
        let file = File::create(path).map_err(|e| io_err(path, e))?;
        let mut a = Self::new(BufWriter::new(file), width, height, frames, frame_ms)?;
        a.path = path.to_path_buf();
        Ok(a)
    }
}

impl<W: Write> AnimatedPng<W> {
    /// An animation written to `out` (see [`create`](AnimatedPng::create)).
    pub fn new(out: W, width: usize, height: usize, frames: u32, frame_ms: u16) -> Result<Self> {
        let path = PathBuf::from("<memory>");
        let bad = |reason: String| GridError::ImageEncode {
            path: path.clone(),
            reason,
        };
        if width == 0 || height == 0 || width > u32::MAX as usize || height > u32::MAX as usize {
            return Err(bad(format!("frame size {width} x {height} px")));
        }
        if frames == 0 {
            return Err(bad("an animation needs at least one frame".into()));
        }
        let mut enc = png::Encoder::new(out, width as u32, height as u32);
        enc.set_color(png::ColorType::Rgb);
        enc.set_depth(png::BitDepth::Eight);
        enc.set_animated(frames, 1)
            .map_err(|e| bad(e.to_string()))?;
        enc.set_frame_delay(frame_ms, 1000)
            .map_err(|e| bad(e.to_string()))?;
        enc.set_blend_op(png::BlendOp::Source)
            .map_err(|e| bad(e.to_string()))?;
        enc.set_dispose_op(png::DisposeOp::None)
            .map_err(|e| bad(e.to_string()))?;
        let writer = enc.write_header().map_err(|e| bad(e.to_string()))?;
        Ok(AnimatedPng {
            writer,
            previous: None,
            width,
            height,
            frames,
            written: 0,
            path,
        })
    }

    fn error(&self, reason: impl Into<String>) -> GridError {
        GridError::ImageEncode {
            path: self.path.clone(),
            reason: reason.into(),
        }
    }

    /// Appends a frame (the same size as the animation).
    pub fn push(&mut self, frame: &Raster) -> Result<()> {
        if frame.width != self.width
            || frame.height != self.height
            || frame.rgb.len() != self.width * self.height * 3
        {
            return Err(self.error(format!(
                "frame {} is {} x {} px, the animation {} x {} px",
                self.written, frame.width, frame.height, self.width, self.height
            )));
        }
        if self.written == self.frames {
            return Err(self.error(format!("more than the {} frames announced", self.frames)));
        }
        let result = match &self.previous {
            None => self.writer.write_image_data(&frame.rgb),
            Some(prev) => {
                let (x0, y0, x1, y1) = changed(prev, frame).unwrap_or((0, 0, 1, 1));
                let mut data = Vec::with_capacity((x1 - x0) * (y1 - y0) * 3);
                for y in y0..y1 {
                    let row = y * self.width * 3;
                    data.extend_from_slice(&frame.rgb[row + x0 * 3..row + x1 * 3]);
                }
                self.writer
                    .set_frame_position(0, 0)
                    .and_then(|_| {
                        self.writer
                            .set_frame_dimension((x1 - x0) as u32, (y1 - y0) as u32)
                    })
                    .and_then(|_| self.writer.set_frame_position(x0 as u32, y0 as u32))
                    .and_then(|_| self.writer.write_image_data(&data))
            }
        };
        result.map_err(|e| self.error(e.to_string()))?;
        self.written += 1;
        self.previous = Some(frame.clone());
        Ok(())
    }

    /// Ends the file; an error when fewer frames were pushed than announced.
    pub fn finish(self) -> Result<()> {
        if self.written != self.frames {
            return Err(self.error(format!(
                "{} frames announced, {} written",
                self.frames, self.written
            )));
        }
        let path = self.path.clone();
        self.writer.finish().map_err(|e| GridError::ImageEncode {
            path,
            reason: e.to_string(),
        })
    }
}

/// The bounding box `(x0, y0, x1, y1)` (end exclusive) of the pixels that differ, if any.
fn changed(a: &Raster, b: &Raster) -> Option<(usize, usize, usize, usize)> {
    let w = a.width;
    let (mut x0, mut y0, mut x1, mut y1) = (usize::MAX, usize::MAX, 0, 0);
    for y in 0..a.height {
        let row = y * w * 3;
        let (ra, rb) = (&a.rgb[row..row + w * 3], &b.rgb[row..row + w * 3]);
        if ra == rb {
            continue;
        }
        let first = (0..w).find(|&x| ra[x * 3..x * 3 + 3] != rb[x * 3..x * 3 + 3]);
        let last = (0..w)
            .rev()
            .find(|&x| ra[x * 3..x * 3 + 3] != rb[x * 3..x * 3 + 3]);
        if let (Some(f), Some(l)) = (first, last) {
            x0 = x0.min(f);
            x1 = x1.max(l + 1);
            y0 = y0.min(y);
            y1 = y + 1;
        }
    }
    (x1 > 0).then_some((x0, y0, x1, y1))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn raster(w: usize, h: usize, f: impl Fn(usize, usize) -> [u8; 3]) -> Raster {
        let mut rgb = Vec::with_capacity(w * h * 3);
        for y in 0..h {
            for x in 0..w {
                rgb.extend_from_slice(&f(x, y));
            }
        }
        Raster {
            width: w,
            height: h,
            rgb,
        }
    }

    /// Decodes every frame of an APNG, composing sub-frames, as a viewer would.
    fn decode(bytes: &[u8]) -> Vec<Raster> {
        let mut dec = png::Decoder::new(std::io::Cursor::new(bytes))
            .read_info()
            .expect("png header");
        let info = dec.info().clone();
        let (w, h) = (info.width as usize, info.height as usize);
        let n = info.animation_control.expect("animated").num_frames;
        let mut canvas = vec![0u8; w * h * 3];
        let mut out = Vec::new();
        let mut buf = vec![0u8; dec.output_buffer_size().expect("size")];
        for _ in 0..n {
            let f = dec.next_frame(&mut buf).expect("frame");
            let fc = dec.info().frame_control.expect("fcTL");
            let (fx, fy) = (fc.x_offset as usize, fc.y_offset as usize);
            let fw = f.width as usize;
            for y in 0..f.height as usize {
                let src = &buf[y * f.line_size..y * f.line_size + fw * 3];
                let dst = ((fy + y) * w + fx) * 3;
                canvas[dst..dst + fw * 3].copy_from_slice(src);
            }
            out.push(Raster {
                width: w,
                height: h,
                rgb: canvas.clone(),
            });
        }
        out
    }

    #[test]
    fn frames_decode_to_what_was_pushed() {
        let frames: Vec<Raster> = (0..5)
            .map(|k| {
                raster(40, 30, |x, y| {
                    if (x as i64 - 5 * k as i64).abs() < 3 && y > 10 && y < 20 {
                        [200, 10, 10]
                    } else {
                        [255, 255, 255]
                    }
                })
            })
            .chain(std::iter::once(raster(40, 30, |_, _| [255, 255, 255])))
            .chain(std::iter::once(raster(40, 30, |_, _| [255, 255, 255])))
            .collect();
        let mut bytes = Vec::new();
        let mut a = AnimatedPng::new(&mut bytes, 40, 30, frames.len() as u32, 50).unwrap();
        for f in &frames {
            a.push(f).unwrap();
        }
        a.finish().unwrap();
        assert_eq!(decode(&bytes), frames);
    }

    #[test]
    fn sub_frames_keep_the_file_small() {
        let base = raster(300, 200, |x, y| [(x % 256) as u8, (y % 256) as u8, 90]);
        let mut moved = base.clone();
        moved.rgb[(100 * 300 + 150) * 3] ^= 0xff;
        let mut full = Vec::new();
        let mut a = AnimatedPng::new(&mut full, 300, 200, 1, 50).unwrap();
        a.push(&base).unwrap();
        a.finish().unwrap();
        let mut two = Vec::new();
        let mut a = AnimatedPng::new(&mut two, 300, 200, 2, 50).unwrap();
        a.push(&base).unwrap();
        a.push(&moved).unwrap();
        a.finish().unwrap();
        // The second frame is one pixel: well under a hundred bytes beyond the first.
        assert!(
            two.len() < full.len() + 100,
            "{} vs {}",
            two.len(),
            full.len()
        );
    }

    #[test]
    fn wrong_sizes_and_counts_are_errors() {
        let f = raster(4, 4, |_, _| [0, 0, 0]);
        let mut a = AnimatedPng::new(Vec::new(), 5, 4, 2, 50).unwrap();
        assert!(a.push(&f).unwrap_err().to_string().contains("4 x 4 px"));
        let mut a = AnimatedPng::new(Vec::new(), 4, 4, 2, 50).unwrap();
        a.push(&f).unwrap();
        assert!(
            a.finish()
                .unwrap_err()
                .to_string()
                .contains("2 frames announced, 1")
        );
        let mut a = AnimatedPng::new(Vec::new(), 4, 4, 1, 50).unwrap();
        a.push(&f).unwrap();
        assert!(a.push(&f).is_err());
        assert!(AnimatedPng::new(Vec::new(), 4, 4, 0, 50).is_err());
        assert!(AnimatedPng::new(Vec::new(), 0, 4, 1, 50).is_err());
    }
}
