//! Result files: append-and-flush JSON lines (resumable), atomic whole-file writes.

use anyhow::{Context, Result};
use serde::Serialize;
use serde::de::DeserializeOwned;
use std::fs::{self, File, OpenOptions};
use std::io::{BufRead, BufReader, Write};
use std::path::Path;

/// Write `bytes` to `path` atomically: a temporary file in the same directory, then a rename.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<()> {
    let dir = path.parent().unwrap_or(Path::new("."));
    fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    let tmp = dir.join(format!(
        ".{}.tmp",
        path.file_name().and_then(|n| n.to_str()).unwrap_or("out")
    ));
    {
        let mut f = File::create(&tmp).with_context(|| format!("creating {}", tmp.display()))?;
        f.write_all(bytes)?;
        f.sync_all()?;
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

/// Read every complete line of a JSON-lines file (a missing file is empty). A last line cut off
/// by an interruption (no trailing newline or not valid JSON) is dropped and the file truncated
/// to the complete lines, so appending resumes cleanly.
pub fn read_jsonl<T: DeserializeOwned>(path: &Path) -> Result<Vec<T>> {
    if !path.exists() {
        return Ok(Vec::new());
    }
    let f = File::open(path).with_context(|| format!("opening {}", path.display()))?;
    let mut out = Vec::new();
    let mut good_bytes = 0u64;
    let mut reader = BufReader::new(f);
    let mut line = String::new();
    let mut line_no = 0;
    loop {
        line.clear();
        let n = reader.read_line(&mut line)?;
        if n == 0 {
            break;
        }
        line_no += 1;
        if !line.ends_with('\n') {
            break; // interrupted write
        }
        match serde_json::from_str::<T>(line.trim_end()) {
            Ok(v) => {
                out.push(v);
                good_bytes += n as u64;
            }
            Err(e) => {
                // A corrupt line in the middle is an error; a corrupt last line is a cut-off write.
                let mut rest = String::new();
                if reader.read_line(&mut rest)? > 0 {
                    anyhow::bail!(
                        "{}: line {line_no} is not a valid result record: {e}",
                        path.display()
                    );
                }
                break;
            }
        }
    }
    let len = fs::metadata(path)?.len();
    if len != good_bytes {
        let f = OpenOptions::new().write(true).open(path)?;
        f.set_len(good_bytes)?;
    }
    Ok(out)
}

/// An append-only JSON-lines writer that flushes every record.
pub struct JsonlWriter {
    file: File,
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
        Ok(Self { file })
    }

    /// Append one record as a line and flush it to disk.
    pub fn write<T: Serialize>(&mut self, value: &T) -> Result<()> {
        let mut s = serde_json::to_string(value)?;
        s.push('\n');
        self.file.write_all(s.as_bytes())?;
        self.file.sync_data()?;
        Ok(())
    }
}

/// Median of a slice (NaN for an empty one).
pub fn median(values: &[f64]) -> f64 {
    if values.is_empty() {
        return f64::NAN;
    }
    let mut v = values.to_vec();
    v.sort_by(f64::total_cmp);
    let n = v.len();
    if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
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
