//! One module per subcommand. The only place that prints, shows progress or uses `anyhow`.

pub mod color;
pub mod common;
pub mod compare;
pub mod display;
pub mod export_mitsuba;
pub mod figure;
pub mod merge;
pub mod metamer;
pub mod output;
pub mod render;
