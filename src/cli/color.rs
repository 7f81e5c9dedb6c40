//! `unweave color` (placeholder until implemented).

/// Arguments of `unweave color`.
#[derive(clap::Args)]
pub struct ColorArgs {}

/// Runs `unweave color`.
pub fn run(_args: ColorArgs) -> anyhow::Result<()> {
    anyhow::bail!("unweave color is not implemented yet")
}
