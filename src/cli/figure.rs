//! `fpalab figure` (not implemented yet).

/// Not implemented yet.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Input or output path.
    pub path: std::path::PathBuf,
}

pub fn run(_args: &Args) -> anyhow::Result<()> {
    anyhow::bail!("`fpalab figure` is not implemented yet")
}
