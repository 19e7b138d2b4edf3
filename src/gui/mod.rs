//! The fpalab workbench (egui/eframe): a thin layer of views over the library. The only module that imports egui.

use std::path::PathBuf;

/// Open the workbench on `path`.
pub fn run(_path: PathBuf) -> anyhow::Result<()> {
    anyhow::bail!("the workbench is not implemented yet")
}
