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
        "{source_name}: map of {width} x {height} cells exceeds the limit of {max_cells} cells"
    )]
    TooLarge {
        /// File or in-memory source name.
        source_name: String,
        /// Width in cells (saturated).
        width: u64,
        /// Height in cells (saturated).
        height: u64,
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
    /// No collision-free start pose could be found.
    #[error(
        "no collision-free start pose found after {attempts} random draws (robot radius {robot_radius} m)"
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
