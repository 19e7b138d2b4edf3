//! `fpalab simulate` (not implemented yet).

/// Not implemented yet.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Input or output path.
    pub path: std::path::PathBuf,
}

pub fn run(_args: &Args) -> anyhow::Result<()> {
    anyhow::bail!("`fpalab simulate` is not implemented yet")
}
