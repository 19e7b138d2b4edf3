//! `fpalab params`.

/// Print the default parameter set as commented TOML.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Write to this file instead of standard output (refuses to overwrite an existing file).
    #[arg(long)]
    pub out: Option<std::path::PathBuf>,
}

pub fn run(args: &Args) -> anyhow::Result<()> {
    let text = crate::params::Params::defaults_commented_toml();
    match &args.out {
        Some(p) => crate::export::write_new(p, text.as_bytes())?,
        None => print!("{text}"),
    }
    Ok(())
}
