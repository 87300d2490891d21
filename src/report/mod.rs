//! Reports of simulation runs: figures ([`plot`]), the files a run writes ([`run`]) and the folder it
//! writes them into ([`folder`]).

pub mod folder;
pub mod plot;
pub mod run;
