//! The resumable study harness shared by `goal-search` and `explore`: one output directory per
//! study, locked for one process, holding a marker file (what the results were made from:
//! `config.json`, `manifest.json`), `runs.jsonl` (one record per finished run, appended and
//! flushed as runs complete) and the whole-file outputs written atomically at the end. A rerun
//! into the same directory reads the records back and runs only what is missing.
//!
//! The order is fixed: [`Study::open`] (create, lock, refuse other programs' results),
//! [`Study::check_marker`] (refuse results of another study), [`Study::read_done`] (the records
//! already there, each once), then the study's own checks, then [`Study::begin`] (write the
//! marker, drop a cut-off last line) and [`Study::run`]; nothing is written before `begin`.

use crate::config::read_json;
use crate::output::{
    DirLock, Jsonl, JsonlWriter, check_foreign_results, drop_cut_off_line, lock_dir, read_jsonl,
    read_jsonl_file, write_json_atomic,
};
use anyhow::{Context, Result, anyhow, bail};
use rayon::prelude::*;
use serde::Serialize;
use serde::de::DeserializeOwned;
use std::collections::BTreeSet;
use std::marker::PhantomData;
use std::path::{Path, PathBuf};
use std::sync::Mutex;

/// An output directory of a study whose records are `R`, locked for this process while the
/// value lives.
#[derive(Debug)]
pub struct Study<R> {
    out: PathBuf,
    marker: &'static str,
    runs_path: PathBuf,
    _lock: DirLock,
    _records: PhantomData<fn() -> R>,
}

/// What [`Study::check_marker`] found.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Marker {
    /// No marker yet: a new directory.
    New,
    /// The stored marker is this study's.
    Same,
    /// The stored marker is another study's, but the directory holds no results (a run that
    /// failed before its first record): the marker is replaced.
    Stale,
}

/// The records already in `runs.jsonl` and their keys (each once).
#[derive(Clone, Debug)]
pub struct Done<R, K> {
    /// The file as read (its complete records and where a cut-off last line starts).
    pub contents: Jsonl<R>,
    /// The key of every record.
    pub keys: BTreeSet<K>,
}

/// Where the runs of [`Study::run`] put their records: `runs.jsonl` and the progress bar.
pub struct Sink {
    writer: Mutex<JsonlWriter>,
    bar: indicatif::ProgressBar,
}

impl Sink {
    /// Append one record to `runs.jsonl` and flush it.
    pub fn write<T: Serialize>(&self, record: &T) -> Result<()> {
        self.writer
            .lock()
            .map_err(|_| anyhow!("writer poisoned"))?
            .write(record)
    }

    /// Count one run done on the progress bar, with `message` beside it.
    pub fn progress(&self, message: String) {
        self.bar.set_message(message);
        self.bar.inc(1);
    }
}

impl<R: Serialize + DeserializeOwned> Study<R> {
    /// Create (if needed) and lock the output directory `out`, refusing a path that is not a
    /// directory, a directory another process writes into, and one holding results but no
    /// `marker` (another program's).
    pub fn open(out: &Path, marker: &'static str) -> Result<Self> {
        if out.exists() && !out.is_dir() {
            bail!("--out {}: exists and is not a directory", out.display());
        }
        std::fs::create_dir_all(out).with_context(|| format!("creating {}", out.display()))?;
        // One process per output directory: a second one would run every run again.
        let lock = lock_dir(out)?;
        check_foreign_results(out, marker)?;
        Ok(Study {
            out: out.to_path_buf(),
            marker,
            runs_path: out.join("runs.jsonl"),
            _lock: lock,
            _records: PhantomData,
        })
    }

    /// The output directory.
    pub fn out(&self) -> &Path {
        &self.out
    }

    /// Its `runs.jsonl`.
    pub fn runs_path(&self) -> &Path {
        &self.runs_path
    }

    /// Its marker file.
    pub fn marker_path(&self) -> PathBuf {
        self.out.join(self.marker)
    }

    /// Whether the directory holds results: a record in `runs.jsonl` (or a file that cannot be
    /// read as records), or `summary.json`.
    pub fn holds_results(&self) -> bool {
        !read_jsonl_file::<R>(&self.runs_path).is_ok_and(|c| c.records.is_empty())
            || self.out.join("summary.json").exists()
    }

    /// Compare `now` with the stored marker (both as JSON text reads them back: the text round
    /// trip is not bit-exact for every float). `differs(stored, now)` gives the error when they
    /// belong to different studies; it is raised if the directory [holds
    /// results](Self::holds_results), else the marker is [`Marker::Stale`].
    pub fn check_marker<M: Serialize + DeserializeOwned>(
        &self,
        now: &M,
        differs: impl FnOnce(&M, &M) -> Option<String>,
    ) -> Result<Marker> {
        let path = self.marker_path();
        if !path.exists() {
            return Ok(Marker::New);
        }
        let stored: M = read_json(&path)?;
        let now: M = serde_json::from_str(&serde_json::to_string(now)?)?;
        match differs(&stored, &now) {
            None => Ok(Marker::Same),
            Some(message) if self.holds_results() => Err(anyhow!(message)),
            Some(_) => Ok(Marker::Stale),
        }
    }

    /// The records in `runs.jsonl` (a cut-off last line left out) and their keys; a key seen
    /// twice is an error, `twice(record)` naming the run (`plan P / method M`).
    pub fn read_done<K: Ord>(
        &self,
        key: impl Fn(&R) -> K,
        twice: impl Fn(&R) -> String,
    ) -> Result<Done<R, K>> {
        let contents = read_jsonl_file::<R>(&self.runs_path)?;
        let mut keys = BTreeSet::new();
        for r in &contents.records {
            if !keys.insert(key(r)) {
                bail!(
                    "{}: {} appears twice: the file is damaged; use another --out",
                    self.runs_path.display(),
                    twice(r)
                );
            }
        }
        Ok(Done { contents, keys })
    }

    /// Everything checked: write the marker (when given) and cut a cut-off last line off
    /// `runs.jsonl`, so appending resumes cleanly.
    pub fn begin<M: Serialize, K>(&self, marker: Option<&M>, done: &Done<R, K>) -> Result<()> {
        if let Some(m) = marker {
            write_json_atomic(&self.marker_path(), m)?;
        }
        drop_cut_off_line(&self.runs_path, &done.contents)
    }

    /// Run `jobs` on `threads` workers (0: all cores), `total` runs in all (the progress bar's
    /// length; `what` labels it, hidden when `quiet`). Each job writes its records through the
    /// [`Sink`] as they finish. The first error stops the study (runs under way finish) and is
    /// returned; the records written stay for the rerun.
    pub fn run<J: Sync>(
        &self,
        jobs: &[J],
        threads: usize,
        total: usize,
        progress: (&str, bool),
        job: impl Fn(&J, &Sink) -> Result<()> + Sync,
    ) -> Result<()> {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()?;
        let (what, quiet) = progress;
        let sink = Sink {
            writer: Mutex::new(JsonlWriter::append(&self.runs_path)?),
            bar: crate::progress::bar(total as u64, quiet, what),
        };
        let result = pool.install(|| jobs.par_iter().try_for_each(|j| job(j, &sink)));
        sink.bar.finish_and_clear();
        result
    }

    /// Every complete record of `runs.jsonl`, in file order.
    pub fn records(&self) -> Result<Vec<R>> {
        read_jsonl(&self.runs_path)
    }
}

/// A slice `K/N` of a list: element `i` (0-based) belongs to shard `K` (1-based) iff
/// `i % N == K - 1`. Round-robin slicing spreads plans of every size over the shards.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct Shard {
    /// This shard, `1..=n`.
    pub k: usize,
    /// Number of shards.
    pub n: usize,
}

impl Shard {
    /// Parse `K/N` (1-based: `1/4` .. `4/4`).
    pub fn parse(s: &str) -> Result<Shard> {
        let (k, n) = s
            .split_once('/')
            .ok_or_else(|| anyhow!("--shard `{s}`: expected K/N, e.g. 1/4"))?;
        let k: usize = k
            .trim()
            .parse()
            .map_err(|_| anyhow!("--shard `{s}`: K is not a whole number"))?;
        let n: usize = n
            .trim()
            .parse()
            .map_err(|_| anyhow!("--shard `{s}`: N is not a whole number"))?;
        if n == 0 {
            bail!("--shard `{s}`: N must be at least 1");
        }
        if k == 0 || k > n {
            bail!("--shard `{s}`: K must be in 1..={n} (shards are numbered from 1)");
        }
        Ok(Shard { k, n })
    }

    /// Whether list element `index` (0-based) is in this shard.
    pub fn contains(&self, index: usize) -> bool {
        index % self.n == self.k - 1
    }

    /// The elements of `list` in this shard, in order.
    pub fn select<T: Clone>(&self, list: &[T]) -> Vec<T> {
        list.iter()
            .enumerate()
            .filter(|(i, _)| self.contains(*i))
            .map(|(_, t)| t.clone())
            .collect()
    }
}

impl std::fmt::Display for Shard {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}/{}", self.k, self.n)
    }
}
