//! The arm over 20 seeds: how many runs reach the goal, collisions, mean decisions and
//! milliseconds per decision; with `--picture FILE` also a PNG of the first runs in joint space
//! and in the workspace.
//!
//! Run: `cargo run --release -p appraise-example-arm --example arm -- [--seeds 20] [--max-steps N]
//! [--seed-list 3,7] [--verbose] [--picture crates/example-arm/arm.png]`

use appraise_example_arm::{ArmRun, Layout, MAX_STEPS, run_observed};
use appraise_example_support::{Flags, mechanism_summary};

fn main() {
    let flags = Flags::from_env();
    let seeds: u64 = flags.parsed("--seeds", 20);
    let max_steps: usize = flags.parsed("--max-steps", MAX_STEPS);
    let list: Option<Vec<u64>> = flags.list("--seed-list");
    let picture = flags.value("--picture").map(String::from);
    let verbose = flags.has("--verbose");
    let layout = Layout::default();
    let mut runs = Vec::new();
    for seed in list.unwrap_or_else(|| (0..seeds).collect()) {
        let r = match run_observed(layout, seed, max_steps, |w, s| {
            if verbose {
                let r = &s.decision.record;
                println!(
                    "  t{:3} θ=({:+.2},{:+.2}) ee=({:+.2},{:+.2}) {:?} -> {} {}",
                    s.step,
                    w.theta[0],
                    w.theta[1],
                    w.end_effector()[0],
                    w.end_effector()[1],
                    r.algorithms,
                    r.chosen,
                    mechanism_summary(r)
                );
            }
        }) {
            Ok(r) => r,
            Err(e) => {
                eprintln!("seed {seed}: {e}");
                std::process::exit(1);
            }
        };
        println!(
            "seed {:2}: reached {:5}  decisions {:3}  collisions {}  {:6.1} ms/decision",
            r.seed,
            r.reached_goal,
            r.decisions,
            r.collisions,
            1e3 * r.decision_seconds / r.decisions.max(1) as f64
        );
        runs.push(r);
    }
    let reached = runs.iter().filter(|r| r.reached_goal).count();
    let collisions: usize = runs.iter().map(|r| r.collisions).sum();
    let decisions: usize = runs.iter().map(|r| r.decisions).sum();
    let seconds: f64 = runs.iter().map(|r| r.decision_seconds).sum();
    println!(
        "reached {reached}/{} with {collisions} collisions; mean decisions {:.1}; {:.1} ms per decision",
        runs.len(),
        decisions as f64 / runs.len().max(1) as f64,
        1e3 * seconds / decisions.max(1) as f64
    );
    if let Some(path) = picture {
        let img = render(&layout, &runs[..runs.len().min(4)]);
        if let Err(e) = img.save(&path) {
            eprintln!("{path}: {e}");
            std::process::exit(1);
        }
        println!("picture: {path}");
    }
}

/// A tiny RGB canvas.
struct Canvas {
    w: usize,
    h: usize,
    px: Vec<[u8; 3]>,
}

impl Canvas {
    fn new(w: usize, h: usize) -> Self {
        Self {
            w,
            h,
            px: vec![[255; 3]; w * h],
        }
    }
    fn put(&mut self, x: i64, y: i64, c: [u8; 3]) {
        if x >= 0 && y >= 0 && (x as usize) < self.w && (y as usize) < self.h {
            self.px[y as usize * self.w + x as usize] = c;
        }
    }
    fn dot(&mut self, x: f64, y: f64, r: i64, c: [u8; 3]) {
        for dy in -r..=r {
            for dx in -r..=r {
                if dx * dx + dy * dy <= r * r {
                    self.put(x as i64 + dx, y as i64 + dy, c);
                }
            }
        }
    }
    fn line(&mut self, a: (f64, f64), b: (f64, f64), c: [u8; 3]) {
        let n = ((b.0 - a.0).abs().max((b.1 - a.1).abs()) as usize).max(1);
        for k in 0..=n {
            let f = k as f64 / n as f64;
            self.put(
                (a.0 + (b.0 - a.0) * f) as i64,
                (a.1 + (b.1 - a.1) * f) as i64,
                c,
            );
        }
    }
    fn save(&self, path: &str) -> Result<(), String> {
        let file = std::fs::File::create(path).map_err(|e| e.to_string())?;
        let mut enc =
            png::Encoder::new(std::io::BufWriter::new(file), self.w as u32, self.h as u32);
        enc.set_color(png::ColorType::Rgb);
        enc.set_depth(png::BitDepth::Eight);
        let mut wr = enc.write_header().map_err(|e| e.to_string())?;
        let data: Vec<u8> = self.px.iter().flatten().copied().collect();
        wr.write_image_data(&data).map_err(|e| e.to_string())
    }
}

const COLOURS: [[u8; 3]; 4] = [
    [31, 119, 180],
    [214, 39, 40],
    [44, 160, 44],
    [148, 103, 189],
];

/// Left: joint space `(θ1, θ2) ∈ [−π, π)²` with the configurations in collision shaded; right:
/// the workspace with the obstacle, the goal and the end-effector paths.
fn render(layout: &Layout, runs: &[ArmRun]) -> Canvas {
    use std::f64::consts::PI;
    let s = 400usize;
    let mut c = Canvas::new(2 * s + 20, s);
    // Joint space.
    let to_j = |t: [f64; 2]| {
        (
            (t[0] + PI) / (2.0 * PI) * s as f64,
            (PI - t[1]) / (2.0 * PI) * s as f64,
        )
    };
    for py in 0..s {
        for px in 0..s {
            let t1 = -PI + (px as f64 + 0.5) / s as f64 * 2.0 * PI;
            let t2 = PI - (py as f64 + 0.5) / s as f64 * 2.0 * PI;
            let theta = appraise_affect::prelude::Vector2::new(t1, t2);
            if t2.abs() > layout.elbow_limit {
                c.put(px as i64, py as i64, [200, 200, 200]);
            } else if layout.clearance(&theta) < 0.0 {
                c.put(px as i64, py as i64, [90, 90, 90]);
            }
        }
    }
    if let Some(g) = layout.inverse(layout.goal) {
        let (x, y) = to_j(g);
        c.dot(x, y, 5, [255, 160, 0]);
    }
    // Workspace: 2.4 m each way.
    let to_w = |p: [f64; 2]| {
        (
            (s + 20) as f64 + (p[0] + 2.4) / 4.8 * s as f64,
            (2.4 - p[1]) / 4.8 * s as f64,
        )
    };
    for py in 0..s {
        for px in 0..s {
            let x = (px as f64 + 0.5) / s as f64 * 4.8 - 2.4;
            let y = 2.4 - (py as f64 + 0.5) / s as f64 * 4.8;
            let (dx, dy) = (x - layout.obstacle[0], y - layout.obstacle[1]);
            if (dx * dx + dy * dy).sqrt() < layout.obstacle_radius {
                c.put((s + 20 + px) as i64, py as i64, [90, 90, 90]);
            }
        }
    }
    let (gx, gy) = to_w(layout.goal);
    c.dot(gx, gy, 5, [255, 160, 0]);
    let (bx, by) = to_w([0.0, 0.0]);
    c.dot(bx, by, 4, [0, 0, 0]);
    for (k, r) in runs.iter().enumerate() {
        let col = COLOURS[k % COLOURS.len()];
        for w in r.configurations.windows(2) {
            let (a, b) = (to_j(w[0]), to_j(w[1]));
            // Do not draw across the wrap.
            if (a.0 - b.0).abs() < s as f64 / 2.0 && (a.1 - b.1).abs() < s as f64 / 2.0 {
                c.line(a, b, col);
            }
            let ee = |t: [f64; 2]| {
                layout
                    .forward(&appraise_affect::prelude::Vector2::from(t))
                    .1
            };
            c.line(to_w(ee(w[0])), to_w(ee(w[1])), col);
        }
        if let Some(last) = r.configurations.last() {
            let (x, y) = to_j(*last);
            c.dot(x, y, 2, col);
        }
    }
    // The arm at the start.
    let theta = appraise_affect::prelude::Vector2::from(layout.start);
    let (e, h) = layout.forward(&theta);
    c.line(to_w([0.0, 0.0]), to_w(e), [0, 0, 0]);
    c.line(to_w(e), to_w(h), [0, 0, 0]);
    let (sx, sy) = to_j(layout.start);
    c.dot(sx, sy, 4, [0, 0, 0]);
    c
}
