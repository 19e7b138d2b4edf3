//! `fpalab params`.

/// Print a parameter set as commented TOML: the defaults (the thesis), or a named set.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Print this named parameter set instead of the defaults: heijs2023 (the thesis, the default),
    /// tan2021 (SageMotion, Tan et al. 2021) or fpalab (lever-arm corrected trajectory and PDP).
    #[arg(long, value_name = "NAME", value_parser = clap::builder::PossibleValuesParser::new(crate::params::PRESETS))]
    pub preset: Option<String>,
    /// Write to this file instead of standard output (refuses to overwrite an existing file).
    #[arg(long)]
    pub out: Option<std::path::PathBuf>,
}

pub fn run(args: &Args) -> anyhow::Result<()> {
    use crate::params::{preset, Params, PRESETS};
    let text = match &args.preset {
        None => Params::defaults_commented_toml(),
        Some(name) => {
            // clap has checked the name against PRESETS (exit code 2 otherwise).
            let p =
                preset(name).ok_or_else(|| anyhow::anyhow!("unknown parameter set {name} ({})", PRESETS.join(", ")))?;
            p.commented_toml(&format!("the named set `{}` (fpalab params --preset)", name.to_ascii_lowercase()))
        }
    };
    match &args.out {
        Some(p) => crate::export::write_new(p, text.as_bytes())?,
        None => print!("{text}"),
    }
    Ok(())
}
