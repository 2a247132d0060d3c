//! Result files: append-and-flush JSON lines (resumable), atomic whole-file writes.

use anyhow::{Context, Result, anyhow, bail};
use serde::Serialize;
use serde::de::DeserializeOwned;
use std::fs::{self, File, OpenOptions};
use std::io::{Read, Write};
use std::path::Path;

/// The largest `runs.jsonl` read back (4 GiB): a bigger file (or a device such as `/dev/zero`
/// behind a symlink) is refused instead of read without bound.
pub const MAX_RESULTS_BYTES: u64 = 4 << 30;

/// The largest JSON file read (a configuration, `config.json`, `manifest.json`): 256 MiB.
pub const MAX_JSON_BYTES: u64 = 256 << 20;

/// Read a regular file of at most `limit` bytes. A path that is not a regular file (a
/// directory, a device, a FIFO, also behind a symlink) or a larger file is an error naming it;
/// nothing is read without bound.
pub fn read_bounded(path: &Path, limit: u64) -> Result<Vec<u8>> {
    let meta = fs::metadata(path).with_context(|| format!("{}: cannot read", path.display()))?;
    if !meta.is_file() {
        bail!(
            "{}: not a regular file (a directory, device or pipe is not read)",
            path.display()
        );
    }
    if meta.len() > limit {
        bail!(
            "{}: {} bytes, more than the {limit} bytes read at most",
            path.display(),
            meta.len()
        );
    }
    let f = File::open(path).with_context(|| format!("{}: cannot open", path.display()))?;
    let mut bytes = Vec::with_capacity(meta.len() as usize);
    f.take(limit + 1)
        .read_to_end(&mut bytes)
        .with_context(|| format!("{}: cannot read", path.display()))?;
    if bytes.len() as u64 > limit {
        bail!(
            "{}: grew past the {limit} bytes read at most while being read",
            path.display()
        );
    }
    Ok(bytes)
}

/// [`read_bounded`] as UTF-8 text.
pub fn read_text_bounded(path: &Path, limit: u64) -> Result<String> {
    String::from_utf8(read_bounded(path, limit)?).map_err(|e| {
        anyhow!(
            "{}: not UTF-8 text (invalid byte at offset {}): not a JSON file",
            path.display(),
            e.utf8_error().valid_up_to()
        )
    })
}

/// Write `bytes` to `path` atomically: a temporary file in the same directory, then a rename.
/// Every failure names the file.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<()> {
    let dir = path.parent().unwrap_or(Path::new("."));
    fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    let tmp = dir.join(format!(
        ".{}.tmp",
        path.file_name().and_then(|n| n.to_str()).unwrap_or("out")
    ));
    let written = (|| -> std::io::Result<()> {
        let mut f = File::create(&tmp)?;
        f.write_all(bytes)?;
        f.sync_all()
    })();
    if let Err(e) = written {
        let _ = fs::remove_file(&tmp);
        return Err(anyhow::Error::new(e).context(format!("writing {}", path.display())));
    }
    fs::rename(&tmp, path)
        .with_context(|| format!("renaming {} to {}", tmp.display(), path.display()))
}

/// Serialise `value` as pretty JSON to `path`, atomically.
pub fn write_json_atomic<T: Serialize>(path: &Path, value: &T) -> Result<()> {
    let mut s = serde_json::to_string_pretty(value)?;
    s.push('\n');
    write_atomic(path, s.as_bytes())
}

/// The records of a JSON-lines text and how many of its bytes they span.
#[derive(Clone, Debug, PartialEq)]
pub struct Jsonl<T> {
    /// The complete records, in file order.
    pub records: Vec<T>,
    /// Bytes of the complete records (with their newlines); a cut-off last line follows them.
    pub complete_bytes: u64,
    /// Bytes of the whole text.
    pub total_bytes: u64,
}

/// Parse a JSON-lines text (`source` names it in errors). Every newline-terminated line must be
/// a valid record. Only a last line cut off by an interruption is left out (and counted past
/// [`Jsonl::complete_bytes`]): one without a trailing newline, or one whose JSON ends early.
/// Anything else (an invalid complete line anywhere, a blank line) is an error naming the line.
pub fn parse_jsonl<T: DeserializeOwned>(bytes: &[u8], source: &str) -> Result<Jsonl<T>> {
    let mut records = Vec::new();
    let mut pos = 0usize;
    let mut line_no = 0usize;
    while pos < bytes.len() {
        line_no += 1;
        let Some(nl) = bytes[pos..].iter().position(|&b| b == b'\n') else {
            break; // no trailing newline: a write cut off by an interruption
        };
        let line = &bytes[pos..pos + nl];
        let last = pos + nl + 1 == bytes.len();
        match serde_json::from_slice::<T>(line) {
            Ok(v) => records.push(v),
            Err(e) if last && e.is_eof() && !line.iter().all(u8::is_ascii_whitespace) => break,
            Err(e) => bail!("{source}: line {line_no} is not a valid result record: {e}"),
        }
        pos += nl + 1;
    }
    Ok(Jsonl {
        records,
        complete_bytes: pos as u64,
        total_bytes: bytes.len() as u64,
    })
}

/// Read a JSON-lines file ([`parse_jsonl`]; a missing file is empty) without changing it. The
/// file must be a regular file of at most [`MAX_RESULTS_BYTES`].
pub fn read_jsonl_file<T: DeserializeOwned>(path: &Path) -> Result<Jsonl<T>> {
    match fs::symlink_metadata(path) {
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
            return Ok(Jsonl {
                records: Vec::new(),
                complete_bytes: 0,
                total_bytes: 0,
            });
        }
        _ => {}
    }
    let bytes = read_bounded(path, MAX_RESULTS_BYTES)?;
    parse_jsonl(&bytes, &path.display().to_string())
}

/// The complete records of a JSON-lines file ([`read_jsonl_file`]).
pub fn read_jsonl<T: DeserializeOwned>(path: &Path) -> Result<Vec<T>> {
    Ok(read_jsonl_file(path)?.records)
}

/// Cut a cut-off last line off `path` (read as `contents`), so appending resumes cleanly.
pub fn drop_cut_off_line<T>(path: &Path, contents: &Jsonl<T>) -> Result<()> {
    if contents.complete_bytes < contents.total_bytes {
        let f = OpenOptions::new()
            .write(true)
            .open(path)
            .with_context(|| format!("opening {}", path.display()))?;
        f.set_len(contents.complete_bytes)
            .with_context(|| format!("truncating {}", path.display()))?;
    }
    Ok(())
}

/// An exclusive advisory lock on an output directory, held until dropped (or the process
/// ends, however it ends). It is the operating system's lock on the directory itself
/// (`flock(2)` through [`File::try_lock`]): no lock file is written, and a killed process
/// leaves no stale lock behind.
#[derive(Debug)]
pub struct DirLock {
    _dir: File,
}

/// How long [`lock_dir`] waits for a lock that is held before it reports another process.
pub const LOCK_PATIENCE: std::time::Duration = std::time::Duration::from_secs(2);

/// Lock `dir` (which must exist) for this process; another process holding it is an error
/// naming the directory.
///
/// A lock that is busy is tried again for [`LOCK_PATIENCE`] before that error: a child process
/// that this process forks shares the lock's open file until the child `exec`s, so a lock just
/// released can look held for that moment (seen in the tests, which spawn the binaries from
/// several threads, on a loaded machine). A process that really writes into the directory holds
/// it for its whole run.
pub fn lock_dir(dir: &Path) -> Result<DirLock> {
    let f = File::open(dir).with_context(|| format!("{}: cannot open to lock", dir.display()))?;
    let since = std::time::Instant::now();
    let mut busy = f.try_lock();
    while matches!(busy, Err(fs::TryLockError::WouldBlock)) && since.elapsed() < LOCK_PATIENCE {
        std::thread::sleep(std::time::Duration::from_millis(50));
        busy = f.try_lock();
    }
    match busy {
        Ok(()) => Ok(DirLock { _dir: f }),
        Err(fs::TryLockError::WouldBlock) => bail!(
            "{}: another process is writing results into this directory (it holds its lock): wait for it to finish or use another --out",
            dir.display()
        ),
        Err(fs::TryLockError::Error(e)) => {
            Err(anyhow::Error::new(e).context(format!("{}: cannot lock", dir.display())))
        }
    }
}

/// Files that only an output directory of these binaries holds.
pub const RESULT_FILES: &[&str] = &[
    "runs.jsonl",
    "summary.json",
    "table.md",
    "config.json",
    "manifest.json",
    "timing.json",
];

/// Refuse an output directory `dir` that holds results but not `marker` (the file that says
/// what made them: `config.json` of goal-search, `manifest.json` of explore): they belong to
/// something else, and would be overwritten or mixed in.
pub fn check_foreign_results(dir: &Path, marker: &str) -> Result<()> {
    if dir.join(marker).exists() {
        return Ok(());
    }
    let found: Vec<&str> = RESULT_FILES
        .iter()
        .copied()
        .filter(|f| *f != marker && fs::symlink_metadata(dir.join(f)).is_ok())
        .collect();
    if !found.is_empty() {
        bail!(
            "{}: holds {} but no {marker}: results of something else (or a damaged directory); use another --out or remove it",
            dir.display(),
            found.join(", ")
        );
    }
    Ok(())
}

/// An append-only JSON-lines writer that flushes every record.
pub struct JsonlWriter {
    file: File,
    path: std::path::PathBuf,
}

impl JsonlWriter {
    /// Open `path` for appending (created if missing).
    pub fn append(path: &Path) -> Result<Self> {
        if let Some(dir) = path.parent() {
            fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
        }
        let file = OpenOptions::new()
            .create(true)
            .append(true)
            .open(path)
            .with_context(|| format!("opening {}", path.display()))?;
        Ok(Self {
            file,
            path: path.to_path_buf(),
        })
    }

    /// Append one record as a line and flush it to disk (errors name the file).
    pub fn write<T: Serialize>(&mut self, value: &T) -> Result<()> {
        let mut s = serde_json::to_string(value)?;
        s.push('\n');
        self.file
            .write_all(s.as_bytes())
            .and_then(|()| self.file.sync_data())
            .with_context(|| format!("writing {}", self.path.display()))
    }
}

/// The exit of a binary's `main`: the code `run` returned, or, on error, `PROGRAM: error: ` and
/// the [`error_chain`] on stderr and exit code 2.
pub fn exit_code(
    program: &str,
    run: anyhow::Result<std::process::ExitCode>,
) -> std::process::ExitCode {
    run.unwrap_or_else(|e| {
        eprintln!("{program}: error: {}", error_chain(&e));
        std::process::ExitCode::from(2)
    })
}

/// The message of `e` with its causes, `outer: cause: cause`, leaving out a cause whose text the
/// message before it already contains (error types that print their source, as this workspace's
/// do, would otherwise show it twice).
pub fn error_chain(e: &anyhow::Error) -> String {
    let mut out = String::new();
    for cause in e.chain() {
        let text = cause.to_string();
        if out.contains(&text) {
            continue;
        }
        if !out.is_empty() {
            out.push_str(": ");
        }
        out.push_str(&text);
    }
    out
}

#[cfg(test)]
mod error_chain_tests {
    use super::error_chain;

    #[test]
    fn causes_already_in_the_message_are_not_repeated() {
        let io = std::io::Error::new(std::io::ErrorKind::NotFound, "no such file");
        let e = anyhow::Error::new(appraise_gridworld::GridError::Io {
            path: "a.json".into(),
            source: io,
        })
        .context("loading map `a.json`");
        assert_eq!(
            error_chain(&e),
            "loading map `a.json`: a.json: cannot access file: no such file"
        );
    }
}
