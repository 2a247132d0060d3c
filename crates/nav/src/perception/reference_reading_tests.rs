use super::*;
use crate::{NavSettings, planning_model, progress_memory};
use appraise_gridworld::{FREE, GridSpec, OCCUPIED, UNKNOWN};
use appraise_idiom::{PlanningModel, stream_rng};

/// A free 4 m x 1 m strip with a known wall column at x in [2, 2.04).
fn strip() -> OccupancyGrid {
    let spec = GridSpec {
        width: 100,
        height: 25,
        resolution: 25.0,
        origin: [0.0, 0.0],
    };
    let mut g = OccupancyGrid::filled(spec, FREE);
    for iy in 0..25 {
        g.set(50, iy, OCCUPIED);
    }
    g
}

fn lidar(g: &OccupancyGrid, reading: BeamReading) -> LidarPerception<'_> {
    let s = NavSettings::paper_goal_seeking();
    LidarPerception::new(g, 360, s.range_likelihood(), s.indicator()).with_reading(reading)
}

const EAST: u16 = 0;

/// A free grid of `spec` with `boxes` rectangles, each of sides below `max_side` cells and
/// of one of `values`, placed by draws from `pick`.
fn with_boxes(
    spec: GridSpec,
    mut pick: DecisionRng,
    boxes: usize,
    max_side: usize,
    values: &[f32],
) -> OccupancyGrid {
    use rand::RngExt;
    let mut g = OccupancyGrid::filled(spec, FREE);
    for _ in 0..boxes {
        let (cx, cy) = (
            pick.random_range(0..spec.width),
            pick.random_range(0..spec.height),
        );
        let (w, h) = (
            pick.random_range(1..max_side),
            pick.random_range(1..max_side),
        );
        let v = values[pick.random_range(0..values.len())];
        for iy in cy..(cy + h).min(spec.height) {
            for ix in cx..(cx + w).min(spec.width) {
                g.set(ix, iy, v);
            }
        }
    }
    g
}

/// Corrections 6: the hit is where the beam enters the wall cell (x = 2.00), not its centre
/// (x = 2.02).
#[test]
fn distance_to_cell_entry_measures_to_where_the_beam_enters() {
    let g = strip();
    let from = SVector::<f64, 2>::new(1.0, 0.5);
    let mut rng = stream_rng(1, 0);
    let centre = lidar(&g, BeamReading::default()).sample_memory(&EAST, &from, &mut rng);
    let entry = lidar(
        &g,
        BeamReading {
            distance_to_cell_entry: true,
            ..BeamReading::default()
        },
    )
    .sample_memory(&EAST, &from, &mut rng);
    assert!((centre.unwrap()[0] - 2.02).abs() < 1e-9, "{centre:?}");
    assert!((entry.unwrap()[0] - 2.0).abs() < 1e-9, "{entry:?}");
}

/// Corrections 11: with walls at 0.99 a map sample passes a known wall about 1 % of the
/// time; at 1 never.
#[test]
fn wall_belief_below_one_lets_map_samples_pass_known_walls() {
    let g = strip();
    let from = SVector::<f64, 2>::new(1.0, 0.5);
    let passes = |wall_belief: f64| {
        let p = lidar(
            &g,
            BeamReading {
                wall_belief,
                ..BeamReading::default()
            },
        );
        let mut rng = stream_rng(2, 0);
        (0..20_000)
            .filter(|_| {
                p.sample_memory(&EAST, &from, &mut rng)
                    .is_none_or(|h| h[0] > 2.04)
            })
            .count()
    };
    assert_eq!(passes(1.0), 0);
    let n = passes(0.99);
    assert!((120..280).contains(&n), "{n} of 20000");
}

/// Corrections 2: under the hit model alone a reading far from the sampled distance costs
/// hundreds of nats; the mixture floors it near log(P_rand / range).
#[test]
fn information_hit_only_drops_the_random_floor() {
    let g = strip();
    let from = SVector::<f64, 2>::new(1.0, 0.5);
    let memory = Some([2.02, 0.5]);
    let mixture = lidar(&g, BeamReading::default());
    let hit_only = lidar(
        &g,
        BeamReading {
            information_hit_only: true,
            ..BeamReading::default()
        },
    );
    let l_mix: f64 = mixture.reading_log_likelihood(3.5, &EAST, &memory, &from);
    let l_hit: f64 = hit_only.reading_log_likelihood(3.5, &EAST, &memory, &from);
    assert!(l_mix > -14.0, "{l_mix}");
    assert!(l_hit < -100.0, "{l_hit}");
    // Near the sampled distance the two agree (the hit term dominates the mixture).
    let near_mix: f64 = mixture.reading_log_likelihood(1.0, &EAST, &memory, &from);
    let near_hit: f64 = hit_only.reading_log_likelihood(1.0, &EAST, &memory, &from);
    assert!((near_mix - near_hit).abs() < 1e-3);
}

/// The likelihoods of several readings against one memory sample (the distance and the
/// normaliser computed once) are those of one reading at a time, to the last bit, with the
/// mixture and under the hit model alone, for a hit and for no hit within range.
#[test]
fn readings_against_one_memory_sample_are_each_reading_alone() {
    use appraise_idiom::{Grad, GradExt};
    let g = strip();
    let from = SVector::<Grad<2>, 2>::new(Grad::variable(1.0, 0), Grad::variable(0.5, 1));
    let readings = [0.0, 0.4, 0.98, 1.0, 1.03, 2.5, 3.99];
    for hit_only in [false, true] {
        let p = lidar(
            &g,
            BeamReading {
                information_hit_only: hit_only,
                ..BeamReading::default()
            },
        );
        for memory in [Some([2.02, 0.5]), Some([1.3, 0.9]), None] {
            let mut together = Vec::new();
            p.reading_log_likelihoods(&readings, &EAST, &memory, &from, &mut together);
            assert_eq!(together.len(), readings.len());
            for (&r, t) in readings.iter().zip(&together) {
                let alone = p.reading_log_likelihood(r, &EAST, &memory, &from);
                assert_eq!(t.re.to_bits(), alone.re.to_bits(), "{memory:?} r {r}");
                for (a, b) in t.gradient().iter().zip(alone.gradient()) {
                    assert_eq!((a + 0.0).to_bits(), (b + 0.0).to_bits(), "{memory:?} r {r}");
                }
            }
        }
    }
}

/// A beam that meets only cells the map is certain of gives one sample, repeated and
/// flagged, without a random draw; a beam through uncertain cells gives what as many single
/// samples would, and leaves the random stream where they would.
#[test]
fn memory_samples_of_a_certain_beam_are_one_sample_repeated() {
    use rand::RngExt;
    let mut g = strip();
    let from = SVector::<f64, 2>::new(1.0, 0.5);
    let certain = lidar(&g, BeamReading::default());
    let mut rng = stream_rng(3, 0);
    let mut out = Vec::new();
    assert!(certain.sample_memories(&EAST, &from, 3, &mut rng, &mut out));
    assert_eq!(out, vec![Some([2.02, 0.5]); 3]);
    assert_eq!(rng.random::<u64>(), stream_rng(3, 0).random::<u64>());
    // Under a wall belief below 1 even the known wall is a draw.
    let doubtful = lidar(
        &g,
        BeamReading {
            wall_belief: 0.99,
            ..BeamReading::default()
        },
    );
    out.clear();
    assert!(!doubtful.sample_memories(&EAST, &from, 3, &mut rng, &mut out));
    // Uncertain cells in front of the wall.
    for ix in 30..50 {
        g.set(ix, 12, 0.5);
    }
    let uncertain = lidar(&g, BeamReading::default());
    for seed in 0..50 {
        let (mut a, mut b) = (stream_rng(seed, 1), stream_rng(seed, 1));
        out.clear();
        assert!(!uncertain.sample_memories(&EAST, &from, 3, &mut a, &mut out));
        let single: Vec<_> = (0..3)
            .map(|_| uncertain.sample_memory(&EAST, &from, &mut b))
            .collect();
        assert_eq!(out, single, "seed {seed}");
        assert_eq!(a.random::<u64>(), b.random::<u64>(), "seed {seed}");
    }
}

/// The further memory samples of a beam, drawn at from the cells the first one met, are the
/// samples that walking the beam each time gives, with the random stream left in the same
/// place: over maps of many faint cells (so that samples pass more than the 32 listed cells
/// and walk on), uncertain walls, the plain and the skipping traversal, hits at cell
/// centres and cell entries, and 2 to 6 samples.
#[test]
fn memory_samples_drawn_from_the_first_ones_cells_are_walked_samples() {
    use rand::RngExt;
    let spec = GridSpec {
        width: 120,
        height: 120,
        resolution: 25.0,
        origin: [0.0, 0.0],
    };
    let mut shared = (0usize, 0usize, 0usize); // samples, distinct from the first, walked on
    for map in 0..6u64 {
        let g = with_boxes(
            spec,
            stream_rng(map, 99),
            40,
            30,
            &[OCCUPIED, UNKNOWN, 0.02, 0.05, 0.3, FREE],
        );
        for (k, reading) in [
            BeamReading::default(),
            BeamReading {
                wall_belief: 0.9,
                distance_to_cell_entry: true,
                ..BeamReading::default()
            },
        ]
        .into_iter()
        .enumerate()
        {
            for focus in [None, Some(([2.4, 2.4], 6.0))] {
                let lidar = lidar(&g, reading).with_focus(focus);
                for case in 0..120u64 {
                    let mut at = stream_rng(map * 1000 + case, 7);
                    let from = SVector::<f64, 2>::new(
                        at.random_range(0.2..4.6),
                        at.random_range(0.2..4.6),
                    );
                    let beam = at.random_range(0..360u16);
                    let count = at.random_range(2..7usize);
                    let seed = map * 10_000 + case * 10 + k as u64;
                    let (mut a, mut b) = (stream_rng(seed, 1), stream_rng(seed, 1));
                    let mut out = Vec::new();
                    let once = lidar.sample_memories(&beam, &from, count, &mut a, &mut out);
                    let (first, drew) = lidar.sample_memory_drawing(&beam, &from, 4.0, &mut b);
                    let mut walked = vec![first];
                    walked.extend((1..count).map(|_| lidar.sample_memory(&beam, &from, &mut b)));
                    assert_eq!(out, walked, "map {map} case {case} reading {k} {focus:?}");
                    assert_eq!(once, !drew);
                    assert_eq!(
                        a.random::<u64>(),
                        b.random::<u64>(),
                        "map {map} case {case}"
                    );
                    shared.0 += count - 1;
                    shared.1 += walked[1..].iter().filter(|&&w| w != first).count();
                    let d = |m: &Option<[f64; 2]>| {
                        m.map_or(f64::INFINITY, |h| (h[0] - from.x).hypot(h[1] - from.y))
                    };
                    shared.2 += walked[1..].iter().filter(|w| d(w) > d(&first)).count();
                }
            }
        }
    }
    // The cases reach every branch: samples that differ from the first, and samples that
    // pass the first one's hit (or its 32 listed cells) and walk on.
    assert!(shared.1 > 200 && shared.2 > 100, "{shared:?}");
}

/// A constraint's map sample from a state whose cell's free distance covers the reach is
/// `None` without a walk (`reach_is_known_free`): the sample and the random state are the
/// walk's, over states near walls, unknown and faint cells and far from them, and reaches
/// from 0.3 to 1.5 m.
#[test]
fn constraint_samples_far_from_the_unknown_are_the_walks() {
    use rand::RngExt;
    let spec = GridSpec {
        width: 200,
        height: 200,
        resolution: 25.0,
        origin: [0.0, 0.0],
    };
    let g = with_boxes(spec, stream_rng(3, 99), 12, 20, &[OCCUPIED, UNKNOWN, 0.05]);
    let mut fired = (0usize, 0usize);
    for case in 0..3000u64 {
        let mut at = stream_rng(case, 7);
        let reach = at.random_range(0.3..1.5);
        let reading = BeamReading {
            constraint_reach: Some(reach),
            ..BeamReading::default()
        };
        let lidar = lidar(&g, reading).with_focus(Some(([4.0, 4.0], 4.0)));
        let from = SVector::<f64, 2>::new(at.random_range(0.1..7.9), at.random_range(0.1..7.9));
        let free = lidar.reach_is_known_free(&from, reach);
        if free {
            fired.0 += 1;
        } else {
            fired.1 += 1;
        }
        let (mut a, mut b) = (stream_rng(case, 1), stream_rng(case, 1));
        for _ in 0..8 {
            let beam = at.random_range(0..360u16);
            let sample = lidar.sample_constraint_memory(&beam, &from, &mut a);
            let (walked, _) = lidar.sample_memory_drawing(&beam, &from, reach, &mut b);
            assert_eq!(sample, walked, "case {case} beam {beam}");
            if free {
                assert_eq!(sample, None, "case {case}");
            }
        }
        assert_eq!(a.random::<u64>(), b.random::<u64>(), "case {case}");
    }
    assert!(fired.0 > 300 && fired.1 > 300, "{fired:?}");
}

/// `lidar.truncate_constraint_beams`: a constraint's map sample stops at the constraint
/// reach, so a wall past it is not found; the constraint indicator of the readings is the
/// same (exactly 1) either way, reading by reading; a wall within the reach is found.
#[test]
fn truncated_constraint_beams_give_the_same_indicator() {
    use rand::RngExt;
    let g = strip();
    let mut settings = NavSettings::paper_goal_seeking();
    settings.lidar.truncate_constraint_beams = true;
    let reach = settings.constraint_reach();
    assert!(
        (reach - (0.35 + 37.0 / 500.0 + 0.9)).abs() < 1e-12,
        "{reach}"
    );
    let truncated = lidar(&g, settings.beam_reading());
    let full = lidar(&g, BeamReading::default());
    let far = SVector::<f64, 2>::new(0.5, 0.5);
    let near = SVector::<f64, 2>::new(1.0, 0.5);
    let mut rng = stream_rng(5, 0);
    assert_eq!(
        truncated.sample_constraint_memory(&EAST, &far, &mut rng),
        None
    );
    assert_eq!(
        full.sample_constraint_memory(&EAST, &far, &mut rng),
        Some([2.02, 0.5])
    );
    assert_eq!(
        truncated.sample_constraint_memory(&EAST, &near, &mut rng),
        Some([2.02, 0.5])
    );
    // The full map sample is still what the information gain reads.
    assert_eq!(
        truncated.sample_memory(&EAST, &far, &mut rng),
        Some([2.02, 0.5])
    );
    for seed in 0..3000 {
        let seed = stream_rng(seed, 2).random::<u64>();
        let mut a = stream_rng(seed, 0);
        let mut b = stream_rng(seed, 0);
        let ra: f64 = truncated.sample_reading(&EAST, &None, &far, &mut a);
        let rb: f64 = full.sample_reading(&EAST, &Some([2.02, 0.5]), &far, &mut b);
        let (ia, ib): (f64, f64) = (
            truncated.constraint_indicator(ra),
            full.constraint_indicator(rb),
        );
        assert_eq!(ia.to_bits(), ib.to_bits(), "seed {seed}: {ra} {rb}");
    }
}

/// `lidar.constraint_reach_sd`: the reach is `d_min + 37 / P_z_C_scale + k σ_hit`; a wall
/// between the reaches at 6 and 9 standard deviations is found at 9 only, one nearer at
/// both, and a hit reading `k` standard deviations short of either reach (a share `Φ(−k)`
/// of the readings from a wall there) still gives the indicator exactly 1.
#[test]
fn a_shorter_constraint_reach_misses_only_walls_past_it() {
    let g = strip();
    let mut settings = NavSettings::paper_goal_seeking();
    settings.lidar.truncate_constraint_beams = true;
    let nine = settings.clone();
    settings.lidar.constraint_reach_sd = 6.0;
    let six = settings;
    assert_eq!(nine.lidar.constraint_reach_sd, 9.0, "the default");
    let (r9, r6) = (nine.constraint_reach(), six.constraint_reach());
    assert!((r9 - r6 - 0.3).abs() < 1e-12, "{r9} {r6}");
    let (long, short) = (
        lidar(&g, nine.beam_reading()),
        lidar(&g, six.beam_reading()),
    );
    let mut rng = stream_rng(5, 0);
    // The wall's cell starts at x = 2.0: 1.15 m ahead of x = 0.85, between the reaches
    // (1.024 and 1.324 m); 0.6 m ahead of x = 1.4, within both.
    let between = SVector::<f64, 2>::new(0.85, 0.5);
    let within = SVector::<f64, 2>::new(1.4, 0.5);
    assert_eq!(
        long.sample_constraint_memory(&EAST, &between, &mut rng),
        Some([2.02, 0.5])
    );
    assert_eq!(
        short.sample_constraint_memory(&EAST, &between, &mut rng),
        None
    );
    for l in [&long, &short] {
        assert_eq!(
            l.sample_constraint_memory(&EAST, &within, &mut rng),
            Some([2.02, 0.5])
        );
    }
    let sigma = six.lidar.sigma_hit;
    for (s, reach) in [(&nine, r9), (&six, r6)] {
        let k = s.lidar.constraint_reach_sd;
        let i = short.constraint_indicator(reach - k * sigma);
        assert_eq!(i, 1.0, "k {k}");
        // ... and the slope starts within a standard deviation below that.
        assert!(
            short.constraint_indicator(reach - (k + 1.0) * sigma) < 1.0,
            "k {k}"
        );
    }
}

/// `lidar.certain_constraint_readings`: from a state, with the same random state, the
/// indicator of a beam that meets nothing is the one the full reading gives, to the bit,
/// whenever the mixture picks a random reading (the same draws then follow), and 1 (as the
/// full reading's) otherwise, values and derivatives; a memory sample near enough for a
/// hit reading to matter, and a beam model whose hit readings can reach the indicator's
/// slope, are read in full, with the same draws.
#[test]
fn certain_constraint_readings_give_the_same_indicators() {
    use appraise_idiom::{Grad, GradExt};
    use rand::RngExt;
    let g = strip();
    let mut settings = NavSettings::paper_goal_seeking();
    // A random reading every third draw, so both branches are met often.
    settings.lidar.p_hit = 0.7;
    settings.lidar.p_rand = 0.3;
    let with = |s: &NavSettings, on: bool| {
        let reading = BeamReading {
            certain_constraint_readings: on,
            ..BeamReading::default()
        };
        LidarPerception::new(&g, 360, s.range_likelihood(), s.indicator()).with_reading(reading)
    };
    let (short, full) = (with(&settings, true), with(&settings, false));
    let at = SVector::<f64, 2>::new(0.5, 0.5);
    let dual = SVector::<Grad<2>, 2>::new(Grad::variable(0.5, 0), Grad::variable(0.5, 1));
    let (mut random, mut below_one) = (0, 0);
    for seed in 0..4000 {
        let seed = stream_rng(seed, 3).random::<u64>();
        let (mut a, mut b) = (stream_rng(seed, 0), stream_rng(seed, 0));
        let ia: f64 = short.sample_constraint_indicator(&EAST, &None, &at, &mut a);
        let ib: f64 = full.sample_constraint_indicator(&EAST, &None, &at, &mut b);
        assert_eq!(ia.to_bits(), ib.to_bits(), "seed {seed}");
        // The random branch was taken exactly when the two streams are in step after it.
        if a.random::<u64>() == b.random::<u64>() {
            random += 1;
        }
        below_one += usize::from(ia < 1.0);
        let (mut a, mut b) = (stream_rng(seed, 0), stream_rng(seed, 0));
        let da = short.sample_constraint_indicator(&EAST, &None, &dual, &mut a);
        let db = full.sample_constraint_indicator(&EAST, &None, &dual, &mut b);
        assert_eq!(da.value().to_bits(), db.value().to_bits(), "seed {seed}");
        assert_eq!(da.gradient(), db.gradient(), "seed {seed}");
        // Near a wall the reading is drawn in full: the same value and draws.
        let wall = Some([0.6, 0.5]);
        let (mut a, mut b) = (stream_rng(seed, 1), stream_rng(seed, 1));
        let wa: f64 = short.sample_constraint_indicator(&EAST, &wall, &at, &mut a);
        let wb: f64 = full.sample_constraint_indicator(&EAST, &wall, &at, &mut b);
        assert_eq!(wa.to_bits(), wb.to_bits(), "seed {seed}");
        assert_eq!(a.random::<u64>(), b.random::<u64>(), "seed {seed}");
    }
    // Both branches were met; random readings below the reach of the indicator's slope give
    // values below 1.
    assert!((900..1500).contains(&random), "{random}");
    assert!(below_one > 50, "{below_one}");
    // A lidar range of 1 m: a hit reading from the range can fall to 1 − 1.4 m, within the
    // indicator's slope, so every reading is drawn in full.
    settings.lidar.range = 1.0;
    let (short, full) = (with(&settings, true), with(&settings, false));
    for seed in 0..200 {
        let (mut a, mut b) = (stream_rng(seed, 4), stream_rng(seed, 4));
        let ia: f64 = short.sample_constraint_indicator(&EAST, &None, &at, &mut a);
        let ib: f64 = full.sample_constraint_indicator(&EAST, &None, &at, &mut b);
        assert_eq!(ia.to_bits(), ib.to_bits(), "seed {seed}");
        assert_eq!(a.random::<u64>(), b.random::<u64>(), "seed {seed}");
    }
}

/// Corrections 12: progress memory holds the current state first when asked.
#[test]
fn progress_memory_can_include_the_current_state() {
    let mut s = NavSettings::paper_goal_seeking();
    let model = planning_model(&s, [3.0, 0.0]);
    let history = [[0.0, 0.0], [1.0, 0.0], [2.0, 0.0]];
    let xs = |s: &NavSettings| -> Vec<f64> {
        progress_memory(s, &model, &history, [3.0, 0.0])
            .iter()
            .map(|g| g.mean.x)
            .collect()
    };
    assert_eq!(xs(&s), vec![2.0, 1.0, 0.0]);
    s.progress_memory_includes_current = true;
    assert_eq!(xs(&s), vec![3.0, 2.0, 1.0, 0.0]);
    assert_eq!(
        progress_memory(&s, &model, &history, [3.0, 0.0])[0].sd,
        model.current_state().sd
    );
    // Corrections 5: nothing remembered at decision 3 (three past positions) and 4.
    s.progress_reference_slice = true;
    assert!(xs(&s).is_empty());
}
