//! `maps`: generate, check, render and convert floor plans (HouseExpo JSON <-> ROS map YAML).

use anyhow::{Context, Result, bail};
use appraise_experiments::config::load_map_file;
use appraise_gridworld::{
    ConfigSpace, FloorPlan, OccupancyGrid, RasterOptions, Scene, generate_plan_set,
    load_floor_plan, render_png, render_svg, save_ros_map, short_num,
};
use clap::{Parser, Subcommand};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

#[derive(Parser, Debug)]
#[command(
    name = "maps",
    about = "Floor plans: generate, check, render, convert (HouseExpo JSON <-> ROS map YAML)."
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Generate HouseExpo-style plans (the same set as `explore --count N` with plan seed S).
    Generate {
        /// Number of plans (at most 100000).
        #[arg(long, default_value_t = 200, allow_hyphen_values = true, value_parser = appraise_experiments::config::parse_count)]
        count: usize,
        /// Base seed of the plan set.
        #[arg(long, default_value_t = 2023)]
        seed: u64,
        /// Output directory (files gen-0000.json, ...).
        #[arg(long)]
        out: PathBuf,
    },
    /// Load and validate maps; report size, rooms and connectivity at a robot radius.
    Check {
        /// HouseExpo JSON or ROS map YAML files.
        #[arg(required = true)]
        files: Vec<PathBuf>,
        /// Robot radius, metres.
        #[arg(long, default_value_t = 0.2)]
        robot_radius: f64,
        /// Raster resolution for HouseExpo plans, cells per metre.
        #[arg(long, default_value_t = 25.0)]
        resolution: f64,
    },
    /// Draw a map to PNG or SVG (by the output's extension, .png or .svg).
    Render {
        /// HouseExpo JSON or ROS map YAML file.
        file: PathBuf,
        /// Output picture.
        #[arg(long)]
        out: PathBuf,
        /// Raster resolution for HouseExpo plans, cells per metre.
        #[arg(long, default_value_t = 25.0)]
        resolution: f64,
    },
    /// Convert by extension: HouseExpo .json -> ROS .yaml (+ .pgm), or ROS .yaml -> HouseExpo
    /// .json (the largest free region traced through the centres of its boundary cells).
    Convert {
        /// Input map.
        input: PathBuf,
        /// Output map.
        output: PathBuf,
        /// Raster resolution for HouseExpo input, cells per metre.
        #[arg(long, default_value_t = 25.0)]
        resolution: f64,
    },
    /// The omniscient shortest path length of each scenario of a goal-seeking config on its true
    /// map: the disc robot's any-angle path (a 16-neighbour Dijkstra field on the map inflated
    /// by the radius, its descent pulled straight), to the goal itself.
    Shortest {
        /// Goal-seeking configuration (JSON).
        #[arg(long)]
        config: PathBuf,
        /// Only this scenario (repeatable).
        #[arg(long)]
        scenario: Vec<String>,
    },
}

fn main() -> ExitCode {
    appraise_experiments::output::exit_code("maps", run())
}

fn is_yaml(p: &Path) -> bool {
    matches!(p.extension().and_then(|e| e.to_str()), Some("yaml" | "yml"))
}

fn positive(flag: &str, v: f64) -> Result<()> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        bail!("{flag}: must be a finite number > 0, got {}", short_num(v))
    }
}

/// The largest `--resolution`: 200 cells per metre.
const MAX_RESOLUTION: f64 = 200.0;

/// The smallest `--resolution`: 0.1 cells per metre.
const MIN_RESOLUTION: f64 = 0.1;

fn in_range(flag: &str, v: f64, max: f64, unit: &str) -> Result<()> {
    positive(flag, v)?;
    if v > max {
        bail!("{flag}: must be at most {max} {unit}, got {}", short_num(v));
    }
    Ok(())
}

/// `--resolution`: in [`MIN_RESOLUTION`] ..= [`MAX_RESOLUTION`] cells per metre.
fn check_resolution(v: f64) -> Result<()> {
    in_range("--resolution", v, MAX_RESOLUTION, "cells per metre")?;
    if v < MIN_RESOLUTION {
        bail!(
            "--resolution: must be at least {MIN_RESOLUTION} cells per metre, got {}",
            short_num(v)
        );
    }
    Ok(())
}

/// Refuse to write `out` over the input or over any file already there (`what` names it).
fn refuse_overwrite(input: &Path, out: &Path, what: &str) -> Result<()> {
    let same = match (std::fs::canonicalize(input), std::fs::canonicalize(out)) {
        (Ok(a), Ok(b)) => a == b,
        _ => false,
    };
    if same || input == out {
        bail!(
            "convert: {what} {} is the input: name another output",
            out.display()
        );
    }
    if std::fs::symlink_metadata(out).is_ok() {
        bail!(
            "convert: {what} {} exists already: remove it first or name another output",
            out.display()
        );
    }
    Ok(())
}

/// The part of a file name used as an id: its stem, which must be UTF-8.
fn stem_of(p: &Path) -> Result<String> {
    match p.file_stem() {
        None => bail!("{}: has no file name", p.display()),
        Some(s) => s.to_str().map(str::to_string).ok_or_else(|| {
            anyhow::anyhow!(
                "{}: the file name is not UTF-8 text, so it cannot name the plan: rename it",
                p.display()
            )
        }),
    }
}

fn run() -> Result<ExitCode> {
    match Cli::parse().command {
        Command::Shortest { config, scenario } => {
            let (cfg, origin) = appraise_experiments::config::load_goal_search(Some(&config))?;
            for s in &scenario {
                if !cfg.scenarios.iter().any(|c| &c.name == s) {
                    bail!("--scenario {s}: no such scenario in {}", config.display());
                }
            }
            println!("| scenario | shortest path (m) | straight line (m) |");
            println!("|---|---|---|");
            for s in cfg
                .scenarios
                .iter()
                .filter(|s| scenario.is_empty() || scenario.contains(&s.name))
            {
                let grid = origin
                    .load_map(&s.map, cfg.meter2pixel)
                    .with_context(|| format!("scenario {}", s.name))?;
                let r = cfg.scenario_settings(s).robot.radius;
                let len = appraise_gridworld::shortest_path_length(&grid, s.start, s.goal, r);
                let straight = (s.goal[0] - s.start[0]).hypot(s.goal[1] - s.start[1]);
                match len {
                    Some(l) => println!("| {} | {l:.2} | {straight:.2} |", s.name),
                    None => println!("| {} | no way at radius {r} m | {straight:.2} |", s.name),
                }
            }
            Ok(ExitCode::SUCCESS)
        }
        Command::Generate { count, seed, out } => {
            let max = appraise_experiments::explore::MAX_PLANS;
            if count == 0 || count > max {
                bail!("--count: must be in 1..={max}, got {count}");
            }
            std::fs::create_dir_all(&out).with_context(|| format!("creating {}", out.display()))?;
            for p in generate_plan_set(count, seed) {
                let path = out.join(format!("{}.json", p.id));
                p.save_floor_plan(&path)
                    .with_context(|| format!("writing {}", path.display()))?;
            }
            println!("{count} plans in {}", out.display());
            Ok(ExitCode::SUCCESS)
        }
        Command::Check {
            files,
            robot_radius,
            resolution,
        } => {
            in_range(
                "--robot-radius",
                robot_radius,
                appraise_nav::MAX_ROBOT_RADIUS_M,
                "m",
            )?;
            check_resolution(resolution)?;
            let mut all_ok = true;
            for f in &files {
                all_ok &= check(f, robot_radius, resolution)?;
            }
            Ok(if all_ok {
                ExitCode::SUCCESS
            } else {
                ExitCode::from(1)
            })
        }
        Command::Render {
            file,
            out,
            resolution,
        } => {
            check_resolution(resolution)?;
            let svg = match out.extension().and_then(|e| e.to_str()) {
                Some("svg") => true,
                Some("png") => false,
                _ => bail!(
                    "--out {}: the picture is drawn as PNG or SVG: name it .png or .svg",
                    out.display()
                ),
            };
            let grid = load_map_file(&file, resolution)?;
            let name = file
                .file_stem()
                .and_then(|s| s.to_str())
                .unwrap_or("map")
                .to_string();
            let scene = Scene::new().truth(&grid).title(name);
            if svg {
                render_svg(&scene, &out)?;
            } else {
                render_png(&scene, &out)?;
            }
            println!("wrote {}", out.display());
            Ok(ExitCode::SUCCESS)
        }
        Command::Convert {
            input,
            output,
            resolution,
        } => {
            check_resolution(resolution)?;
            refuse_overwrite(&input, &output, "output")?;
            if is_yaml(&output) {
                let pgm = output.with_extension("pgm");
                refuse_overwrite(&input, &pgm, "the output's image")?;
            }
            if !is_yaml(&input) && !is_yaml(&output) {
                bail!(
                    "convert {} -> {}: one side must be a ROS map (.yaml/.yml), the other HouseExpo JSON",
                    input.display(),
                    output.display()
                );
            }
            let grid = load_map_file(&input, resolution)?;
            if is_yaml(&output) {
                save_ros_map(&grid, &output)
                    .with_context(|| format!("writing {}", output.display()))?;
            } else {
                let id = stem_of(&output)?;
                let plan = grid_to_plan(&grid, &id)
                    .with_context(|| format!("{}: converting to HouseExpo", input.display()))?;
                plan.save_floor_plan(&output)
                    .with_context(|| format!("writing {}", output.display()))?;
            }
            println!("wrote {}", output.display());
            Ok(ExitCode::SUCCESS)
        }
    }
}

/// Print one map's report; false if the free space is disconnected for the robot.
fn check(path: &Path, r: f64, resolution: f64) -> Result<bool> {
    let (grid, plan): (OccupancyGrid, Option<FloorPlan>) = if is_yaml(path) {
        (load_map_file(path, resolution)?, None)
    } else {
        let p = load_floor_plan(path)?;
        p.validate(&path.display().to_string())?;
        let g = p.rasterize(&RasterOptions {
            resolution,
            ..RasterOptions::default()
        })?;
        (g, Some(p))
    };
    let spec = grid.spec;
    let size = spec.size_m();
    let (free, unknown, occ) = grid.counts();
    let cs = ConfigSpace::new(&grid, r);
    let (labels, n) = cs.components();
    let mut sizes: BTreeMap<u32, usize> = BTreeMap::new();
    for l in labels.iter().filter(|l| **l > 0) {
        *sizes.entry(*l).or_default() += 1;
    }
    let largest = sizes.values().copied().max().unwrap_or(0);
    let cell_area = 1.0 / (spec.resolution * spec.resolution);
    println!("{}:", path.display());
    println!(
        "  size: {:.2} m x {:.2} m ({} x {} cells at {} cells/m)",
        size[0], size[1], spec.width, spec.height, spec.resolution
    );
    println!(
        "  cells: {free} free ({:.1} m^2), {occ} occupied, {unknown} unknown",
        free as f64 * cell_area
    );
    let mut ok = n == 1;
    if let Some(p) = &plan {
        let rooms = p.rooms();
        let mut cats: BTreeMap<&str, usize> = BTreeMap::new();
        for (c, _) in &rooms {
            *cats.entry(c.as_str()).or_default() += 1;
        }
        println!(
            "  plan `{}`: room_num {}, bbox {:.1} m^2, rooms: {}",
            p.id,
            p.room_num,
            p.bbox.area(),
            cats.iter()
                .map(|(c, k)| format!("{c} x{k}"))
                .collect::<Vec<_>>()
                .join(", ")
        );
        let centre = |b: &[f64; 4]| [(b[0] + b[2]) / 2.0, (b[1] + b[3]) / 2.0];
        let snapped: Vec<(String, Option<(usize, usize)>)> = rooms
            .iter()
            .map(|(c, b)| (c.clone(), cs.snap(centre(b))))
            .collect();
        if let Some((_, Some(first))) = snapped.first() {
            let reach = cs.flood_fill(*first);
            let unreached: Vec<&str> = snapped
                .iter()
                .filter(|(_, s)| !s.map(|(x, y)| reach[spec.index(x, y)]).unwrap_or(false))
                .map(|(c, _)| c.as_str())
                .collect();
            if unreached.is_empty() {
                println!(
                    "  rooms: all {} reachable from each other at radius {r} m",
                    rooms.len()
                );
            } else {
                ok = false;
                println!(
                    "  rooms: NOT reachable at radius {r} m from the first room: {}",
                    unreached.join(", ")
                );
            }
        }
    }
    println!(
        "  connectivity at radius {r} m: {n} component(s) of the configuration space, largest {:.1} m^2{}",
        largest as f64 * cell_area,
        if n == 1 { "" } else { " (disconnected)" }
    );
    println!("  {}", if ok { "ok" } else { "PROBLEM" });
    Ok(ok)
}

/// Trace the largest 4-connected free region of `grid` into a HouseExpo polygon: the region's
/// boundary shrunk by half a cell (vertices at the centres of boundary cells, so rasterising the
/// polygon with its boundary pixels free gives the region back), interior obstacles as holes
/// joined to the outer boundary by zero-width vertical slits through free cells.
fn grid_to_plan(grid: &OccupancyGrid, id: &str) -> Result<FloorPlan> {
    let spec = grid.spec;
    let (w, h) = (spec.width as i64, spec.height as i64);
    let free =
        |x: i64, y: i64| x >= 0 && y >= 0 && x < w && y < h && grid.is_free(x as usize, y as usize);
    // Largest 4-connected free component.
    let mut label = vec![0u32; spec.len()];
    let (mut best, mut best_size, mut n) = (0u32, 0usize, 0u32);
    for start in 0..spec.len() {
        let (sx, sy) = spec.cell_of_index(start);
        if label[start] != 0 || !free(sx as i64, sy as i64) {
            continue;
        }
        n += 1;
        let mut stack = vec![(sx as i64, sy as i64)];
        label[start] = n;
        let mut size = 0;
        while let Some((x, y)) = stack.pop() {
            size += 1;
            for (dx, dy) in [(1, 0), (-1, 0), (0, 1), (0, -1)] {
                let (nx, ny) = (x + dx, y + dy);
                if free(nx, ny) {
                    let i = spec.index(nx as usize, ny as usize);
                    if label[i] == 0 {
                        label[i] = n;
                        stack.push((nx, ny));
                    }
                }
            }
        }
        if size > best_size {
            (best, best_size) = (n, size);
        }
    }
    if best == 0 {
        bail!("the map has no free cell");
    }
    let inside = |x: i64, y: i64| {
        x >= 0 && y >= 0 && x < w && y < h && label[spec.index(x as usize, y as usize)] == best
    };
    // Directed boundary edges on the cell lattice, region on the left: corner (x, y) -> next.
    let mut next: BTreeMap<(i64, i64), Vec<(i64, i64)>> = BTreeMap::new();
    for y in 0..h {
        for x in 0..w {
            if !inside(x, y) {
                continue;
            }
            if !inside(x, y - 1) {
                next.entry((x, y)).or_default().push((x + 1, y));
            }
            if !inside(x + 1, y) {
                next.entry((x + 1, y)).or_default().push((x + 1, y + 1));
            }
            if !inside(x, y + 1) {
                next.entry((x + 1, y + 1)).or_default().push((x, y + 1));
            }
            if !inside(x - 1, y) {
                next.entry((x, y + 1)).or_default().push((x, y));
            }
        }
    }
    // Chain into loops (at a pinch vertex with two exits, turn left first: keeps loops simple).
    let mut loops: Vec<Vec<(i64, i64)>> = Vec::new();
    while let Some((&s, _)) = next.iter().find(|(_, v)| !v.is_empty()) {
        let mut lp = vec![s];
        let mut prev_dir: Option<(i64, i64)> = None;
        let mut cur = s;
        loop {
            let outs = next.get_mut(&cur).expect("boundary vertex");
            let pick = if outs.len() > 1 {
                let d = prev_dir.unwrap_or((1, 0));
                let left = (-d.1, d.0);
                outs.iter()
                    .position(|o| (o.0 - cur.0, o.1 - cur.1) == left)
                    .unwrap_or(0)
            } else {
                0
            };
            let nx = outs.swap_remove(pick);
            prev_dir = Some((nx.0 - cur.0, nx.1 - cur.1));
            cur = nx;
            if cur == s {
                break;
            }
            lp.push(cur);
        }
        loops.push(lp);
    }
    // Drop collinear vertices, then shrink by half a cell: vertex += (n_in + n_out) / 2 with the
    // left normals of the incoming and outgoing edges.
    let shrink = |lp: &[(i64, i64)]| -> Vec<[f64; 2]> {
        let m = lp.len();
        let dir = |a: (i64, i64), b: (i64, i64)| ((b.0 - a.0).signum(), (b.1 - a.1).signum());
        let corners: Vec<usize> = (0..m)
            .filter(|&i| dir(lp[(i + m - 1) % m], lp[i]) != dir(lp[i], lp[(i + 1) % m]))
            .collect();
        let k = corners.len();
        (0..k)
            .map(|j| {
                let (p, c, q) = (
                    lp[corners[(j + k - 1) % k]],
                    lp[corners[j]],
                    lp[corners[(j + 1) % k]],
                );
                let (din, dout) = (dir(p, c), dir(c, q));
                let nx = (-din.1 - dout.1) as f64 * 0.5;
                let ny = (din.0 + dout.0) as f64 * 0.5;
                let cell = spec.cell_size();
                [
                    spec.origin[0] + (c.0 as f64 + nx) * cell,
                    spec.origin[1] + (c.1 as f64 + ny) * cell,
                ]
            })
            .collect()
    };
    let area2 = |p: &[[f64; 2]]| -> f64 {
        (0..p.len())
            .map(|i| p[i][0] * p[(i + 1) % p.len()][1] - p[(i + 1) % p.len()][0] * p[i][1])
            .sum()
    };
    let mut shrunk: Vec<Vec<[f64; 2]>> = loops
        .iter()
        .map(|l| shrink(l))
        .filter(|l| l.len() >= 3)
        .collect();
    let outer_i = (0..shrunk.len())
        .max_by(|&a, &b| area2(&shrunk[a]).total_cmp(&area2(&shrunk[b])))
        .expect("a boundary loop");
    let mut poly = shrunk.swap_remove(outer_i);
    // Holes from the highest top down: a vertical slit up from the hole's top vertex to the
    // nearest edge of the polygon built so far (which holds every hole above).
    let top = |l: &[[f64; 2]]| {
        (0..l.len())
            .max_by(|&a, &b| {
                l[a][1]
                    .total_cmp(&l[b][1])
                    .then(l[b][0].total_cmp(&l[a][0]))
            })
            .unwrap_or(0)
    };
    shrunk.sort_by(|a, b| b[top(b)][1].total_cmp(&a[top(a)][1]));
    for hole in shrunk {
        let t = top(&hole);
        let tp = hole[t];
        let mut hit: Option<(usize, f64)> = None;
        for i in 0..poly.len() {
            let (a, b) = (poly[i], poly[(i + 1) % poly.len()]);
            let (lo, hi) = (a[0].min(b[0]), a[0].max(b[0]));
            if tp[0] < lo - 1e-9 || tp[0] > hi + 1e-9 || (a[1] - b[1]).abs() > 1e-9 {
                continue; // only horizontal edges spanning x
            }
            let y = a[1];
            if y > tp[1] + 1e-9 && hit.is_none_or(|(_, hy)| y < hy) {
                hit = Some((i, y));
            }
        }
        let Some((i, y)) = hit else {
            bail!("internal: no edge above hole at {tp:?}")
        };
        let h = [tp[0], y];
        let mut spliced: Vec<[f64; 2]> = poly[..=i].to_vec();
        spliced.push(h);
        spliced.extend(hole[t..].iter().chain(hole[..=t].iter()).copied());
        spliced.push(h);
        spliced.extend_from_slice(&poly[i + 1..]);
        poly = spliced;
    }
    let text = serde_json::json!({
        "id": id,
        "room_num": 0,
        "room_category": {},
        "verts": poly,
    })
    .to_string();
    Ok(FloorPlan::from_json_str(&text, id)?)
}
