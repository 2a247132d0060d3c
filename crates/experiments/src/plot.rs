//! Small charts for the experiment outputs (Figure 5 scatter + moving average, Figure 7 bars),
//! written as SVG and PNG from one list of drawing operations. Text in PNGs uses the DejaVu Sans
//! font shipped with `appraise-gridworld`.

use anyhow::{Result, anyhow};
use appraise_gridworld::draw::{Canvas, Rgb, font, text_width};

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

const BLACK: Colour = Rgb(0, 0, 0);
const GREY: Colour = Rgb(200, 200, 200);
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

/// A series of an x-y chart.
#[derive(Clone, Debug)]
pub struct Series {
    /// Legend label.
    pub label: String,
    /// Colour.
    pub colour: Colour,
    /// Points.
    pub points: Vec<(f64, f64)>,
    /// Drawn as a line (else as dots).
    pub line: bool,
}

/// An x-y chart with dots and lines.
#[derive(Clone, Debug)]
pub struct Chart {
    /// Title.
    pub title: String,
    /// X axis label.
    pub x_label: String,
    /// Y axis label.
    pub y_label: String,
    /// Fixed y range (else from the data).
    pub y_range: Option<(f64, f64)>,
    /// The series.
    pub series: Vec<Series>,
    /// X values are whole numbers (ticks at least 1 apart).
    pub x_integer: bool,
}

fn nice_ticks(lo: f64, hi: f64, n: usize, min_step: f64) -> Vec<f64> {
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

fn fmt_tick(v: f64) -> String {
    if v.abs() >= 100.0 || v.fract().abs() < 1e-9 {
        format!("{v:.0}")
    } else {
        format!("{v:.2}").trim_end_matches('0').to_string()
    }
}

impl Chart {
    /// An empty chart.
    pub fn new(title: &str, x_label: &str, y_label: &str) -> Self {
        Chart {
            title: title.into(),
            x_label: x_label.into(),
            y_label: y_label.into(),
            y_range: None,
            series: Vec::new(),
            x_integer: false,
        }
    }

    /// Add dots.
    pub fn scatter(&mut self, label: &str, colour: Colour, points: Vec<(f64, f64)>) {
        self.series.push(Series {
            label: label.into(),
            colour,
            points,
            line: false,
        });
    }

    /// Add a line.
    pub fn line(&mut self, label: &str, colour: Colour, points: Vec<(f64, f64)>) {
        self.series.push(Series {
            label: label.into(),
            colour,
            points,
            line: true,
        });
    }

    /// Lay the chart out on a canvas.
    pub fn canvas(&self) -> Drawing {
        // The legend's column is as wide as its longest label needs (at least 240 px).
        let legend = font().map_or(0.0, |font| {
            self.series
                .iter()
                .map(|s| text_width(&font, 11.0, &s.label) as f64)
                .fold(0.0, f64::max)
        });
        let r = (15.0 + 26.0 + legend + 12.0).max(240.0).ceil();
        let (w, h) = (660.0 + r, 560.0);
        let (l, t, b) = (70.0, 50.0, 60.0);
        let mut c = Drawing::new(w as usize, h as usize);
        let pts = self.series.iter().flat_map(|s| s.points.iter());
        let (mut x0, mut x1, mut y0, mut y1) = (
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::INFINITY,
            f64::NEG_INFINITY,
        );
        for p in pts {
            x0 = x0.min(p.0);
            x1 = x1.max(p.0);
            y0 = y0.min(p.1);
            y1 = y1.max(p.1);
        }
        if !x0.is_finite() {
            (x0, x1, y0, y1) = (0.0, 1.0, 0.0, 1.0);
        }
        if x1 - x0 < 1e-9 {
            x0 -= 0.5;
            x1 += 0.5;
        }
        if let Some((a, bb)) = self.y_range {
            (y0, y1) = (a, bb);
        } else if y1 - y0 < 1e-9 {
            y0 -= 0.5;
            y1 += 0.5;
        }
        let (pw, ph) = (w - l - r, h - t - b);
        let sx = |x: f64| l + (x - x0) / (x1 - x0) * pw;
        let sy = |y: f64| t + ph - (y - y0) / (y1 - y0) * ph;
        c.ops.push(Op::Text {
            p: (w / 2.0 - r / 2.0, 30.0),
            size: 16.0,
            anchor: Anchor::Middle,
            text: self.title.clone(),
            colour: BLACK,
        });
        for ty in nice_ticks(y0, y1, 5, 0.0) {
            c.ops.push(Op::Line {
                a: (l, sy(ty)),
                b: (l + pw, sy(ty)),
                width: 1.0,
                colour: GREY,
            });
            c.ops.push(Op::Text {
                p: (l - 6.0, sy(ty) + 4.0),
                size: 11.0,
                anchor: Anchor::End,
                text: fmt_tick(ty),
                colour: BLACK,
            });
        }
        for tx in nice_ticks(x0, x1, 6, if self.x_integer { 1.0 } else { 0.0 }) {
            c.ops.push(Op::Line {
                a: (sx(tx), t + ph),
                b: (sx(tx), t + ph + 5.0),
                width: 1.0,
                colour: BLACK,
            });
            c.ops.push(Op::Text {
                p: (sx(tx), t + ph + 18.0),
                size: 11.0,
                anchor: Anchor::Middle,
                text: fmt_tick(tx),
                colour: BLACK,
            });
        }
        c.ops.push(Op::Line {
            a: (l, t),
            b: (l, t + ph),
            width: 1.0,
            colour: BLACK,
        });
        c.ops.push(Op::Line {
            a: (l, t + ph),
            b: (l + pw, t + ph),
            width: 1.0,
            colour: BLACK,
        });
        c.ops.push(Op::Text {
            p: (l + pw / 2.0, h - 18.0),
            size: 13.0,
            anchor: Anchor::Middle,
            text: self.x_label.clone(),
            colour: BLACK,
        });
        c.ops.push(Op::Text {
            p: (8.0, t - 12.0),
            size: 13.0,
            anchor: Anchor::Start,
            text: self.y_label.clone(),
            colour: BLACK,
        });
        for s in &self.series {
            if s.line {
                for wpair in s.points.windows(2) {
                    c.ops.push(Op::Line {
                        a: (sx(wpair[0].0), sy(wpair[0].1)),
                        b: (sx(wpair[1].0), sy(wpair[1].1)),
                        width: 2.5,
                        colour: s.colour,
                    });
                }
            } else {
                let light = (
                    (u16::from(s.colour.0) + 2 * 255) as f64 / 3.0,
                    (u16::from(s.colour.1) + 2 * 255) as f64 / 3.0,
                    (u16::from(s.colour.2) + 2 * 255) as f64 / 3.0,
                );
                let light = Rgb(light.0 as u8, light.1 as u8, light.2 as u8);
                for p in &s.points {
                    c.ops.push(Op::Circle {
                        c: (sx(p.0), sy(p.1)),
                        r: 2.5,
                        colour: light,
                    });
                }
            }
        }
        for (i, s) in self.series.iter().enumerate() {
            let y = t + 10.0 + 20.0 * i as f64;
            let x = l + pw + 15.0;
            if s.line {
                c.ops.push(Op::Line {
                    a: (x, y - 4.0),
                    b: (x + 20.0, y - 4.0),
                    width: 2.5,
                    colour: s.colour,
                });
            } else {
                c.ops.push(Op::Circle {
                    c: (x + 10.0, y - 4.0),
                    r: 3.0,
                    colour: s.colour,
                });
            }
            c.ops.push(Op::Text {
                p: (x + 26.0, y),
                size: 11.0,
                anchor: Anchor::Start,
                text: s.label.clone(),
                colour: BLACK,
            });
        }
        c
    }

    /// SVG text.
    pub fn to_svg(&self) -> String {
        self.canvas().to_svg()
    }

    /// PNG bytes.
    pub fn to_png(&self) -> Result<Vec<u8>> {
        self.canvas().to_png()
    }
}

/// One bar: a label, a median and a spread.
#[derive(Clone, Debug)]
pub struct Bar {
    /// Label.
    pub label: String,
    /// Value (the median).
    pub value: f64,
    /// Lower whisker (p10).
    pub lo: f64,
    /// Upper whisker (p90).
    pub hi: f64,
    /// Colour.
    pub colour: Colour,
}

/// A horizontal bar chart with whiskers.
#[derive(Clone, Debug)]
pub struct BarChart {
    /// Title.
    pub title: String,
    /// Value axis label.
    pub x_label: String,
    /// Bars, top to bottom.
    pub bars: Vec<Bar>,
}

impl BarChart {
    /// Lay the chart out on a canvas.
    pub fn canvas(&self) -> Drawing {
        let bh = 22.0;
        let (l, r, t, b) = (330.0, 40.0, 50.0, 60.0);
        let w = 960.0;
        let h = t + b + bh * self.bars.len() as f64 * 1.3;
        let mut c = Drawing::new(w as usize, h as usize);
        let vmax = self
            .bars
            .iter()
            .map(|b| b.hi.max(b.value))
            .fold(0.0, f64::max)
            .max(1e-12);
        let pw = w - l - r;
        let sx = |v: f64| l + v / vmax * pw;
        c.ops.push(Op::Text {
            p: (w / 2.0, 30.0),
            size: 16.0,
            anchor: Anchor::Middle,
            text: self.title.clone(),
            colour: BLACK,
        });
        let ph = h - t - b;
        for tx in nice_ticks(0.0, vmax, 6, 0.0) {
            c.ops.push(Op::Line {
                a: (sx(tx), t),
                b: (sx(tx), t + ph),
                width: 1.0,
                colour: GREY,
            });
            c.ops.push(Op::Text {
                p: (sx(tx), t + ph + 16.0),
                size: 11.0,
                anchor: Anchor::Middle,
                text: fmt_tick(tx),
                colour: BLACK,
            });
        }
        c.ops.push(Op::Text {
            p: (l + pw / 2.0, h - 16.0),
            size: 13.0,
            anchor: Anchor::Middle,
            text: self.x_label.clone(),
            colour: BLACK,
        });
        for (i, bar) in self.bars.iter().enumerate() {
            let y = t + 1.3 * bh * i as f64 + 0.15 * bh;
            c.ops.push(Op::Rect {
                p: (l, y),
                size: ((sx(bar.value) - l).max(0.5), bh),
                colour: bar.colour,
            });
            let ym = y + bh / 2.0;
            c.ops.push(Op::Line {
                a: (sx(bar.lo), ym),
                b: (sx(bar.hi), ym),
                width: 1.5,
                colour: BLACK,
            });
            c.ops.push(Op::Line {
                a: (sx(bar.lo), ym - 5.0),
                b: (sx(bar.lo), ym + 5.0),
                width: 1.5,
                colour: BLACK,
            });
            c.ops.push(Op::Line {
                a: (sx(bar.hi), ym - 5.0),
                b: (sx(bar.hi), ym + 5.0),
                width: 1.5,
                colour: BLACK,
            });
            c.ops.push(Op::Text {
                p: (l - 8.0, ym + 4.0),
                size: 12.0,
                anchor: Anchor::End,
                text: bar.label.clone(),
                colour: BLACK,
            });
        }
        c.ops.push(Op::Line {
            a: (l, t),
            b: (l, t + ph),
            width: 1.0,
            colour: BLACK,
        });
        c
    }

    /// SVG text.
    pub fn to_svg(&self) -> String {
        self.canvas().to_svg()
    }

    /// PNG bytes.
    pub fn to_png(&self) -> Result<Vec<u8>> {
        self.canvas().to_png()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The legend column widens to its longest label, so no label runs off the picture.
    #[test]
    fn the_legend_column_fits_its_longest_label() {
        let font = font().unwrap();
        let mut c = Chart::new("t", "x", "y");
        c.line("AKS", BLACK, vec![(0.0, 0.0), (1.0, 1.0)]);
        assert_eq!(c.canvas().width, 900);
        let long = "AR small frontier safe (moving average, 100)";
        c.line(long, BLACK, vec![(0.0, 0.0), (1.0, 1.0)]);
        let canvas = c.canvas();
        let end = canvas
            .ops
            .iter()
            .find_map(|op| match op {
                Op::Text { p, text, .. } if text == long => {
                    Some(p.0 + text_width(&font, 11.0, long) as f64)
                }
                _ => None,
            })
            .unwrap();
        assert!(canvas.width > 900);
        assert!(end <= canvas.width as f64, "{end} > {}", canvas.width);
    }
}
