//! Why a report could not be written: the results folder, a file of the run, or a figure.

use thiserror::Error;

use crate::report::plot::PlotError;

/// Everything that can stop a report. Every message fits on one line and names the file or folder.
#[derive(Debug, Error)]
pub enum ReportError {
    /// An output file or folder could not be written.
    #[error("{path}: cannot write: {source}")]
    Output {
        /// The file or folder.
        path: String,
        /// What the operating system said.
        source: std::io::Error,
    },
    /// A figure could not be drawn or written.
    #[error(transparent)]
    Plot(Box<PlotError>),
    /// A run's figures cannot be drawn: a group of joints has more joints than a figure has panels.
    #[error(
        "{figure}: the {joints} joints of '{group}' need {joints} panels, more than the {most} a figure holds; pass --no-plots (trajectory.csv and summary.json keep every joint)"
    )]
    FigureTooTall {
        /// The figure, e.g. `tracking_arm.png`.
        figure: String,
        /// The arm or group of joints it draws.
        group: String,
        /// Its joints, one panel each.
        joints: usize,
        /// The most panels a figure holds.
        most: usize,
    },
    /// A run failed after it had written some output into its temporary folder.
    #[error("{error} (the partial output is in {partial}; {target} is unchanged)")]
    PartialRun {
        /// Why the run failed.
        error: Box<dyn std::error::Error + Send + Sync>,
        /// The temporary folder holding what the run wrote.
        partial: String,
        /// The results folder, left as it was.
        target: String,
    },
}

impl From<PlotError> for ReportError {
    fn from(e: PlotError) -> Self {
        ReportError::Plot(Box::new(e))
    }
}
