//! Where a run goes besides its results document: with the `rerun` feature (on by default),
//! Rerun recordings.

#[cfg(feature = "rerun")]
pub mod rerun;
