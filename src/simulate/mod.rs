//! A physical gait and sensor simulator with ground truth, writing vendor-format files.
