//! Where results go: readable reports and machine-readable documents.

pub mod report;
