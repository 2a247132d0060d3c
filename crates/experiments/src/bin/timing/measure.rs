//! The measurement of `timing`: a perception model that counts the time of its calls, and the
//! runs of decisions (one setting, settings interleaved on one thread).

use super::*;

/// A perception model that measures the application's own methods (summed CPU time over the
/// threads that call them).
pub(super) struct Timed<'a, P> {
    pub(super) inner: P,
    pub(super) counters: &'a Counters,
}

impl<P> Timed<'_, P> {
    /// `f` timed as map sampling, counted as `calls` memory samples.
    pub(super) fn memory<T>(&self, calls: u64, f: impl FnOnce() -> T) -> T {
        let t = Instant::now();
        let v = f();
        self.counters
            .memory_ns
            .fetch_add(t.elapsed().as_nanos() as u64, Ordering::Relaxed);
        self.counters
            .memory_calls
            .fetch_add(calls, Ordering::Relaxed);
        v
    }

    /// `f` timed as beam likelihood.
    pub(super) fn likelihood<T>(&self, f: impl FnOnce() -> T) -> T {
        let t = Instant::now();
        let v = f();
        self.counters
            .likelihood_ns
            .fetch_add(t.elapsed().as_nanos() as u64, Ordering::Relaxed);
        v
    }
}

/// What [`Timed`] measures.
#[derive(Default)]
pub(super) struct Counters {
    pub(super) memory_ns: AtomicU64,
    pub(super) likelihood_ns: AtomicU64,
    pub(super) memory_calls: AtomicU64,
}

impl<P: PerceptionModel<2>> PerceptionModel<2> for Timed<'_, P> {
    type Context = P::Context;
    type MemorySample = P::MemorySample;
    fn sample_contexts(&self, count: usize, rng: &mut DecisionRng, out: &mut Vec<Self::Context>) {
        self.inner.sample_contexts(count, rng, out)
    }
    fn sample_information_contexts(
        &self,
        count: usize,
        rng: &mut DecisionRng,
        out: &mut Vec<Self::Context>,
    ) {
        self.inner.sample_information_contexts(count, rng, out)
    }
    fn sample_memory(
        &self,
        context: &Self::Context,
        state: &SVector<f64, 2>,
        rng: &mut DecisionRng,
    ) -> Self::MemorySample {
        self.memory(1, || self.inner.sample_memory(context, state, rng))
    }
    fn sample_constraint_memory(
        &self,
        context: &Self::Context,
        state: &SVector<f64, 2>,
        rng: &mut DecisionRng,
    ) -> Self::MemorySample {
        self.memory(1, || {
            self.inner.sample_constraint_memory(context, state, rng)
        })
    }
    fn sample_memories(
        &self,
        context: &Self::Context,
        state: &SVector<f64, 2>,
        count: usize,
        rng: &mut DecisionRng,
        out: &mut Vec<Self::MemorySample>,
    ) -> bool {
        self.memory(count as u64, || {
            self.inner.sample_memories(context, state, count, rng, out)
        })
    }
    fn sample_reading<S: Scalar>(
        &self,
        c: &Self::Context,
        m: &Self::MemorySample,
        s: &SVector<S, 2>,
        rng: &mut DecisionRng,
    ) -> S {
        self.inner.sample_reading(c, m, s, rng)
    }
    fn reading_log_likelihood<S: Scalar>(
        &self,
        r: f64,
        c: &Self::Context,
        m: &Self::MemorySample,
        s: &SVector<S, 2>,
    ) -> S {
        self.likelihood(|| self.inner.reading_log_likelihood(r, c, m, s))
    }
    fn reading_log_likelihoods<S: Scalar>(
        &self,
        readings: &[f64],
        c: &Self::Context,
        m: &Self::MemorySample,
        s: &SVector<S, 2>,
        out: &mut Vec<S>,
    ) {
        self.likelihood(|| self.inner.reading_log_likelihoods(readings, c, m, s, out))
    }
    fn sample_prior_reading(&self, c: &Self::Context, rng: &mut DecisionRng) -> f64 {
        self.inner.sample_prior_reading(c, rng)
    }
    fn constraint_indicator<S: Scalar>(&self, reading: S) -> S {
        self.inner.constraint_indicator(reading)
    }
    fn sample_constraint_indicator<S: Scalar>(
        &self,
        c: &Self::Context,
        m: &Self::MemorySample,
        s: &SVector<S, 2>,
        rng: &mut DecisionRng,
    ) -> S {
        self.inner.sample_constraint_indicator(c, m, s, rng)
    }
    fn way_is_clear(&self, from: &SVector<f64, 2>, to: &SVector<f64, 2>) -> bool {
        self.inner.way_is_clear(from, to)
    }
    fn way_to_information(&self, from: &SVector<f64, 2>) -> Option<Vec<SVector<f64, 2>>> {
        self.inner.way_to_information(from)
    }
}

/// One measured decision.
#[derive(Clone, Debug, Serialize)]
pub(super) struct Sample {
    pub(super) record_timings: appraise_affect::record::Timings,
    pub(super) sample_memory_s: f64,
    pub(super) beam_likelihood_s: f64,
    pub(super) sample_memory_calls: u64,
    pub(super) impasses: usize,
    pub(super) algorithms: Vec<String>,
    /// The decided action (the timed and the plain run of a decision must agree on it).
    pub(super) action: [f64; 2],
}

/// One decision of `appraise_nav::decide`, with the perception wrapped in [`Timed`] when `timed`
/// (the application's phase times), or as a run makes it (no timers: the whole decision's true
/// cost; the application's times are then zero).
pub(super) fn timed_decide(
    world: &World,
    settings: &NavSettings,
    controller: &mut dyn Controller<2, 2>,
    history: &[[f64; 2]],
    seed: u64,
    timed: bool,
) -> (appraise_affect::Decision<2, 2>, Sample) {
    let counters = Counters::default();
    let d = if timed {
        decide_with_perception(world, settings, controller, history, seed, |lidar| Timed {
            inner: lidar,
            counters: &counters,
        })
    } else {
        decide_with_perception(world, settings, controller, history, seed, |lidar| lidar)
    };
    let r: &DecisionRecord = &d.record;
    let s = Sample {
        record_timings: r.timings,
        sample_memory_s: counters.memory_ns.load(Ordering::Relaxed) as f64 * 1e-9,
        beam_likelihood_s: counters.likelihood_ns.load(Ordering::Relaxed) as f64 * 1e-9,
        sample_memory_calls: counters.memory_calls.load(Ordering::Relaxed),
        impasses: r.impasses.len(),
        algorithms: r.algorithms.iter().map(|a| a.name().to_string()).collect(),
        action: [d.action.x, d.action.y],
    };
    (d, s)
}

/// A setting to time: a map, a start, an optional goal and the settings.
pub(super) struct Setting {
    pub(super) name: String,
    pub(super) grid: OccupancyGrid,
    pub(super) start: [f64; 2],
    pub(super) goal: Option<[f64; 2]>,
    pub(super) settings: NavSettings,
}

/// One episode's decisions, one at a time (restarting the episode when it ends).
pub(super) struct Runner<'s> {
    pub(super) s: &'s Setting,
    pub(super) seed: u64,
    pub(super) world: World,
    pub(super) controller: Box<dyn Controller<2, 2>>,
    pub(super) history: Vec<[f64; 2]>,
    pub(super) step: u64,
    /// Wall time spent in [`Runner::next`].
    pub(super) wall: f64,
    /// Whether the perception is wrapped in [`Timed`].
    pub(super) timed: bool,
}

impl<'s> Runner<'s> {
    pub(super) fn new(s: &'s Setting, seed: u64, timed: bool) -> Result<Self> {
        let world = World::new(
            s.grid.clone(),
            s.settings.world_config(),
            s.start,
            s.goal,
            seed,
        )?;
        let controller = s
            .settings
            .controller
            .build::<2, 2>()
            .map_err(|e| anyhow!("{}: controller: {e}", s.name))?;
        Ok(Self {
            s,
            seed,
            world,
            controller,
            history: Vec::new(),
            step: 0,
            wall: 0.0,
            timed,
        })
    }

    pub(super) fn next(&mut self) -> Result<Sample> {
        let t0 = Instant::now();
        let s = self.s;
        let pos = self.world.position();
        let (d, sample) = timed_decide(
            &self.world,
            &s.settings,
            self.controller.as_mut(),
            &self.history,
            derive_seed(self.seed, self.step),
            self.timed,
        );
        self.history.push(pos);
        self.step += 1;
        let o = self.world.step([d.action.x, d.action.y]);
        let done = o.done || o.reached_goal;
        if done || self.world.steps() >= s.settings.t_max {
            self.world.reset();
            self.history.clear();
            self.controller = s
                .settings
                .controller
                .build::<2, 2>()
                .map_err(|e| anyhow!("{}: controller: {e}", s.name))?;
        }
        self.wall += t0.elapsed().as_secs_f64();
        Ok(sample)
    }
}

/// Run `n` decisions along an episode (restarting when it ends), without the phase timers;
/// returns the wall time.
pub(super) fn run_decisions(s: &Setting, n: usize, seed: u64) -> Result<f64> {
    let mut r = Runner::new(s, seed, false)?;
    for _ in 0..n {
        r.next()?;
    }
    Ok(r.wall)
}

/// The 1-thread decisions of one setting: with the phase timers, and the same decisions again
/// without them (the decisions do not depend on the timers).
pub(super) struct SingleThread {
    pub(super) timed: Vec<Sample>,
    pub(super) plain: Vec<Sample>,
    /// Wall time of the plain run.
    pub(super) plain_wall: f64,
}

/// `n` decisions of each setting along its episode, on this thread, every setting twice: with
/// the phase timers and without. All of them are interleaved one by one, so that they share
/// whatever else loads the machine.
pub(super) fn run_interleaved(ss: &[&Setting], n: usize, seed: u64) -> Result<Vec<SingleThread>> {
    let mut runners = Vec::with_capacity(2 * ss.len());
    for timed in [true, false] {
        for s in ss {
            runners.push(Runner::new(s, seed, timed)?);
        }
    }
    let mut out: Vec<Vec<Sample>> = vec![Vec::with_capacity(n); runners.len()];
    for _ in 0..n {
        for (r, o) in runners.iter_mut().zip(out.iter_mut()) {
            o.push(r.next()?);
        }
    }
    let plain = out.split_off(ss.len());
    Ok(out
        .into_iter()
        .zip(plain)
        .zip(&runners[ss.len()..])
        .map(|((timed, plain), r)| SingleThread {
            timed,
            plain,
            plain_wall: r.wall,
        })
        .collect())
}
