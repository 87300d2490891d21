//! Why a figure could not be written.

use std::path::PathBuf;

/// Why a figure could not be written. Every message names the file or
/// directory concerned.
#[derive(Debug, thiserror::Error)]
pub enum PlotError {
    /// The figure has no panels.
    #[error("cannot write {path}: the figure has no charts")]
    NoCharts {
        /// File that was to be written.
        path: PathBuf,
    },
    /// The file stem is empty, or is not a plain file name.
    #[error("cannot write a figure named {stem:?} in {dir}: the stem must be a plain file name")]
    InvalidStem {
        /// The rejected stem.
        stem: String,
        /// Directory the figure was to be written into.
        dir: PathBuf,
    },
    /// A series has different numbers of x and y values.
    #[error(
        "cannot write {path}: series {series:?} of chart {chart:?} has {x_len} x values but {y_len} y values"
    )]
    LengthMismatch {
        /// File that was to be written.
        path: PathBuf,
        /// Title of the chart holding the series.
        chart: String,
        /// Label of the series.
        series: String,
        /// Number of x values.
        x_len: usize,
        /// Number of y values.
        y_len: usize,
    },
    /// The figure would be larger than 16 384 pixels wide or high.
    #[error("cannot write {path}: a figure of {width} x {height} pixels is too large")]
    TooLarge {
        /// File that was to be written.
        path: PathBuf,
        /// Requested width in pixels.
        width: u32,
        /// Resulting height in pixels.
        height: u64,
    },
    /// The output directory could not be created.
    #[error("cannot create directory {dir} for figure files: {source}")]
    CreateDir {
        /// Directory that could not be created.
        dir: PathBuf,
        /// The underlying error.
        #[source]
        source: std::io::Error,
    },
    /// The bundled font could not be loaded.
    #[error("cannot write {path}: the bundled plot font could not be loaded")]
    Font {
        /// File that was to be written.
        path: PathBuf,
    },
    /// Drawing or encoding the image failed.
    #[error("cannot write {path}: {message}")]
    Draw {
        /// File that was being written.
        path: PathBuf,
        /// What went wrong.
        message: String,
    },
    /// The finished file could not be written to disk.
    #[error("cannot write {path}: {source}")]
    Write {
        /// File that was being written.
        path: PathBuf,
        /// The underlying error.
        #[source]
        source: std::io::Error,
    },
}
