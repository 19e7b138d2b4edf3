//! Publication figures (plotters, SVG and PNG, embedded font). The CLI and the GUI export use the same code.
