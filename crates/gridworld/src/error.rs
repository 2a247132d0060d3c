//! The crate's error type.

use std::path::PathBuf;

/// Everything that can go wrong while loading, validating, building or writing maps and worlds.
///
/// Each variant names the file (or the in-memory source name), the field and the reason, so a
/// user can fix the input without reading this crate's code. No function of this crate panics on
/// bad input; it returns one of these.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum GridError {
    /// A file could not be opened, read or written (a missing file is `source.kind() == NotFound`).
    #[error("{path}: cannot access file: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The underlying I/O error.
        source: std::io::Error,
    },
    /// The text is not valid JSON.
    #[error("{source_name}: malformed JSON: {source}")]
    Json {
        /// File or in-memory source name.
        source_name: String,
        /// The parser's error (with line and column).
        source: serde_json::Error,
    },
    /// The text is not valid YAML.
    #[error("{source_name}: malformed YAML: {source}")]
    Yaml {
        /// File or in-memory source name.
        source_name: String,
        /// The parser's error.
        source: serde_norway::Error,
    },
    /// A field is missing or has an invalid value.
    #[error("{source_name}: field `{field}`: {reason}")]
    InvalidField {
        /// File or in-memory source name.
        source_name: String,
        /// The field, e.g. `verts[3][1]` or `occupied_thresh`.
        field: String,
        /// Why it is rejected.
        reason: String,
    },
    /// A floor-plan polygon needs at least three vertices.
    #[error("{source_name}: field `verts`: a polygon needs at least 3 vertices, got {count}")]
    TooFewVertices {
        /// File or in-memory source name.
        source_name: String,
        /// Number of vertices found.
        count: usize,
    },
    /// A coordinate or parameter is NaN or infinite.
    #[error("{source_name}: field `{field}`: value {value} is not finite")]
    NonFinite {
        /// File or in-memory source name.
        source_name: String,
        /// The field, e.g. `verts[3][1]`.
        field: String,
        /// The offending value.
        value: f64,
    },
    /// The map would need more cells than the configured limit.
    #[error(
        "{source_name}: map of {} x {} cells exceeds the limit of {max_cells} cells",
        cell_count(*width),
        cell_count(*height)
    )]
    TooLarge {
        /// File or in-memory source name.
        source_name: String,
        /// Width in cells (as computed: may be far beyond any integer type).
        width: f64,
        /// Height in cells.
        height: f64,
        /// The configured limit.
        max_cells: usize,
    },
    /// An image (PGM or PNG) does not decode.
    #[error("{path}: image does not decode: {reason}")]
    ImageDecode {
        /// The image file.
        path: PathBuf,
        /// Why it fails.
        reason: String,
    },
    /// An image could not be encoded.
    #[error("{path}: image cannot be encoded: {reason}")]
    ImageEncode {
        /// The image file (or `<memory>`).
        path: PathBuf,
        /// Why it fails.
        reason: String,
    },
    /// A configuration value (world, generator, raster or scene options) is invalid.
    #[error("invalid configuration `{field}`: {reason}")]
    InvalidConfig {
        /// The field, e.g. `robot_radius`.
        field: String,
        /// Why it is rejected.
        reason: String,
    },
    /// The start collides and no collision-free start pose could be drawn instead.
    #[error(
        "no collision-free start position for a robot of radius {robot_radius} m: {attempts} random draws over the middle of the map found none (the map has no free space that wide; the start drawn at random replaces a missing or colliding one)"
    )]
    NoFreeStart {
        /// Number of random poses tried.
        attempts: usize,
        /// The robot radius in metres.
        robot_radius: f64,
    },
    /// The floor-plan generator exhausted its attempts.
    #[error("floor-plan generator: no valid plan after {attempts} attempts: {reason}")]
    GeneratorExhausted {
        /// Attempts made.
        attempts: usize,
        /// Why the last attempt was rejected.
        reason: String,
    },
}

/// A cell count for messages: an integer while it is one, else in scientific notation.
fn cell_count(v: f64) -> String {
    if v.is_finite() && v.abs() < 1e15 {
        format!("{v:.0}")
    } else {
        format!("{v:.3e}")
    }
}

/// Result alias of this crate.
pub type Result<T, E = GridError> = std::result::Result<T, E>;

pub(crate) fn io_err(path: &std::path::Path, source: std::io::Error) -> GridError {
    GridError::Io {
        path: path.to_path_buf(),
        source,
    }
}

pub(crate) fn config_err(field: &str, reason: impl Into<String>) -> GridError {
    GridError::InvalidConfig {
        field: field.to_string(),
        reason: reason.into(),
    }
}

/// Read `path`, a regular file of at most `limit` bytes: a directory, device or pipe (also
/// behind a symlink) and a larger file are errors naming it, never read without bound.
pub(crate) fn read_regular_file(path: &std::path::Path, limit: u64) -> Result<Vec<u8>> {
    use std::io::Read;
    let meta = std::fs::metadata(path).map_err(|e| io_err(path, e))?;
    let refuse = |reason: String| GridError::InvalidField {
        source_name: path.display().to_string(),
        field: "<file>".into(),
        reason,
    };
    if !meta.is_file() {
        return Err(refuse(
            "not a regular file (a directory, device or pipe is not read)".into(),
        ));
    }
    if meta.len() > limit {
        return Err(refuse(format!(
            "{} bytes, more than the {limit} bytes read at most",
            meta.len()
        )));
    }
    let mut bytes = Vec::with_capacity(meta.len() as usize);
    std::fs::File::open(path)
        .and_then(|f| f.take(limit + 1).read_to_end(&mut bytes))
        .map_err(|e| io_err(path, e))?;
    if bytes.len() as u64 > limit {
        return Err(refuse(format!(
            "grew past the {limit} bytes read at most while being read"
        )));
    }
    Ok(bytes)
}

/// A number for a message: as Rust prints it when its magnitude is within `1e-4 ..= 1e9` (or it
/// is 0), in scientific notation otherwise (`1e300`, not a 301-digit number); `NaN` and `inf`
/// as such.
pub fn short_num(v: f64) -> String {
    let a = v.abs();
    if !v.is_finite() || a == 0.0 || (1e-4..=1e9).contains(&a) {
        format!("{v}")
    } else {
        format!("{v:e}")
    }
}
