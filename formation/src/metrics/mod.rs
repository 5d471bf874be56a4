//! The performance figures of Table I and the constraint margins, from a closed-loop history
//! (docs/scenario.md "Plant and metrics"), and the JSON summary: the figures of a run in `run`, the
//! path's margins in `paths`, what the disturbances explain in `noise`, the summary and its
//! table in `report`.

mod noise;
mod paths;
mod report;
mod run;
#[cfg(test)]
mod tests;

pub use noise::NoiseCheck;
pub use report::Summary;
pub use run::{IterationStats, Metrics, RobotMetrics, Stats};
