//! Validation against optical motion capture (thesis chapters 8 and 10): synchronisation, stride
//! matching, straight-line selection, Table 10.1 statistics, the 10-minute drift curve.

pub mod stats;
