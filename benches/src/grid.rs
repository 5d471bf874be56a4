//! A nonuniform grid against uniform ones on the formation's centralized controller (three
//! robots, the paper's scenario): the closed loop run with the paper's horizon of 9 s in 30
//! steps of 0.3 s ([`Centralized3`]), the same 9 s in 15 steps growing geometrically from
//! 0.3 s ([`Centralized3Geometric`]), and 15 steps of 0.3 s, 4.5 s ([`Centralized3Short`]).
//! Every loop samples at 0.3 s (the first interval of each grid) on the exact plant, full SQP
//! per update warm-started by `shift`, and scores the same closed-loop cost: the paper's stage
//! cost of every robot summed over the updates.

use formation::problems::{Centralized3, Centralized3Geometric, Centralized3Short};
use formation::scenario::{self, DT, Scenario};
use formation::sim::plant;
use ocp_runtime::{Mpc, SolveStatus};
use std::time::{Duration, Instant};

/// Updates in one closed loop: 30 s at 0.3 s, by when every grid has settled.
pub const UPDATES: usize = 100;

/// The grids compared, by name.
pub const GRIDS: [&str; 3] = [
    "uniform N = 30 (9 s)",
    "geometric N = 15 (9 s)",
    "uniform N = 15 (4.5 s)",
];

/// What one closed loop measured.
#[derive(Clone, Debug)]
pub struct ClosedLoop {
    /// The paper's stage cost of every robot, summed over the updates.
    pub cost: f64,
    /// Each update's solve time.
    pub times: Vec<Duration>,
    /// The updates that did not converge.
    pub failures: usize,
    /// The distance of the robots from their references at the end, m.
    pub final_error: f64,
}

impl ClosedLoop {
    /// The median update time.
    pub fn median(&self) -> Duration {
        let mut t = self.times.clone();
        t.sort();
        t[t.len() / 2]
    }
}

/// A solver of grid `which` (an index of [`GRIDS`]) with the formation's options.
pub fn solver(which: usize) -> Box<dyn Mpc> {
    let o = scenario::sqp_options();
    match which {
        0 => Box::new(Centralized3::solver_with(o)),
        1 => Box::new(Centralized3Geometric::solver_with(o)),
        _ => Box::new(Centralized3Short::solver_with(o)),
    }
}

/// The closed loop of `s` from the paper's start, the first guess the straight line from each
/// start to its reference in time.
pub fn closed_loop(s: &mut dyn Mpc) -> ClosedLoop {
    let sc = Scenario::paper();
    let n = s.horizon();
    s.set_params(&sc.refs.concat()).expect("finite params");
    let horizon: f64 = (0..n).map(|k| s.interval(k)).sum();
    let mut t = 0.0;
    for k in 0..=n {
        let f = t / horizon;
        let x: Vec<f64> = (0..9)
            .map(|c| {
                sc.starts[c / 3][c % 3] + f * (sc.refs[c / 3][c % 3] - sc.starts[c / 3][c % 3])
            })
            .collect();
        s.set_state_guess(k, &x).expect("finite guess");
        if k < n {
            t += s.interval(k);
        }
    }
    let mut poses = sc.starts.clone();
    let mut out = ClosedLoop {
        cost: 0.0,
        times: Vec::with_capacity(UPDATES),
        failures: 0,
        final_error: 0.0,
    };
    for _ in 0..UPDATES {
        let x0: Vec<f64> = poses.concat();
        s.set_initial_state(&x0).expect("finite state");
        let start = Instant::now();
        let ok = s.solve().is_ok_and(|r| r.status == SolveStatus::Converged);
        out.times.push(start.elapsed());
        out.failures += usize::from(!ok);
        for (i, pose) in poses.iter_mut().enumerate() {
            let u = [s.control(0)[2 * i], s.control(0)[2 * i + 1]];
            out.cost += scenario::stage_cost(pose, &sc.refs[i], &u);
            *pose = plant(pose, &u, DT);
        }
        s.shift();
    }
    out.final_error = (poses.iter().zip(&sc.refs))
        .map(|(p, r)| (p[0] - r[0]).hypot(p[1] - r[1]))
        .fold(0.0, f64::max);
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use ocp_runtime::Problem;

    /// The geometric grid covers the paper's 9 s with half its steps: its closed loop costs
    /// within 1 % of the paper's grid and ends as close to the references, where the uniform
    /// grid of as many steps (4.5 s) costs 3 % more and ends far from them.
    #[test]
    fn the_geometric_grid_keeps_the_long_horizons_cost() {
        let g = <Centralized3Geometric as Problem<9, 6, 9, { Centralized3Geometric::NC }, 0>>::GRID;
        assert!((g.iter().sum::<f64>() - 9.0).abs() < 1e-12);
        assert_eq!(g[0], DT);
        let runs: Vec<(f64, f64, usize)> = (0..3)
            .map(|i| {
                let r = closed_loop(&mut *solver(i));
                (r.cost, r.final_error, r.failures)
            })
            .collect();
        let ((long, long_end, f0), (geometric, geometric_end, f1), (short, short_end, _)) =
            (runs[0], runs[1], runs[2]);
        assert_eq!(f0 + f1, 0, "{runs:?}");
        assert!(geometric <= 1.01 * long, "{runs:?}");
        assert!((geometric_end - long_end).abs() < 0.02, "{runs:?}");
        assert!(
            short >= 1.03 * long && short_end > 2.0 * long_end,
            "{runs:?}"
        );
    }
}
