//! Horizontal bar charts with whiskers (Figure 7 of the `timing` binary).

use super::{Anchor, BLACK, Colour, Drawing, GREY, Op, fmt_tick, nice_ticks};
use anyhow::Result;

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
