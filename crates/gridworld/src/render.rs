//! Pictures of maps and runs: PNG (raster, anti-aliased) and SVG (vector overlays on an embedded
//! map image).
//!
//! Build a [`Scene`] (background map, trajectories, robot, goal, planned samples, title) and write
//! it with [`render_png`] / [`render_svg`], or get the bytes with [`render_png_bytes`] /
//! [`render_svg_string`]. Text uses the embedded DejaVu Sans font (see `assets/`).

use std::fmt::Write as _;
use std::path::Path;

use ab_glyph::FontRef;

use crate::draw::{Canvas, font, text_width};
pub use crate::draw::{Raster, Rgb};
use crate::error::{GridError, Result, io_err};
use crate::grid::{CellClass, OccupancyGrid};

/// One trajectory to draw.
#[derive(Debug, Clone, PartialEq)]
pub struct Trajectory {
    /// Positions in metres.
    pub points: Vec<[f64; 2]>,
    /// Fixed colour; `None` uses the length colour map (or the default blue).
    pub color: Option<Rgb>,
}

/// A picture to render. Build it with the chained methods; everything is optional.
#[derive(Debug, Clone, Default)]
pub struct Scene<'a> {
    truth: Option<&'a OccupancyGrid>,
    belief: Option<&'a OccupancyGrid>,
    trajectories: Vec<Trajectory>,
    color_by_length: bool,
    robot: Option<([f64; 2], f64)>,
    goal: Option<([f64; 2], f64)>,
    start: Option<[f64; 2]>,
    planned: Vec<Vec<[f64; 2]>>,
    title: Option<String>,
    pixels_per_metre: Option<f64>,
}

impl<'a> Scene<'a> {
    /// An empty scene.
    pub fn new() -> Self {
        Self::default()
    }
    /// Ground truth map as background (faded where a belief map is drawn over it).
    pub fn truth(mut self, grid: &'a OccupancyGrid) -> Self {
        self.truth = Some(grid);
        self
    }
    /// Belief map as background (over the truth if both are given).
    pub fn belief(mut self, grid: &'a OccupancyGrid) -> Self {
        self.belief = Some(grid);
        self
    }
    /// Adds a trajectory.
    pub fn trajectory(mut self, points: &[[f64; 2]]) -> Self {
        self.trajectories.push(Trajectory {
            points: points.to_vec(),
            color: None,
        });
        self
    }
    /// Adds a trajectory with a fixed colour.
    pub fn trajectory_colored(mut self, points: &[[f64; 2]], color: Rgb) -> Self {
        self.trajectories.push(Trajectory {
            points: points.to_vec(),
            color: Some(color),
        });
        self
    }
    /// Adds many trajectories.
    pub fn trajectories<I, P>(mut self, trajectories: I) -> Self
    where
        I: IntoIterator<Item = P>,
        P: AsRef<[[f64; 2]]>,
    {
        for t in trajectories {
            self = self.trajectory(t.as_ref());
        }
        self
    }
    /// Colour trajectories by their length with a colour bar (as the paper's Figure 6).
    pub fn color_by_length(mut self, on: bool) -> Self {
        self.color_by_length = on;
        self
    }
    /// The robot disc at `position` with `radius` metres.
    pub fn robot(mut self, position: [f64; 2], radius: f64) -> Self {
        self.robot = Some((position, radius));
        self
    }
    /// The goal zone: a disc of `radius` metres.
    pub fn goal(mut self, position: [f64; 2], radius: f64) -> Self {
        self.goal = Some((position, radius));
        self
    }
    /// The start marker.
    pub fn start(mut self, position: [f64; 2]) -> Self {
        self.start = Some(position);
        self
    }
    /// Planned-trajectory samples, each a polyline.
    pub fn planned<I, P>(mut self, samples: I) -> Self
    where
        I: IntoIterator<Item = P>,
        P: AsRef<[[f64; 2]]>,
    {
        self.planned
            .extend(samples.into_iter().map(|p| p.as_ref().to_vec()));
        self
    }
    /// Title text above the map.
    pub fn title(mut self, title: impl Into<String>) -> Self {
        self.title = Some(title.into());
        self
    }
    /// Image scale; by default the map is about 1000 pixels wide.
    pub fn pixels_per_metre(mut self, ppm: f64) -> Self {
        self.pixels_per_metre = Some(ppm);
        self
    }
}

const TRAJ_BLUE: Rgb = Rgb(31, 90, 200);
const PLAN: Rgb = Rgb(240, 140, 20);
const GOAL: Rgb = Rgb(20, 160, 60);
const START: Rgb = Rgb(210, 30, 40);
const ROBOT: Rgb = Rgb(40, 110, 230);

/// Viridis-like colour map, `t` in [0, 1].
fn colormap(t: f64) -> Rgb {
    const STOPS: [(f64, f64, f64); 6] = [
        (68.0, 1.0, 84.0),
        (65.0, 68.0, 135.0),
        (42.0, 120.0, 142.0),
        (34.0, 168.0, 132.0),
        (122.0, 209.0, 81.0),
        (253.0, 231.0, 37.0),
    ];
    let t = if t.is_finite() {
        t.clamp(0.0, 1.0)
    } else {
        0.5
    } * 5.0;
    let i = (t.floor() as usize).min(4);
    let f = t - i as f64;
    let (a, b) = (STOPS[i], STOPS[i + 1]);
    let m = |x: f64, y: f64| (x + (y - x) * f).round() as u8;
    Rgb(m(a.0, b.0), m(a.1, b.1), m(a.2, b.2))
}

fn polyline_length(p: &[[f64; 2]]) -> f64 {
    p.windows(2)
        .map(|w| (w[1][0] - w[0][0]).hypot(w[1][1] - w[0][1]))
        .sum()
}

/// Resolved geometry and colours shared by both back-ends.
struct Layout {
    width: usize,
    height: usize,
    ppm: f64,
    map_x0: f64,
    map_y0: f64,
    world_min: [f64; 2],
    world_max: [f64; 2],
    title_h: f64,
    bar: Option<(f64, f64)>, // length range
    traj_colors: Vec<Rgb>,
}

impl Layout {
    fn new(scene: &Scene) -> Result<Self> {
        let grid = scene.belief.or(scene.truth);
        let (world_min, world_max) = match grid {
            Some(g) => (g.spec.origin, g.spec.max_corner()),
            None => {
                let mut lo = [f64::INFINITY; 2];
                let mut hi = [f64::NEG_INFINITY; 2];
                let mut add = |p: [f64; 2], r: f64| {
                    for k in 0..2 {
                        lo[k] = lo[k].min(p[k] - r);
                        hi[k] = hi[k].max(p[k] + r);
                    }
                };
                for t in &scene.trajectories {
                    t.points.iter().for_each(|&p| add(p, 0.5));
                }
                scene.planned.iter().flatten().for_each(|&p| add(p, 0.5));
                if let Some((p, r)) = scene.robot {
                    add(p, r + 0.5);
                }
                if let Some((p, r)) = scene.goal {
                    add(p, r + 0.5);
                }
                if let Some(p) = scene.start {
                    add(p, 0.5);
                }
                if !(lo[0].is_finite() && hi[0].is_finite()) {
                    ([0.0, 0.0], [1.0, 1.0])
                } else {
                    (lo, hi)
                }
            }
        };
        let size = [world_max[0] - world_min[0], world_max[1] - world_min[1]];
        if !(size[0] > 0.0 && size[1] > 0.0 && size[0].is_finite() && size[1].is_finite()) {
            return Err(crate::error::config_err(
                "scene",
                "empty or non-finite extent",
            ));
        }
        let ppm = scene
            .pixels_per_metre
            .unwrap_or_else(|| (1000.0 / size[0]).min(800.0 / size[1]).clamp(4.0, 200.0));
        if !(ppm.is_finite() && ppm > 0.0) || size[0] * ppm > 8000.0 || size[1] * ppm > 8000.0 {
            return Err(crate::error::config_err(
                "pixels_per_metre",
                "must be positive and keep the image under 8000 pixels",
            ));
        }
        let lengths: Vec<f64> = scene
            .trajectories
            .iter()
            .map(|t| polyline_length(&t.points))
            .collect();
        let bar = if scene.color_by_length && !lengths.is_empty() {
            let lo = lengths.iter().copied().fold(f64::INFINITY, f64::min);
            let hi = lengths.iter().copied().fold(f64::NEG_INFINITY, f64::max);
            Some((lo, hi))
        } else {
            None
        };
        let traj_colors = scene
            .trajectories
            .iter()
            .zip(&lengths)
            .map(|(t, &l)| match (t.color, bar) {
                (Some(c), _) => c,
                (None, Some((lo, hi))) => {
                    colormap(if hi > lo { (l - lo) / (hi - lo) } else { 0.5 })
                }
                (None, None) => TRAJ_BLUE,
            })
            .collect();
        let margin = 12.0;
        let title_h = if scene.title.is_some() { 34.0 } else { 0.0 };
        let bar_w = if bar.is_some() { 110.0 } else { 0.0 };
        let map_w = (size[0] * ppm).ceil();
        let map_h = (size[1] * ppm).ceil();
        Ok(Layout {
            width: (margin * 2.0 + map_w + bar_w) as usize,
            height: (margin * 2.0 + title_h + map_h + 22.0) as usize,
            ppm,
            map_x0: margin,
            map_y0: margin + title_h,
            world_min,
            world_max,
            title_h,
            bar,
            traj_colors,
        })
    }

    /// World metres -> image pixels (y flipped).
    fn px(&self, p: [f64; 2]) -> (f64, f64) {
        (
            self.map_x0 + (p[0] - self.world_min[0]) * self.ppm,
            self.map_y0 + (self.world_max[1] - p[1]) * self.ppm,
        )
    }

    fn map_size(&self) -> (usize, usize) {
        (
            ((self.world_max[0] - self.world_min[0]) * self.ppm).ceil() as usize,
            ((self.world_max[1] - self.world_min[1]) * self.ppm).ceil() as usize,
        )
    }
}

fn map_color(truth: Option<&OccupancyGrid>, belief: Option<&OccupancyGrid>, p: [f64; 2]) -> Rgb {
    let cls = |g: &OccupancyGrid| CellClass::of(g.value_at(p));
    match (truth, belief) {
        (Some(t), Some(b)) => match cls(b) {
            CellClass::Free => Rgb(255, 255, 255),
            CellClass::Occupied => Rgb(25, 25, 25),
            CellClass::Unknown => match cls(t) {
                CellClass::Free => Rgb(214, 218, 228),
                CellClass::Occupied => Rgb(140, 140, 146),
                CellClass::Unknown => Rgb(180, 180, 180),
            },
        },
        (Some(g), None) => match cls(g) {
            CellClass::Free => Rgb(255, 255, 255),
            CellClass::Occupied => Rgb(55, 55, 60),
            CellClass::Unknown => Rgb(170, 170, 175),
        },
        (None, Some(g)) => match cls(g) {
            CellClass::Free => Rgb(255, 255, 255),
            CellClass::Occupied => Rgb(25, 25, 25),
            CellClass::Unknown => Rgb(190, 190, 195),
        },
        (None, None) => Rgb(255, 255, 255),
    }
}

/// The title's font size: 20 px, smaller when the title would not fit in `width` pixels.
fn title_size(font: &FontRef, title: &str, width: f64) -> f32 {
    let w = text_width(font, 20.0, title);
    if w as f64 <= width || w <= 0.0 {
        20.0
    } else {
        (20.0 * width as f32 / w).max(6.0)
    }
}

/// Map background only, at the layout's scale.
fn map_canvas(scene: &Scene, l: &Layout) -> Canvas {
    let (mw, mh) = l.map_size();
    let mut c = Canvas::new(mw.max(1), mh.max(1), Rgb(255, 255, 255));
    for py in 0..mh {
        for px in 0..mw {
            let p = [
                l.world_min[0] + (px as f64 + 0.5) / l.ppm,
                l.world_max[1] - (py as f64 + 0.5) / l.ppm,
            ];
            let col = map_color(scene.truth, scene.belief, p);
            c.set(px, py, col);
        }
    }
    c
}

fn nice_scale(ppm: f64) -> f64 {
    // A scale bar of about 80-200 px.
    for m in [0.5, 1.0, 2.0, 5.0, 10.0, 20.0, 50.0, 100.0] {
        if m * ppm >= 80.0 {
            return m;
        }
    }
    200.0
}

fn fmt_len(v: f64) -> String {
    if v >= 100.0 {
        format!("{v:.0} m")
    } else {
        format!("{v:.1} m")
    }
}

/// Renders the scene as PNG bytes.
pub fn render_png_bytes(scene: &Scene) -> Result<Vec<u8>> {
    draw(scene)?.to_png()
}

/// Renders the scene as an RGB raster (the pixels of [`render_png_bytes`]).
pub fn render_raster(scene: &Scene) -> Result<Raster> {
    Ok(draw(scene)?.to_raster())
}

fn draw(scene: &Scene) -> Result<Canvas> {
    let l = Layout::new(scene)?;
    let font = font()?;
    let mut c = Canvas::new(l.width, l.height, Rgb(255, 255, 255));
    // Background map.
    if scene.truth.is_some() || scene.belief.is_some() {
        c.paste(&map_canvas(scene, &l), l.map_x0 as usize, l.map_y0 as usize);
    }
    let (mw, mh) = l.map_size();
    // Frame.
    c.rect(
        l.map_x0 - 1.0,
        l.map_y0 - 1.0,
        l.map_x0 + mw as f64 + 1.0,
        l.map_y0,
        Rgb(0, 0, 0),
        1.0,
    );
    c.rect(
        l.map_x0 - 1.0,
        l.map_y0 + mh as f64,
        l.map_x0 + mw as f64 + 1.0,
        l.map_y0 + mh as f64 + 1.0,
        Rgb(0, 0, 0),
        1.0,
    );
    c.rect(
        l.map_x0 - 1.0,
        l.map_y0,
        l.map_x0,
        l.map_y0 + mh as f64,
        Rgb(0, 0, 0),
        1.0,
    );
    c.rect(
        l.map_x0 + mw as f64,
        l.map_y0,
        l.map_x0 + mw as f64 + 1.0,
        l.map_y0 + mh as f64,
        Rgb(0, 0, 0),
        1.0,
    );
    // Goal zone.
    if let Some((g, r)) = scene.goal {
        let (x, y) = l.px(g);
        let rp = (r * l.ppm).max(3.0);
        c.disc(x, y, rp, GOAL, 0.28);
        c.ring(x, y, rp, 2.0, GOAL, 1.0);
        c.polyline(&[(x - 5.0, y), (x + 5.0, y)], 2.0, GOAL, 1.0);
        c.polyline(&[(x, y - 5.0), (x, y + 5.0)], 2.0, GOAL, 1.0);
        c.text(&font, x + rp + 4.0, y + 5.0, 15.0, "goal", Rgb(10, 110, 40));
    }
    // Planned samples.
    for p in &scene.planned {
        let pts: Vec<_> = p.iter().map(|&q| l.px(q)).collect();
        c.polyline(&pts, 1.5, PLAN, 0.55);
    }
    // Trajectories.
    let tw = if scene.trajectories.len() > 5 {
        1.8
    } else {
        2.6
    };
    for (t, &col) in scene.trajectories.iter().zip(&l.traj_colors) {
        let pts: Vec<_> = t.points.iter().map(|&q| l.px(q)).collect();
        c.polyline(&pts, tw, col, 0.9);
    }
    // Robot.
    if let Some((p, r)) = scene.robot {
        let (x, y) = l.px(p);
        let rp = (r * l.ppm).max(2.0);
        c.disc(x, y, rp, ROBOT, 0.45);
        c.ring(x, y, rp, 1.5, Rgb(10, 40, 120), 1.0);
    }
    // Start.
    if let Some(s) = scene.start {
        let (x, y) = l.px(s);
        c.disc(x, y, 7.0, Rgb(255, 255, 255), 1.0);
        c.disc(x, y, 5.5, START, 1.0);
        c.text(&font, x + 10.0, y + 5.0, 15.0, "start", Rgb(160, 20, 30));
    }
    // Title.
    if let Some(t) = &scene.title {
        let size = title_size(&font, t, l.width as f64 - 2.0 * l.map_x0);
        c.text(
            &font,
            l.map_x0,
            12.0 + l.title_h - 10.0,
            size,
            t,
            Rgb(0, 0, 0),
        );
    }
    // Scale bar under the map.
    let sm = nice_scale(l.ppm);
    let sy = l.map_y0 + mh as f64 + 12.0;
    c.rect(
        l.map_x0,
        sy - 2.0,
        l.map_x0 + sm * l.ppm,
        sy + 1.0,
        Rgb(0, 0, 0),
        1.0,
    );
    c.text(
        &font,
        l.map_x0 + sm * l.ppm + 6.0,
        sy + 5.0,
        13.0,
        &format!("{sm} m"),
        Rgb(0, 0, 0),
    );
    // Colour bar.
    if let Some((lo, hi)) = l.bar {
        let bx = l.map_x0 + mw as f64 + 20.0;
        let (by0, by1) = (l.map_y0 + 20.0, l.map_y0 + (mh as f64).min(420.0));
        for y in by0 as i64..by1 as i64 {
            let t = 1.0 - (y as f64 - by0) / (by1 - by0);
            c.rect(bx, y as f64, bx + 18.0, y as f64 + 1.0, colormap(t), 1.0);
        }
        c.text(&font, bx - 4.0, by0 - 6.0, 13.0, "length", Rgb(0, 0, 0));
        c.text(
            &font,
            bx + 22.0,
            by0 + 5.0,
            13.0,
            &fmt_len(hi),
            Rgb(0, 0, 0),
        );
        c.text(&font, bx + 22.0, by1, 13.0, &fmt_len(lo), Rgb(0, 0, 0));
    }
    Ok(c)
}

/// Renders the scene to a PNG file.
pub fn render_png(scene: &Scene, path: impl AsRef<Path>) -> Result<()> {
    let path = path.as_ref();
    let bytes = render_png_bytes(scene).map_err(|e| match e {
        GridError::ImageEncode { reason, .. } => GridError::ImageEncode {
            path: path.to_path_buf(),
            reason,
        },
        other => other,
    })?;
    std::fs::write(path, bytes).map_err(|e| io_err(path, e))
}

fn base64(data: &[u8]) -> String {
    const T: &[u8; 64] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    let mut s = String::with_capacity(data.len().div_ceil(3) * 4);
    for ch in data.chunks(3) {
        let b = [ch[0], *ch.get(1).unwrap_or(&0), *ch.get(2).unwrap_or(&0)];
        let n = ((b[0] as u32) << 16) | ((b[1] as u32) << 8) | b[2] as u32;
        s.push(T[(n >> 18) as usize & 63] as char);
        s.push(T[(n >> 12) as usize & 63] as char);
        s.push(if ch.len() > 1 {
            T[(n >> 6) as usize & 63] as char
        } else {
            '='
        });
        s.push(if ch.len() > 2 {
            T[n as usize & 63] as char
        } else {
            '='
        });
    }
    s
}

fn xml_escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
}

/// Renders the scene as an SVG document (the map is an embedded PNG, overlays are vectors).
pub fn render_svg_string(scene: &Scene) -> Result<String> {
    let l = Layout::new(scene)?;
    let (mw, mh) = l.map_size();
    let mut s = String::new();
    let _ = writeln!(
        s,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{}" height="{}" viewBox="0 0 {} {}" font-family="DejaVu Sans, sans-serif">"#,
        l.width, l.height, l.width, l.height
    );
    let _ = writeln!(s, r#"<rect width="100%" height="100%" fill="white"/>"#);
    if scene.truth.is_some() || scene.belief.is_some() {
        let png = map_canvas(scene, &l).to_png()?;
        let _ = writeln!(
            s,
            r#"<image x="{}" y="{}" width="{mw}" height="{mh}" style="image-rendering:pixelated" href="data:image/png;base64,{}"/>"#,
            l.map_x0,
            l.map_y0,
            base64(&png)
        );
    }
    let _ = writeln!(
        s,
        r#"<rect x="{}" y="{}" width="{mw}" height="{mh}" fill="none" stroke="black"/>"#,
        l.map_x0 - 0.5,
        l.map_y0 - 0.5
    );
    let pts = |p: &[[f64; 2]]| {
        p.iter()
            .map(|&q| {
                let (x, y) = l.px(q);
                format!("{x:.2},{y:.2}")
            })
            .collect::<Vec<_>>()
            .join(" ")
    };
    if let Some((g, r)) = scene.goal {
        let (x, y) = l.px(g);
        let rp = (r * l.ppm).max(3.0);
        let c = GOAL.hex();
        let _ = writeln!(
            s,
            r#"<circle cx="{x:.2}" cy="{y:.2}" r="{rp:.2}" fill="{c}" fill-opacity="0.28" stroke="{c}" stroke-width="2"/>"#
        );
        let _ = writeln!(
            s,
            r#"<path d="M{:.2} {y:.2}h10M{x:.2} {:.2}v10" stroke="{c}" stroke-width="2"/>"#,
            x - 5.0,
            y - 5.0
        );
        let _ = writeln!(
            s,
            r##"<text x="{:.2}" y="{:.2}" font-size="15" fill="#0a6e28">goal</text>"##,
            x + rp + 4.0,
            y + 5.0
        );
    }
    for p in &scene.planned {
        let _ = writeln!(
            s,
            r#"<polyline points="{}" fill="none" stroke="{}" stroke-opacity="0.55" stroke-width="1.5" stroke-linejoin="round"/>"#,
            pts(p),
            PLAN.hex()
        );
    }
    let tw = if scene.trajectories.len() > 5 {
        1.8
    } else {
        2.6
    };
    for (t, &col) in scene.trajectories.iter().zip(&l.traj_colors) {
        let _ = writeln!(
            s,
            r#"<polyline points="{}" fill="none" stroke="{}" stroke-opacity="0.9" stroke-width="{tw}" stroke-linejoin="round" stroke-linecap="round"/>"#,
            pts(&t.points),
            col.hex()
        );
    }
    if let Some((p, r)) = scene.robot {
        let (x, y) = l.px(p);
        let _ = writeln!(
            s,
            r##"<circle cx="{x:.2}" cy="{y:.2}" r="{:.2}" fill="{}" fill-opacity="0.45" stroke="#0a2878" stroke-width="1.5"/>"##,
            (r * l.ppm).max(2.0),
            ROBOT.hex()
        );
    }
    if let Some(p) = scene.start {
        let (x, y) = l.px(p);
        let _ = writeln!(
            s,
            r#"<circle cx="{x:.2}" cy="{y:.2}" r="6" fill="{}" stroke="white" stroke-width="1.5"/>"#,
            START.hex()
        );
        let _ = writeln!(
            s,
            r##"<text x="{:.2}" y="{:.2}" font-size="15" fill="#a0141e">start</text>"##,
            x + 10.0,
            y + 5.0
        );
    }
    if let Some(t) = &scene.title {
        let _ = writeln!(
            s,
            r#"<text x="{}" y="{}" font-size="{:.1}">{}</text>"#,
            l.map_x0,
            12.0 + l.title_h - 10.0,
            font()
                .map(|f| title_size(&f, t, l.width as f64 - 2.0 * l.map_x0))
                .unwrap_or(20.0),
            xml_escape(t)
        );
    }
    let sm = nice_scale(l.ppm);
    let sy = l.map_y0 + mh as f64 + 12.0;
    let _ = writeln!(
        s,
        r#"<rect x="{}" y="{}" width="{:.2}" height="3"/><text x="{:.2}" y="{:.2}" font-size="13">{sm} m</text>"#,
        l.map_x0,
        sy - 2.0,
        sm * l.ppm,
        l.map_x0 + sm * l.ppm + 6.0,
        sy + 5.0
    );
    if let Some((lo, hi)) = l.bar {
        let bx = l.map_x0 + mw as f64 + 20.0;
        let (by0, by1) = (l.map_y0 + 20.0, l.map_y0 + (mh as f64).min(420.0));
        let _ = writeln!(
            s,
            r#"<defs><linearGradient id="lenbar" x1="0" y1="1" x2="0" y2="0">"#
        );
        for k in 0..=10 {
            let t = k as f64 / 10.0;
            let _ = writeln!(
                s,
                r#"<stop offset="{t}" stop-color="{}"/>"#,
                colormap(t).hex()
            );
        }
        let _ = writeln!(s, "</linearGradient></defs>");
        let _ = writeln!(
            s,
            r#"<rect x="{bx}" y="{by0}" width="18" height="{:.2}" fill="url(#lenbar)"/>"#,
            by1 - by0
        );
        let _ = writeln!(
            s,
            r#"<text x="{}" y="{}" font-size="13">length</text><text x="{}" y="{}" font-size="13">{}</text><text x="{}" y="{}" font-size="13">{}</text>"#,
            bx - 4.0,
            by0 - 6.0,
            bx + 22.0,
            by0 + 5.0,
            fmt_len(hi),
            bx + 22.0,
            by1,
            fmt_len(lo)
        );
    }
    s.push_str("</svg>\n");
    Ok(s)
}

/// Renders the scene to an SVG file.
pub fn render_svg(scene: &Scene, path: impl AsRef<Path>) -> Result<()> {
    let path = path.as_ref();
    let text = render_svg_string(scene)?;
    std::fs::write(path, text).map_err(|e| io_err(path, e))
}

#[cfg(test)]
mod tests {
    use super::{font, text_width, title_size};

    #[test]
    fn a_title_too_long_for_the_picture_is_set_smaller_to_fit() {
        let f = font().unwrap();
        assert_eq!(title_size(&f, "C_shape", 600.0), 20.0);
        let long = "84537130: AKS (red) 45 %, AR frontier safe (blue) 45 %, AR small frontier safe (green) 44 %";
        assert!(text_width(&f, 20.0, long) > 600.0);
        let s = title_size(&f, long, 600.0);
        assert!(s < 20.0, "{s}");
        assert!(text_width(&f, s, long) <= 600.5);
    }
}
