//! `fpalab analyze` (not implemented yet).

/// Not implemented yet.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Input path.
    pub path: std::path::PathBuf,
}

pub fn run(_args: &Args) -> anyhow::Result<()> {
    anyhow::bail!("`fpalab analyze` is not implemented yet")
}
