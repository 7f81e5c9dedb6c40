//! `unweave display` (placeholder until implemented).

/// Arguments of `unweave display`.
#[derive(clap::Args)]
pub struct DisplayArgs {}

/// Runs `unweave display`.
pub fn run(_args: DisplayArgs) -> anyhow::Result<()> {
    anyhow::bail!("unweave display is not implemented yet")
}
