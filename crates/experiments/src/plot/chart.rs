//! x-y charts (Figure 5): dots and lines, a legend column as wide as its labels.

use super::{Anchor, BLACK, Colour, Drawing, GREY, Op, fmt_tick, nice_ticks};
use anyhow::Result;
use appraise_gridworld::draw::{Rgb, font, text_width};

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
