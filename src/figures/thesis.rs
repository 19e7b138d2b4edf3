//! Builders of the thesis's figures from validation results.
