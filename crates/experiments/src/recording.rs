//! Seeing every decision: the picture of one decision ([`decision_scene`]), animated replays of
//! a run ([`Replay`], an animated PNG with one frame a decision) and, with the cargo feature
//! `rerun`, Rerun recordings ([`Recorder`]; `RerunRecorder` in that build) with the belief map, the robot, every evaluated
//! mechanism's posterior samples and expected appraisals, the algorithms run, impasses and
//! decision times on one timeline step a decision.
//!
//! Both take the [`StepReport`] that [`appraise_nav::run_episode`] hands its observer after
//! each decision, so neither changes a run: a run without them does no extra work.

use anyhow::{Context, Result, bail};
use appraise_affect::Role;
use appraise_gridworld::{AnimatedPng, Raster, Scene, render_raster};
use appraise_nav::StepReport;
use std::path::{Path, PathBuf};

/// What a recording needs to know of a run beside its steps.
#[derive(Clone, Debug)]
pub struct RunLabel {
    /// A name unique within the recording, used as the Rerun entity path of the run
    /// (`V_shape/run003`, `plan-id/AR`).
    pub name: String,
    /// The robot's radius, metres.
    pub robot_radius: f64,
    /// The start.
    pub start: [f64; 2],
    /// The goal and the goal zone's radius, metres (goal seeking).
    pub goal: Option<([f64; 2], f64)>,
}

/// The names of the algorithms the decision ran, in order (`["A1", "A2"]`).
pub fn algorithm_names(r: &StepReport<'_>) -> Vec<&'static str> {
    r.decision
        .record
        .algorithms
        .iter()
        .map(|a| a.name())
        .collect()
}

/// The name of the mechanism the decision chose and the algorithms it ran, `"SR via A1 > A2"`.
pub fn decision_caption(r: &StepReport<'_>) -> String {
    format!(
        "{} via {}",
        r.decision.record.chosen,
        algorithm_names(r).join(" > ")
    )
}

/// The planned-state samples of the chosen mechanism, each from the decision's position.
pub fn chosen_samples(r: &StepReport<'_>) -> Vec<Vec<[f64; 2]>> {
    let Some(chosen) = r
        .decision
        .evaluations
        .iter()
        .find(|e| e.mechanism == r.decision.record.chosen)
    else {
        return Vec::new();
    };
    chosen
        .trajectories
        .iter()
        .map(|t| {
            std::iter::once(r.position)
                .chain(t.iter().map(|z| [z.x, z.y]))
                .collect()
        })
        .collect()
}

/// The picture of one decision: true and belief map, the trajectory so far, the chosen
/// mechanism's planned-state samples, the robot, start and goal, and `title`.
pub fn decision_scene<'a>(r: &StepReport<'a>, label: &RunLabel, title: String) -> Scene<'a> {
    let mut scene = Scene::new()
        .truth(r.world.truth())
        .belief(r.world.belief())
        .trajectory(r.world.trajectory())
        .planned(chosen_samples(r))
        .robot(r.world.position(), label.robot_radius)
        .start(label.start)
        .title(title);
    if let Some((g, radius)) = label.goal {
        scene = scene.goal(g, radius);
    }
    scene
}

/// An animated replay of one run being written: an APNG with one frame a decision, each
/// frame the [`decision_scene`] titled with the run, the step and the mechanism chosen.
///
/// The number of frames must be known before the first (APNG announces it): replays are made
/// by running a logged run again from its seed, so the step count is known from the first pass
/// or from `runs.jsonl`.
pub struct Replay {
    path: PathBuf,
    frames: u32,
    frame_ms: u16,
    pixels_per_metre: Option<f64>,
    writer: Option<AnimatedPng<std::io::BufWriter<std::fs::File>>>,
    failure: Option<anyhow::Error>,
}

impl Replay {
    /// A replay of `frames` decisions to be written to `path`, `frame_ms` milliseconds a frame,
    /// drawn at `pixels_per_metre` (the pictures' default when `None`).
    pub fn new(
        path: &Path,
        frames: usize,
        frame_ms: u16,
        pixels_per_metre: Option<f64>,
    ) -> Result<Self> {
        if frames == 0 {
            bail!(
                "{}: a replay of a run without decisions has no frame",
                path.display()
            );
        }
        let frames = u32::try_from(frames).context("too many frames")?;
        Ok(Replay {
            path: path.to_path_buf(),
            frames,
            frame_ms,
            pixels_per_metre,
            writer: None,
            failure: None,
        })
    }

    /// Draws the frame of one decision (the first error is kept for [`finish`](Self::finish)).
    pub fn step(&mut self, r: &StepReport<'_>, label: &RunLabel) {
        if self.failure.is_some() {
            return;
        }
        if let Err(e) = self.try_step(r, label) {
            self.failure = Some(e);
        }
    }

    fn try_step(&mut self, r: &StepReport<'_>, label: &RunLabel) -> Result<()> {
        let title = format!("{} step {}: {}", label.name, r.step, decision_caption(r));
        let mut scene = decision_scene(r, label, title);
        if let Some(ppm) = self.pixels_per_metre {
            scene = scene.pixels_per_metre(ppm);
        }
        let raster: Raster = render_raster(&scene)?;
        if self.writer.is_none() {
            if let Some(parent) = self.path.parent().filter(|p| !p.as_os_str().is_empty()) {
                std::fs::create_dir_all(parent)
                    .with_context(|| format!("creating {}", parent.display()))?;
            }
            self.writer = Some(AnimatedPng::create(
                &self.path,
                raster.width,
                raster.height,
                self.frames,
                self.frame_ms,
            )?);
        }
        if let Some(w) = self.writer.as_mut() {
            w.push(&raster)?;
        }
        Ok(())
    }

    /// Ends the file.
    pub fn finish(self) -> Result<()> {
        if let Some(e) = self.failure {
            return Err(e.context(format!("writing {}", self.path.display())));
        }
        match self.writer {
            Some(w) => w
                .finish()
                .with_context(|| format!("writing {}", self.path.display())),
            None => bail!("{}: no frame was drawn", self.path.display()),
        }
    }
}

/// Parses a `--ppm` value: pixels per metre, 1 ..= 200.
pub fn parse_ppm(s: &str) -> std::result::Result<f64, String> {
    let v: f64 = s.parse().map_err(|e| format!("{e}"))?;
    if !(v.is_finite() && (1.0..=200.0).contains(&v)) {
        return Err(format!("must be in 1 ..= 200 pixels per metre, got {s}"));
    }
    Ok(v)
}

/// The error for `--rerun` in a build without the feature.
pub fn rerun_not_built(flag: &str) -> anyhow::Error {
    anyhow::anyhow!(
        "{flag}: this binary was built without Rerun support; build it with `--features rerun` \
         (e.g. `cargo run --release --features rerun --bin goal-search -- --rerun run.rrd`)"
    )
}

/// A Rerun recording when this build has the feature, for binaries that take `--rerun FILE`
/// without knowing how they were built.
pub struct Recorder {
    #[cfg(feature = "rerun")]
    inner: RerunRecorder,
}

impl std::fmt::Debug for Recorder {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("Recorder")
    }
}

impl Recorder {
    /// The recording asked for by `flag` (`--rerun FILE`): `None` without a file, an error in a
    /// build without the feature.
    pub fn create(
        path: Option<&Path>,
        flag: &str,
        application: &'static str,
    ) -> Result<Option<Self>> {
        let Some(path) = path else {
            return Ok(None);
        };
        #[cfg(feature = "rerun")]
        {
            let _ = flag;
            Ok(Some(Recorder {
                inner: RerunRecorder::create(path, application)?,
            }))
        }
        #[cfg(not(feature = "rerun"))]
        {
            let _ = (path, application);
            Err(rerun_not_built(flag))
        }
    }

    /// Records one decision of run `label`.
    pub fn step(&self, label: &RunLabel, r: &StepReport<'_>) {
        #[cfg(feature = "rerun")]
        self.inner.step(label, r);
        #[cfg(not(feature = "rerun"))]
        let _ = (label, r);
    }

    /// Flushes the file; the first error met while recording, if any.
    pub fn finish(self) -> Result<()> {
        #[cfg(feature = "rerun")]
        return self.inner.finish();
        #[cfg(not(feature = "rerun"))]
        Ok(())
    }
}

/// Colour of a mechanism's samples, by its role (goal green, explore orange, backtracking
/// purple, constraint avoidance grey, AKS blue).
pub fn role_color(role: &Role) -> [u8; 3] {
    match role {
        Role::Goal => [30, 150, 60],
        Role::Explore => [230, 120, 20],
        Role::Backtrack(_) => [140, 50, 170],
        Role::ConstraintAvoidance => [120, 120, 120],
        Role::ActiveKnowledgeSearch => [30, 90, 200],
    }
}

#[cfg(feature = "rerun")]
pub use rerun_recorder::RerunRecorder;

#[cfg(feature = "rerun")]
mod rerun_recorder {
    use super::{RunLabel, role_color};
    use anyhow::{Context, Result};
    use appraise_affect::Role;
    use appraise_gridworld::OccupancyGrid;
    use appraise_nav::StepReport;
    use std::collections::HashSet;
    use std::path::Path;
    use std::sync::Mutex;

    /// A Rerun recording (`.rrd`) written as the runs go: one timeline step (`decision`) a
    /// decision, every run under its own entity path ([`RunLabel::name`]).
    ///
    /// Per run and decision:
    /// - `RUN/map/truth` (once) and `RUN/map/belief`: the maps as images (unknown grey, free
    ///   white, wall black), one pixel a cell; everything under `RUN/map` is drawn in those
    ///   pixel coordinates;
    /// - `RUN/map/robot`, `RUN/map/trajectory`, `RUN/map/goal`, `RUN/map/start`;
    /// - `RUN/map/mechanisms/NAME`: the posterior samples of the planned states of every
    ///   evaluated mechanism, as paths from the robot, coloured by role;
    ///   `RUN/appraisals/NAME/{progress, information_gain, constraint, accumulated_constraints,
    ///   desirability}`: its expected appraisals;
    /// - `RUN/map/targets`: the targets of the backtracking mechanisms (A3), joined to the robot;
    /// - `RUN/algorithm`: the last algorithm run (1, 2, 3; 0 for AKS) and `RUN/log`: a text line
    ///   with the algorithms, the chosen mechanism and the impasses (at warning level when an
    ///   impasse fired); `RUN/impasses`: the number of impasses;
    /// - `RUN/decision_ms`: the decision's wall time.
    ///
    /// Rerun's file sink writes in the background and flushes on drop, so a killed run leaves a
    /// file that ends at its last flushed decision.
    pub struct RerunRecorder {
        rec: rerun::RecordingStream,
        started: Mutex<HashSet<String>>,
        mechanisms: Mutex<std::collections::HashMap<String, HashSet<String>>>,
        failure: Mutex<Option<String>>,
    }

    /// The map as a PNG, one pixel a cell, north up. The true map is drawn light (walls grey);
    /// the belief map opaque where known (free white, walls black) and transparent where
    /// unknown, so the truth shows through what the robot has not seen, as in the pictures.
    fn map_png(grid: &OccupancyGrid, belief: bool) -> Result<Vec<u8>> {
        let (w, h) = (grid.spec.width, grid.spec.height);
        let mut rgba = Vec::with_capacity(w * h * 4);
        for row in (0..h).rev() {
            for ix in 0..w {
                let v = grid.get(ix, row);
                let c: [u8; 4] = match (belief, v >= 0.75, v <= 0.25) {
                    (true, true, _) => [20, 20, 20, 255],
                    (true, _, true) => [255, 255, 255, 255],
                    (true, _, _) => [0, 0, 0, 0],
                    (false, true, _) => [140, 140, 150, 255],
                    (false, _, _) => [214, 218, 230, 255],
                };
                rgba.extend_from_slice(&c);
            }
        }
        let mut out = Vec::new();
        let mut enc = png::Encoder::new(&mut out, w as u32, h as u32);
        enc.set_color(png::ColorType::Rgba);
        enc.set_depth(png::BitDepth::Eight);
        let mut wr = enc.write_header()?;
        wr.write_image_data(&rgba)?;
        wr.finish()?;
        Ok(out)
    }

    /// The layout of the viewer for the first run recorded: its map beside its appraisals,
    /// algorithm and impasse tracks, decision times and log (other runs: the blueprint panel's
    /// "add view", or `rerun` with its own heuristics after "reset blueprint").
    fn send_blueprint(rec: &rerun::RecordingStream, run: &str) -> Result<()> {
        use rerun::blueprint::{
            Blueprint, BlueprintActivation, Horizontal, Spatial2DView, TextLogView, TimeSeriesView,
            Vertical,
        };
        let right = Vertical::new([
            TimeSeriesView::new("expected appraisals")
                .with_origin(format!("/{run}/appraisals"))
                .into(),
            TimeSeriesView::new("algorithm (1-3), impasses")
                .with_contents([format!("+ /{run}/algorithm"), format!("+ /{run}/impasses")])
                .into(),
            TimeSeriesView::new("decision ms")
                .with_origin(format!("/{run}/decision_ms"))
                .into(),
            TextLogView::new("decisions")
                .with_origin(format!("/{run}/log"))
                .into(),
        ]);
        let root = Horizontal::new([
            Spatial2DView::new(format!("{run}: map"))
                .with_origin(format!("/{run}/map"))
                .into(),
            right.into(),
        ])
        .with_column_shares([0.6, 0.4]);
        Blueprint::new(root)
            .with_auto_views(false)
            .send(rec, BlueprintActivation::default())
            .context("sending the viewer layout")?;
        Ok(())
    }

    /// Metres to the map images' pixel coordinates (x right, y down).
    struct Pixels {
        origin: [f64; 2],
        resolution: f64,
        height: f64,
    }

    impl Pixels {
        fn of(grid: &OccupancyGrid) -> Self {
            Pixels {
                origin: grid.spec.origin,
                resolution: grid.spec.resolution,
                height: grid.spec.height as f64,
            }
        }
        fn at(&self, p: [f64; 2]) -> [f32; 2] {
            [
                ((p[0] - self.origin[0]) * self.resolution) as f32,
                (self.height - (p[1] - self.origin[1]) * self.resolution) as f32,
            ]
        }
        fn len(&self, metres: f64) -> f32 {
            (metres * self.resolution) as f32
        }
    }

    impl RerunRecorder {
        /// Creates the recording file `path` (application id `application`).
        pub fn create(path: &Path, application: &'static str) -> Result<Self> {
            let rec = rerun::RecordingStreamBuilder::new(application)
                .save(path)
                .with_context(|| format!("creating the Rerun recording {}", path.display()))?;
            Ok(RerunRecorder {
                rec,
                started: Mutex::new(HashSet::new()),
                mechanisms: Mutex::new(std::collections::HashMap::new()),
                failure: Mutex::new(None),
            })
        }

        /// Records one decision of run `label` (the first error is kept for
        /// [`finish`](Self::finish)).
        pub fn step(&self, label: &RunLabel, r: &StepReport<'_>) {
            if let Err(e) = self.try_step(label, r) {
                let mut f = self.failure.lock().unwrap_or_else(|p| p.into_inner());
                f.get_or_insert_with(|| format!("{e:#}"));
            }
        }

        fn try_step(&self, label: &RunLabel, r: &StepReport<'_>) -> Result<()> {
            let rec = &self.rec;
            let run = &label.name;
            let px = Pixels::of(r.world.truth());
            let first = self
                .started
                .lock()
                .unwrap_or_else(|p| p.into_inner())
                .insert(run.clone());
            if first {
                if self.started.lock().unwrap_or_else(|p| p.into_inner()).len() == 1 {
                    send_blueprint(rec, run)?;
                }
                rec.log_static(
                    format!("{run}/map/truth"),
                    &rerun::EncodedImage::from_file_contents(map_png(r.world.truth(), false)?)
                        .with_draw_order(-20.0),
                )?;
                rec.log_static(
                    format!("{run}/map/start"),
                    &rerun::Points2D::new([px.at(label.start)])
                        .with_radii([rerun::Radius::new_ui_points(5.0)])
                        .with_colors([rerun::Color::from_rgb(200, 30, 40)])
                        .with_labels(["start"]),
                )?;
                if let Some((g, radius)) = label.goal {
                    rec.log_static(
                        format!("{run}/map/goal"),
                        &rerun::Points2D::new([px.at(g)])
                            .with_radii([px.len(radius)])
                            .with_colors([rerun::Color::from_unmultiplied_rgba(20, 160, 60, 110)])
                            .with_labels(["goal"]),
                    )?;
                }
            }
            rec.set_time_sequence("decision", r.step as i64);
            rec.log(
                format!("{run}/map/belief"),
                &rerun::EncodedImage::from_file_contents(map_png(r.world.belief(), true)?)
                    .with_draw_order(-10.0),
            )?;
            rec.log(
                format!("{run}/map/robot"),
                &rerun::Points2D::new([px.at(r.world.position())])
                    .with_radii([px.len(label.robot_radius)])
                    .with_colors([rerun::Color::from_unmultiplied_rgba(30, 80, 220, 160)]),
            )?;
            let trajectory: Vec<[f32; 2]> =
                r.world.trajectory().iter().map(|&p| px.at(p)).collect();
            rec.log(
                format!("{run}/map/trajectory"),
                &rerun::LineStrips2D::new([trajectory])
                    .with_colors([rerun::Color::from_rgb(30, 60, 160)])
                    .with_radii([rerun::Radius::new_ui_points(1.5)]),
            )?;
            let record = &r.decision.record;
            let mut targets = Vec::new();
            for (m, e) in record.mechanisms.iter().zip(&r.decision.evaluations) {
                let [cr, cg, cb] = role_color(&m.role);
                let paths: Vec<Vec<[f32; 2]>> = e
                    .trajectories
                    .iter()
                    .map(|t| {
                        std::iter::once(px.at(r.position))
                            .chain(t.iter().map(|z| px.at([z.x, z.y])))
                            .collect()
                    })
                    .collect();
                let chosen = m.name == record.chosen;
                rec.log(
                    format!("{run}/map/mechanisms/{}", m.name),
                    &rerun::LineStrips2D::new(paths)
                        .with_colors([rerun::Color::from_unmultiplied_rgba(
                            cr,
                            cg,
                            cb,
                            if chosen { 200 } else { 70 },
                        )])
                        .with_radii([rerun::Radius::new_ui_points(if chosen { 1.2 } else { 0.6 })]),
                )?;
                let a = &m.expected;
                for (name, v) in [
                    ("progress", a.progress),
                    ("information_gain", a.information_gain),
                    ("constraint", a.constraint),
                    ("accumulated_constraints", a.accumulated_constraints),
                    ("desirability", a.desirability),
                ] {
                    rec.log(
                        format!("{run}/appraisals/{}/{name}", m.name),
                        &rerun::Scalars::new([v]),
                    )?;
                }
                if let (Role::Backtrack(_), Some(t)) = (&m.role, &m.target)
                    && t.mean.len() >= 2
                {
                    targets.push(vec![px.at(r.position), px.at([t.mean[0], t.mean[1]])]);
                }
            }
            // A mechanism drawn at an earlier decision but not evaluated now is cleared, so
            // the map shows this decision's posteriors only.
            let now: HashSet<String> = record.mechanisms.iter().map(|m| m.name.clone()).collect();
            let stale: Vec<String> = {
                let mut seen = self.mechanisms.lock().unwrap_or_else(|p| p.into_inner());
                let names = seen.entry(run.clone()).or_default();
                let stale = names.difference(&now).cloned().collect();
                names.extend(now.iter().cloned());
                stale
            };
            for name in stale {
                rec.log(
                    format!("{run}/map/mechanisms/{name}"),
                    &rerun::Clear::flat(),
                )?;
            }
            if targets.is_empty() {
                rec.log(format!("{run}/map/targets"), &rerun::Clear::flat())?;
            } else {
                rec.log(
                    format!("{run}/map/targets"),
                    &rerun::LineStrips2D::new(targets)
                        .with_colors([rerun::Color::from_rgb(140, 50, 170)])
                        .with_radii([rerun::Radius::new_ui_points(1.0)]),
                )?;
            }
            let last = record
                .algorithms
                .last()
                .map(|a| match a.name() {
                    "A1" => 1.0,
                    "A2" => 2.0,
                    "A3" => 3.0,
                    _ => 0.0,
                })
                .unwrap_or(0.0);
            rec.log(format!("{run}/algorithm"), &rerun::Scalars::new([last]))?;
            rec.log(
                format!("{run}/impasses"),
                &rerun::Scalars::new([record.impasses.len() as f64]),
            )?;
            let impasses: Vec<String> = record
                .impasses
                .iter()
                .map(|i| format!("{:?} in {}", i.impasse, i.algorithm.name()))
                .collect();
            let mut line = format!("step {}: {}", r.step, super::decision_caption(r));
            if record.fallback {
                line.push_str(" (fallback)");
            }
            if !impasses.is_empty() {
                line.push_str(&format!("; impasse: {}", impasses.join(", ")));
            }
            if r.collided {
                line.push_str("; collided");
            }
            let level = if impasses.is_empty() {
                rerun::TextLogLevel::INFO
            } else {
                rerun::TextLogLevel::WARN
            };
            rec.log(
                format!("{run}/log"),
                &rerun::TextLog::new(line).with_level(level),
            )?;
            rec.log(
                format!("{run}/decision_ms"),
                &rerun::Scalars::new([r.decision_time.as_secs_f64() * 1e3]),
            )?;
            Ok(())
        }

        /// Flushes the file; the first error met while recording, if any.
        pub fn finish(self) -> Result<()> {
            self.rec
                .flush_blocking()
                .map_err(|e| anyhow::anyhow!("flushing the Rerun recording: {e}"))?;
            match self.failure.into_inner().unwrap_or_else(|p| p.into_inner()) {
                Some(e) => Err(anyhow::anyhow!("recording: {e}")),
                None => Ok(()),
            }
        }
    }
}
