//! Small charts for the experiment outputs (Figure 5 scatter + moving average, Figure 7 bars),
//! written as SVG and PNG from one list of drawing operations. Text in PNGs uses the DejaVu Sans
//! font shipped with `appraise-gridworld`.

use anyhow::{Result, anyhow};
use appraise_gridworld::draw::{Canvas, Rgb, font, text_width};

mod bars;
mod chart;

pub use bars::{Bar, BarChart};
pub use chart::{Chart, Series};

/// An RGB colour (the one of every picture).
pub type Colour = Rgb;

/// Series colours, in order.
pub const PALETTE: [Colour; 6] = [
    Rgb(214, 39, 40),
    Rgb(31, 119, 180),
    Rgb(44, 160, 44),
    Rgb(255, 127, 14),
    Rgb(148, 103, 189),
    Rgb(140, 86, 75),
];

pub(crate) const BLACK: Colour = Rgb(0, 0, 0);
pub(crate) const GREY: Colour = Rgb(200, 200, 200);
const WHITE: Colour = Rgb(255, 255, 255);

/// Horizontal text anchor.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Anchor {
    /// Left aligned.
    Start,
    /// Centred.
    Middle,
    /// Right aligned.
    End,
}

/// One drawing operation in pixel coordinates (y down).
#[derive(Clone, Debug)]
pub enum Op {
    /// A line segment.
    Line {
        /// From.
        a: (f64, f64),
        /// To.
        b: (f64, f64),
        /// Width, px.
        width: f64,
        /// Colour.
        colour: Colour,
    },
    /// A filled disc.
    Circle {
        /// Centre.
        c: (f64, f64),
        /// Radius, px.
        r: f64,
        /// Colour.
        colour: Colour,
    },
    /// A filled rectangle.
    Rect {
        /// Top-left corner.
        p: (f64, f64),
        /// Width and height.
        size: (f64, f64),
        /// Colour.
        colour: Colour,
    },
    /// Text with its baseline at `p.1`.
    Text {
        /// Anchor point.
        p: (f64, f64),
        /// Font size, px.
        size: f64,
        /// Anchor.
        anchor: Anchor,
        /// The text.
        text: String,
        /// Colour.
        colour: Colour,
    },
}

/// A picture as drawing operations, written as SVG or painted on a [`Canvas`] for PNG.
#[derive(Clone, Debug)]
pub struct Drawing {
    /// Width, px.
    pub width: usize,
    /// Height, px.
    pub height: usize,
    /// Operations, painted in order.
    pub ops: Vec<Op>,
}

fn esc(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
}

impl Drawing {
    /// An empty drawing.
    pub fn new(width: usize, height: usize) -> Self {
        Drawing {
            width,
            height,
            ops: Vec::new(),
        }
    }

    /// SVG text.
    pub fn to_svg(&self) -> String {
        let mut s = format!(
            "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{w}\" height=\"{h}\" viewBox=\"0 0 {w} {h}\" font-family=\"DejaVu Sans, sans-serif\">\n<rect width=\"{w}\" height=\"{h}\" fill=\"#ffffff\"/>\n",
            w = self.width,
            h = self.height
        );
        for op in &self.ops {
            match op {
                Op::Line { a, b, width, colour } => s.push_str(&format!(
                    "<line x1=\"{:.2}\" y1=\"{:.2}\" x2=\"{:.2}\" y2=\"{:.2}\" stroke=\"{}\" stroke-width=\"{width}\" stroke-linecap=\"round\"/>\n",
                    a.0,
                    a.1,
                    b.0,
                    b.1,
                    colour.hex()
                )),
                Op::Circle { c, r, colour } => {
                    s.push_str(&format!("<circle cx=\"{:.2}\" cy=\"{:.2}\" r=\"{r}\" fill=\"{}\"/>\n", c.0, c.1, colour.hex()))
                }
                Op::Rect { p, size, colour } => s.push_str(&format!(
                    "<rect x=\"{:.2}\" y=\"{:.2}\" width=\"{:.2}\" height=\"{:.2}\" fill=\"{}\"/>\n",
                    p.0,
                    p.1,
                    size.0,
                    size.1,
                    colour.hex()
                )),
                Op::Text { p, size, anchor, text, colour } => s.push_str(&format!(
                    "<text x=\"{:.2}\" y=\"{:.2}\" font-size=\"{size}\" text-anchor=\"{}\" fill=\"{}\">{}</text>\n",
                    p.0,
                    p.1,
                    match anchor {
                        Anchor::Start => "start",
                        Anchor::Middle => "middle",
                        Anchor::End => "end",
                    },
                    colour.hex(),
                    esc(text)
                )),
            }
        }
        s.push_str("</svg>\n");
        s
    }

    /// PNG bytes (RGB, 8 bit), painted on the [`Canvas`] of every picture.
    pub fn to_png(&self) -> Result<Vec<u8>> {
        let font = font().map_err(|e| anyhow!("embedded font: {e}"))?;
        let mut c = Canvas::new(self.width, self.height, WHITE);
        for op in &self.ops {
            match op {
                Op::Line {
                    a,
                    b,
                    width,
                    colour,
                } => c.polyline(&[*a, *b], 2.0 * (width / 2.0).max(0.5), *colour, 1.0),
                Op::Circle { c: at, r, colour } => c.disc(at.0, at.1, r.max(0.5), *colour, 1.0),
                Op::Rect { p, size, colour } => {
                    c.rect(p.0, p.1, p.0 + size.0, p.1 + size.1, *colour, 1.0)
                }
                Op::Text {
                    p,
                    size,
                    anchor,
                    text,
                    colour,
                } => {
                    let size = *size as f32;
                    let width = text_width(&font, size, text);
                    let x = p.0 as f32
                        - match anchor {
                            Anchor::Start => 0.0,
                            Anchor::Middle => width / 2.0,
                            Anchor::End => width,
                        };
                    c.text(&font, x as f64, p.1, size, text, *colour);
                }
            }
        }
        c.to_png().map_err(|e| anyhow!("{e}"))
    }
}

pub(crate) fn nice_ticks(lo: f64, hi: f64, n: usize, min_step: f64) -> Vec<f64> {
    let span = (hi - lo).max(1e-12);
    let raw = (span / n.max(1) as f64).max(min_step);
    let mag = 10f64.powf(raw.log10().floor());
    let step = [1.0, 2.0, 5.0, 10.0]
        .iter()
        .map(|m| m * mag)
        .find(|s| *s >= raw)
        .unwrap_or(10.0 * mag);
    let mut t = (lo / step).ceil() * step;
    let mut out = Vec::new();
    while t <= hi + 1e-9 * span {
        out.push(t);
        t += step;
    }
    out
}

pub(crate) fn fmt_tick(v: f64) -> String {
    if v.abs() >= 100.0 || v.fract().abs() < 1e-9 {
        format!("{v:.0}")
    } else {
        format!("{v:.2}").trim_end_matches('0').to_string()
    }
}
