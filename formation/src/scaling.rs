//! The scaling study, beyond the paper: the scenario family ([`Scenario::family`]) for 3, 6 and
//! 10 robots, each size compiled into its own problems ([`crate::problems::Robots`]), and the
//! time per update of the centralized and the distributed controller against the number of
//! robots `K`, with the growth exponent of each: the least-squares slope of `log(mean time)`
//! against `log(K)`.
//!
//! The distributed controller's time per update is that of its slowest robot (every robot on
//! its own processor, solving at the same instant), and also reported summed over the robots
//! (all robots on one processor).
//!
//! [`Scenario::family`]: crate::scenario::Scenario::family

use crate::config::{ControllerKind, Mode};
use crate::metrics::{Metrics, Stats};
use crate::sim::History;
use std::fmt::Write as _;
use std::io::{self, Write};

/// One line of the study: one controller on one scenario size, over a whole closed loop.
#[derive(Clone, Debug, PartialEq)]
pub struct ScalingRow {
    /// Number of robots `K`.
    pub robots: usize,
    /// Which controller.
    pub controller: ControllerKind,
    /// Full SQP or RTI after the first update.
    pub mode: Mode,
    /// Closed-loop updates.
    pub updates: usize,
    /// Solve time per update in ms; for the distributed controller the slowest robot's.
    pub time_ms: Stats,
    /// Distributed controller only: solve time per update summed over the robots, in ms.
    pub time_ms_sum: Option<Stats>,
    /// Mean SQP iterations per update (the largest over the robots if distributed).
    pub sqp_iterations: f64,
    /// Solves that returned an error (the shifted previous plan was applied).
    pub qp_failures: usize,
    /// Solves that returned without converging.
    pub unconverged: usize,
    /// Largest final position error over the robots, in m.
    pub max_position_error: f64,
    /// Smallest distance between two robot centres at the nodes, in m.
    pub min_distance: f64,
    /// Largest constraint violation at the nodes (0 when all hold).
    pub max_violation: f64,
}

impl ScalingRow {
    /// The line of one run.
    pub fn of(h: &History) -> Self {
        let m = Metrics::of(h);
        Self {
            robots: h.robots(),
            controller: h.controller,
            mode: h.mode,
            updates: m.updates,
            time_ms: m.time_ms,
            time_ms_sum: m.time_ms_sum,
            sqp_iterations: m.sqp_iterations.mean,
            qp_failures: m.qp_failures,
            unconverged: m.unconverged,
            max_position_error: m.max_position_error(),
            min_distance: m.min_distance,
            max_violation: m.max_violation,
        }
    }
}

/// One curve of the study: a controller, a mode, and which time per update.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Series {
    /// Which controller.
    pub controller: ControllerKind,
    /// Full SQP or RTI.
    pub mode: Mode,
    /// Distributed only: the time summed over the robots instead of the slowest robot's.
    pub summed: bool,
}

impl Series {
    /// A short label, e.g. `distributed sqp (sum over robots)`.
    pub fn label(&self) -> String {
        let which = match (self.controller, self.summed) {
            (ControllerKind::Distributed, false) => " (slowest robot)",
            (ControllerKind::Distributed, true) => " (sum over robots)",
            (ControllerKind::Centralized, _) => "",
        };
        format!("{} {}{which}", self.controller, self.mode)
    }

    /// The time per update of this series in a row (ms), if the row belongs to it.
    pub fn time_ms(&self, row: &ScalingRow) -> Option<Stats> {
        if row.controller != self.controller || row.mode != self.mode {
            return None;
        }
        if self.summed {
            row.time_ms_sum
        } else {
            Some(row.time_ms)
        }
    }

    /// The mean time per update of this series in a row (ms), if the row belongs to it.
    pub fn mean_ms(&self, row: &ScalingRow) -> Option<f64> {
        self.time_ms(row).map(|s| s.mean)
    }
}

/// The least-squares slope of `log(y)` against `log(x)`: the exponent `p` of `y ~ c x^p`.
/// `None` with fewer than two distinct `x` or a point that is not positive and finite.
///
/// ```
/// use formation::scaling::growth_exponent;
/// let p = growth_exponent(&[(3.0, 2.0 * 27.0), (6.0, 2.0 * 216.0), (10.0, 2.0 * 1000.0)]);
/// assert!((p.unwrap() - 3.0).abs() < 1e-12);
/// assert_eq!(growth_exponent(&[(3.0, 1.0)]), None);
/// ```
pub fn growth_exponent(points: &[(f64, f64)]) -> Option<f64> {
    let ok = |v: f64| v.is_finite() && v > 0.0;
    if points.iter().any(|&(x, y)| !ok(x) || !ok(y)) {
        return None;
    }
    let n = points.len() as f64;
    let (lx, ly): (Vec<f64>, Vec<f64>) = points.iter().map(|(x, y)| (x.ln(), y.ln())).unzip();
    let mx = lx.iter().sum::<f64>() / n;
    let my = ly.iter().sum::<f64>() / n;
    let sxx: f64 = lx.iter().map(|x| (x - mx).powi(2)).sum();
    let sxy: f64 = lx.iter().zip(&ly).map(|(x, y)| (x - mx) * (y - my)).sum();
    (sxx > 1e-12).then(|| sxy / sxx)
}

/// The study: its lines, in the order run.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Study {
    /// One line per run.
    pub rows: Vec<ScalingRow>,
}

impl Study {
    /// The study of the given runs.
    pub fn of<'a>(runs: impl IntoIterator<Item = &'a History>) -> Self {
        Self {
            rows: runs.into_iter().map(ScalingRow::of).collect(),
        }
    }

    /// The curves present, centralized first, then distributed (slowest robot, then summed),
    /// SQP before RTI.
    pub fn series(&self) -> Vec<Series> {
        let mut out = Vec::new();
        for mode in [Mode::Sqp, Mode::Rti] {
            for (controller, summed) in [
                (ControllerKind::Centralized, false),
                (ControllerKind::Distributed, false),
                (ControllerKind::Distributed, true),
            ] {
                let s = Series {
                    controller,
                    mode,
                    summed,
                };
                if self.rows.iter().any(|r| s.mean_ms(r).is_some()) {
                    out.push(s);
                }
            }
        }
        out
    }

    /// The points `(K, statistic of the ms per update)` of a curve, by increasing `K`.
    fn points_of(&self, s: Series, stat: fn(&Stats) -> f64) -> Vec<(f64, f64)> {
        let mut p: Vec<(f64, f64)> = self
            .rows
            .iter()
            .filter_map(|r| s.time_ms(r).map(|t| (r.robots as f64, stat(&t))))
            .collect();
        p.sort_by(|a, b| a.0.total_cmp(&b.0));
        p
    }

    /// The points `(K, mean ms per update)` of a curve, by increasing `K`.
    pub fn points(&self, s: Series) -> Vec<(f64, f64)> {
        self.points_of(s, |t| t.mean)
    }

    /// The growth exponent of a curve: [`growth_exponent`] of its mean times.
    pub fn exponent(&self, s: Series) -> Option<f64> {
        growth_exponent(&self.points(s))
    }

    /// The growth exponent of a curve's median times, which a machine shared with other work
    /// disturbs less than the mean.
    pub fn median_exponent(&self, s: Series) -> Option<f64> {
        growth_exponent(&self.points_of(s, |t| t.median))
    }

    /// The table of the study, then the growth exponents.
    pub fn table(&self) -> String {
        let mut t = String::new();
        let _ = writeln!(
            t,
            "Scaling: time per update against the number of robots K (distributed: slowest \
             robot, and summed over the robots)"
        );
        let _ = writeln!(
            t,
            "{:>3} {:<12}{:<5}{:>9}{:>9}{:>9}{:>10}{:>7}{:>6}{:>7}{:>9}{:>9}{:>10}",
            "K",
            "controller",
            "mode",
            "mean ms",
            "med ms",
            "max ms",
            "sum ms",
            "SQP it",
            "fail",
            "unconv",
            "max err",
            "min d",
            "violation"
        );
        for r in &self.rows {
            let sum = r
                .time_ms_sum
                .map_or_else(|| "-".to_string(), |s| format!("{:.3}", s.mean));
            let _ = writeln!(
                t,
                "{:>3} {:<12}{:<5}{:>9.3}{:>9.3}{:>9.3}{:>10}{:>7.2}{:>6}{:>7}{:>9.4}{:>9.4}{:>10.1e}",
                r.robots,
                r.controller.name(),
                r.mode.name(),
                r.time_ms.mean,
                r.time_ms.median,
                r.time_ms.max,
                sum,
                r.sqp_iterations,
                r.qp_failures,
                r.unconverged,
                r.max_position_error,
                r.min_distance,
                r.max_violation
            );
        }
        let _ = writeln!(
            t,
            "\nGrowth exponents p, time per update ~ K^p (least-squares slope of log time \
             against log K):"
        );
        let show = |p: Option<f64>| p.map_or_else(|| "n/a".to_string(), |p| format!("{p:.2}"));
        for s in self.series() {
            let _ = writeln!(
                t,
                "  {:<38} p = {} (mean), {} (median)",
                s.label(),
                show(self.exponent(s)),
                show(self.median_exponent(s))
            );
        }
        t
    }

    /// Writes the study as CSV, one line per run: `robots, controller, mode, updates`, the time
    /// per update in ms (`mean, median, max`; for the distributed controller the slowest
    /// robot's, then summed over the robots, empty for the centralized one), the mean SQP
    /// iterations, the failed and unconverged solves, the largest final position error, the
    /// smallest distance and the largest violation at the nodes.
    pub fn write_csv(&self, mut w: impl Write) -> io::Result<()> {
        writeln!(
            w,
            "robots,controller,mode,updates,time_ms_mean,time_ms_median,time_ms_max,\
             time_ms_sum_mean,time_ms_sum_median,time_ms_sum_max,sqp_iterations_mean,\
             qp_failures,unconverged,max_position_error,min_distance,max_violation"
        )?;
        for r in &self.rows {
            let sum = r.time_ms_sum.map_or_else(
                || ",,".to_string(),
                |s| format!("{:.4},{:.4},{:.4}", s.mean, s.median, s.max),
            );
            writeln!(
                w,
                "{},{},{},{},{:.4},{:.4},{:.4},{sum},{:.3},{},{},{:.6},{:.6},{:.3e}",
                r.robots,
                r.controller.name(),
                r.mode.name(),
                r.updates,
                r.time_ms.mean,
                r.time_ms.median,
                r.time_ms.max,
                r.sqp_iterations,
                r.qp_failures,
                r.unconverged,
                r.max_position_error,
                r.min_distance,
                r.max_violation
            )?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn row(robots: usize, controller: ControllerKind, mean: f64) -> ScalingRow {
        let stats = |m: f64| Stats {
            mean: m,
            median: m,
            max: 2.0 * m,
        };
        ScalingRow {
            robots,
            controller,
            mode: Mode::Sqp,
            updates: 200,
            time_ms: stats(mean),
            time_ms_sum: (controller == ControllerKind::Distributed)
                .then(|| stats(mean * robots as f64)),
            sqp_iterations: 3.0,
            qp_failures: 0,
            unconverged: 0,
            max_position_error: 0.1,
            min_distance: 0.6,
            max_violation: 0.0,
        }
    }

    fn study() -> Study {
        let mut rows = Vec::new();
        for k in [3, 6, 10] {
            let kf = k as f64;
            rows.push(row(k, ControllerKind::Centralized, 0.1 * kf.powi(3)));
            rows.push(row(k, ControllerKind::Distributed, 0.2 * kf.powf(0.5)));
        }
        Study { rows }
    }

    #[test]
    fn exponents_of_power_laws() {
        let s = study();
        let series = s.series();
        assert_eq!(series.len(), 3);
        let p: Vec<f64> = series.iter().map(|&c| s.exponent(c).unwrap()).collect();
        assert!((p[0] - 3.0).abs() < 1e-12, "centralized {}", p[0]);
        assert!((p[1] - 0.5).abs() < 1e-12, "distributed {}", p[1]);
        assert!((p[2] - 1.5).abs() < 1e-12, "distributed, summed {}", p[2]);
        assert_eq!(s.points(series[0])[2], (10.0, 100.0));
        assert!(series[2].label().contains("sum over robots"));
    }

    #[test]
    fn exponent_needs_two_positive_sizes() {
        assert_eq!(growth_exponent(&[]), None);
        assert_eq!(growth_exponent(&[(3.0, 1.0), (3.0, 2.0)]), None);
        assert_eq!(growth_exponent(&[(3.0, 1.0), (6.0, 0.0)]), None);
        assert_eq!(growth_exponent(&[(3.0, 1.0), (6.0, f64::NAN)]), None);
        let p = growth_exponent(&[(2.0, 1.0), (4.0, 2.0)]).unwrap();
        assert!((p - 1.0).abs() < 1e-12);
    }

    #[test]
    fn table_and_csv_have_one_line_per_run() {
        let s = study();
        let t = s.table();
        assert!(t.contains("p = 3.00 (mean), 3.00 (median)"), "{t}");
        assert!(t.contains("p = 0.50") && t.contains("p = 1.50"), "{t}");
        let mut out = Vec::new();
        s.write_csv(&mut out).unwrap();
        let text = String::from_utf8(out).unwrap();
        let lines: Vec<&str> = text.lines().collect();
        assert_eq!(lines.len(), 1 + 6);
        let cols = lines[0].split(',').count();
        assert_eq!(cols, 16);
        assert!(lines.iter().all(|l| l.split(',').count() == cols), "{text}");
        assert!(lines[1].starts_with("3,centralized,sqp,200,2.7000,"));
        assert!(lines[2].starts_with("3,distributed,sqp,200,"));
    }
}
