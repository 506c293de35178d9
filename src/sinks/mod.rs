//! Where results go: readable reports and machine-readable documents, and (with the `rerun`
//! feature, on by default) Rerun recordings.

pub mod report;
#[cfg(feature = "rerun")]
pub mod rerun;
