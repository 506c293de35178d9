//! Checks the raw scene against its robot and the rules a runnable scene obeys, and converts it
//! to SI.
//!
//! Rules are checked in a fixed order (the top-level keys, then `[trajectory]`, the
//! `[[obstacle]]` tables, `[sensors]`, `[pipeline]`, `[physics]`, `[controller]`, `[measure]`, `[expect]`) and the first
//! broken one is reported, pointing at the value that breaks it, or at the enclosing table
//! when a required key is missing (at line 1, column 1 for a missing top-level key). Messages
//! quote the value in the file's own units.

mod controller;
mod ctx;
mod expect;
mod measure;
mod obstacle;
mod pipeline;
mod scene;
mod sensors;
mod trajectory;

pub(crate) use obstacle::inline_obstacle;
pub(crate) use scene::{build, Files};
pub(crate) use sensors::load_cells;
