//! The crate's tests, by topic.

mod beta_asymptotic;
mod fit;
mod guide;
mod params;
