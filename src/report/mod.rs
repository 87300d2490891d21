//! Reports of simulation runs: figures ([`plot`]), the files a run writes ([`run`]) and the folder it
//! writes them into ([`folder`]), each failing with a [`ReportError`].

pub mod base;
mod error;
pub mod folder;
pub mod plot;
pub mod run;
pub mod tasks;

pub use error::ReportError;
