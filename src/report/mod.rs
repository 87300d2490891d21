//! Reports of simulation runs: figures ([`plot`]) and the files a run writes ([`run`]).

pub mod plot;
pub mod run;
