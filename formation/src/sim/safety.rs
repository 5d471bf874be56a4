//! No collision between the samples (`--safe`): the geometry behind
//! [`Centralized3Safe`](crate::problems::Centralized3Safe) and
//! [`RobotSafe`](crate::problems::RobotSafe).
//!
//! **Between the nodes.** The safe problems impose their distance and obstacle rows at the
//! nodes and, with `between(M)`, at the `M - 1` points `t_k + j dt / M` of every interval, on
//! the integrator's partial step. What the exact path can do between two such points is
//! bounded: with `v`, `omega` held, a unicycle's acceleration is `|v omega| <= A = 0.6 * 0.7`,
//! so a function `f` of the position with `|f''| <= G A` along the path loses at most
//! `G A h^2 / 8` below its values at the ends of a sub-interval of length `h = dt / M`
//! ([`dip`]). `G` is 1 for the distance to a line, 2 for the distance between two robots
//! (both accelerate) and `2 sqrt(level) / b` for an obstacle level (`b` the smaller semi-axis).
//! The rows' bounds are raised by that much, plus the integrator's error against the exact arc
//! (RK4 over at most 0.3 s: 1.2e-7 m) and the solver's tolerance (1e-6): then the realised
//! path holds the true constraint everywhere, not only at the points. The margins fall as
//! `1 / M^2`, the rows grow as `M`. Measured: `M = 2` and `M = 4` build the crate in the same
//! time (within the machine's noise; the two extra problems cost it, not their rows), and with
//! `M = 4` ([`BETWEEN`]) the margins are sub-millimetre ([`DISTANCE_MARGIN`] 0.6 mm,
//! [`LINE_MARGIN`] 0.3 mm, [`LEVEL_MARGIN`] 0.15 % of the level), so the safe runs end where
//! the paper's do.
//!
//! **Distributed.** A robot cannot keep its distance to where a neighbour *will* be: both move
//! at the same instant. Instead, for each pair and stage `k`, both robots compute the same
//! line from the same shared plans (their positions at stage `k`, the plans of the last update
//! shifted by one): the perpendicular bisector of the two positions ([`separating_line`]).
//! Each keeps `RC` plus the margin on its own side of it, at the node and at the points inside
//! the interval, and at the end of the interval also of the line of the stage before. Whatever
//! the other robot does, the two are then on opposite sides of one line over the whole first
//! interval, at least `2 RC` apart: the interval that is applied, exactly. The plans the robots
//! share keep the lines apart by `2 RC` at every stage, so a robot's own shared position is
//! always on its side of the next line. At the first update, with no plan yet, both use the
//! poses held; a first solve infeasible from the guess is tried again from rest, which the safe
//! problems always allow (the linearisation at a guess whose paths cross can be infeasible).
//!
//! **Why not the distance to the neighbour's plan?** Keeping `0.5` m from where a neighbour's
//! last plan puts it does not bound the realised distance: the neighbour replans at the same
//! instant and may move towards the robot (in the paper's run, `--share plan` alone still
//! comes to 0.4923 m). The separating line needs no promise from the other robot beyond
//! computing the same line.
//!
//! **Limits.** The guarantee is for full SQP solves that succeed (`Converged`, counted in the
//! summary): a fallback plan after a failure, an RTI iterate (which satisfies only the
//! linearised rows), a lost or late plan (`--drop`, `--timing realtime`: the two robots may
//! then compute different lines) or a restarted robot (which has lost its own last plan) void
//! it for the updates concerned. In the paper's scenario none of these happen with `--safe` in
//! process or over zenoh in lockstep.

use crate::scenario::{DT, OMEGA_BOUNDS, V_BOUNDS};

/// Sub-intervals of the safe problems' `between(M)` rows: 3 points inside each interval.
pub const BETWEEN: usize = 4;

/// How much the safe centralized problem raises the distance `2 RC` (m); the literals in
/// [`Centralized3Safe`](crate::problems::Centralized3Safe) are these.
pub const DISTANCE_MARGIN: f64 = 6e-4;

/// How much the safe problems raise the obstacle level's bound 1.
pub const LEVEL_MARGIN: f64 = 1.5e-3;

/// How much more than `RC` a safe robot keeps from a separating line (m).
pub const LINE_MARGIN: f64 = 3e-4;

/// The largest acceleration of a unicycle with its inputs held: `|v omega|` at the bounds.
pub fn max_acceleration() -> f64 {
    let v = V_BOUNDS.0.abs().max(V_BOUNDS.1.abs());
    let w = OMEGA_BOUNDS.0.abs().max(OMEGA_BOUNDS.1.abs());
    v * w
}

/// How far a function of the position whose second derivative along the path is at most
/// `gain * A` in size can fall, between two points `dt / m` apart, below the smaller of its
/// values there: `gain A (dt / m)^2 / 8`.
pub fn dip(gain: f64, m: usize) -> f64 {
    let h = DT / m as f64;
    gain * max_acceleration() * h * h / 8.0
}

/// A line `n . p = c` with unit normal `n`; robot `own` keeps `n . p - c >= clearance`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Line {
    /// Unit normal, pointing to the robot's side.
    pub n: [f64; 2],
    /// Offset: `n . p` on the line.
    pub c: f64,
}

impl Line {
    /// Signed distance of `p` from the line, positive on the robot's side.
    pub fn distance(&self, p: [f64; 2]) -> f64 {
        self.n[0] * p[0] + self.n[1] * p[1] - self.c
    }

    /// The params of the line as a [`RobotSafe`](crate::problems::RobotSafe) row takes them.
    pub fn params(&self) -> [f64; 3] {
        [self.n[0], self.n[1], self.c]
    }
}

/// The line between robot `i` at `own` and robot `j` at `other`, as robot `i` sees it: the
/// perpendicular bisector of the two positions, its normal towards `own`. Robot `j` computes
/// the same line with the opposite normal. Should the two positions coincide (shared plans
/// never do), the line is `x = own x`, its normal along `+x` for the lower index, so that the
/// two robots still agree.
pub fn separating_line(i: usize, own: [f64; 2], j: usize, other: [f64; 2]) -> Line {
    let d = [own[0] - other[0], own[1] - other[1]];
    let len = d[0].hypot(d[1]);
    let n = if len > 1e-12 {
        [d[0] / len, d[1] / len]
    } else if i < j {
        [1.0, 0.0]
    } else {
        [-1.0, 0.0]
    };
    let mid = [0.5 * (own[0] + other[0]), 0.5 * (own[1] + other[1])];
    Line {
        n,
        c: n[0] * mid[0] + n[1] * mid[1],
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scenario::RC;
    use crate::sim::plant::{Pose, arc};

    fn position(x: &Pose) -> [f64; 2] {
        [x[0], x[1]]
    }

    #[test]
    fn the_bisector_of_two_positions_by_hand() {
        // Robots at (1, 1) and (1, 2): the line y = 1.5, robot 0 below it.
        let l = separating_line(0, [1.0, 1.0], 1, [1.0, 2.0]);
        assert_eq!(
            l,
            Line {
                n: [0.0, -1.0],
                c: -1.5
            }
        );
        assert_eq!(l.distance([1.0, 1.0]), 0.5);
        assert_eq!(l.params(), [0.0, -1.0, -1.5]);
        // The other robot's line is the same, facing the other way.
        let m = separating_line(1, [1.0, 2.0], 0, [1.0, 1.0]);
        assert_eq!((m.n, m.c), ([0.0, 1.0], 1.5));
        // (0, 0) and (3, 4): normal (-0.6, -0.8), midpoint (1.5, 2), c = -2.5.
        let l = separating_line(2, [0.0, 0.0], 0, [3.0, 4.0]);
        assert!((l.n[0] + 0.6).abs() < 1e-15 && (l.n[1] + 0.8).abs() < 1e-15);
        assert!((l.c + 2.5).abs() < 1e-15);
        assert!((l.distance([0.0, 0.0]) - 2.5).abs() < 1e-15);
        assert!(l.distance([1.5, 2.0]).abs() < 1e-15);
    }

    #[test]
    fn coinciding_positions_still_give_one_line_for_both() {
        let a = separating_line(0, [2.0, 3.0], 1, [2.0, 3.0]);
        let b = separating_line(1, [2.0, 3.0], 0, [2.0, 3.0]);
        assert_eq!((a.n, a.c), ([1.0, 0.0], 2.0));
        assert_eq!((b.n, b.c), ([-1.0, 0.0], -2.0));
    }

    #[test]
    fn two_robots_on_their_sides_are_two_clearances_apart() {
        // Wherever each robot is on its side of the shared line by RC, they are 2 RC apart.
        let l = separating_line(0, [0.3, -0.2], 1, [1.1, 0.9]);
        let m = separating_line(1, [1.1, 0.9], 0, [0.3, -0.2]);
        for t in 0..50 {
            let s = t as f64 * 0.37;
            let along = [-l.n[1], l.n[0]];
            let p = [
                l.n[0] * (l.c + RC) + along[0] * s.sin() * 3.0,
                l.n[1] * (l.c + RC) + along[1] * s.sin() * 3.0,
            ];
            let q = [
                m.n[0] * (m.c + RC) + along[0] * s.cos() * 2.0,
                m.n[1] * (m.c + RC) + along[1] * s.cos() * 2.0,
            ];
            assert!((l.distance(p) - RC).abs() < 1e-12);
            assert!((m.distance(q) - RC).abs() < 1e-12);
            assert!((p[0] - q[0]).hypot(p[1] - q[1]) >= 2.0 * RC - 1e-12);
        }
    }

    /// The bound of [`dip`] against the exact arcs: the distance to a line, sampled finely
    /// between two points `dt / M` apart, never falls below the smaller end value by more.
    #[test]
    fn the_dip_bound_holds_on_exact_arcs() {
        assert_eq!(max_acceleration(), 0.6 * 0.7);
        assert!((dip(1.0, 4) - 0.42 * 0.075 * 0.075 / 8.0).abs() < 1e-18);
        assert!((dip(1.0, 2) - 0.42 * 0.15 * 0.15 / 8.0).abs() < 1e-18);
        let h = DT / BETWEEN as f64;
        let mut worst: f64 = 0.0;
        for (v, w) in [(0.6, 0.7), (0.6, -0.7), (-0.25, 0.7), (0.3, 0.2)] {
            // Among the headings, the one tangent to the line y = 0 half-way through the
            // sub-interval, turning away from it: the dip of the line's distance is largest.
            for th in [0.0, 0.4, 1.3, 2.9, -0.5 * w * h] {
                for n in [[1.0, 0.0], [0.0, 1.0], [0.0, -1.0], [0.6, -0.8]] {
                    let line = Line { n, c: 0.0 };
                    let x0 = [0.0, 0.0, th];
                    let pts: Vec<Pose> = arc(&x0, &[v, w], h, 200).collect();
                    let ends = line
                        .distance(position(&pts[0]))
                        .min(line.distance(position(&pts[200])));
                    let low = pts
                        .iter()
                        .map(|p| line.distance(position(p)))
                        .fold(f64::INFINITY, f64::min);
                    worst = worst.max(ends - low);
                }
            }
        }
        assert!(worst <= dip(1.0, BETWEEN) + 1e-15, "{worst}");
        // The bound is tight: at full speed and turn, perpendicular to the line, it is reached.
        assert!(worst >= 0.99 * dip(1.0, BETWEEN), "{worst}");
    }

    /// The margins written in the safe problems (the macro needs literals) cover the dips, the
    /// integrator's error against the exact arc and the solver's tolerance.
    #[test]
    fn the_safe_problems_margins_cover_the_dips() {
        let (rk4, tol) = (1.3e-7, crate::scenario::KKT_TOL);
        assert!(dip(1.0, BETWEEN) + rk4 + tol <= LINE_MARGIN, "line");
        assert!(
            dip(2.0, BETWEEN) + 2.0 * rk4 + tol <= DISTANCE_MARGIN,
            "distance"
        );
        // Obstacle level: gradient at most 2 sqrt(level) / b; within one sub-interval of a
        // point at level <= 1 + LEVEL_MARGIN the level stays below 1.5 (speed 0.6).
        let (b, top) = (0.5, 1.2f64);
        let gain = 2.0 * top.sqrt() / b;
        assert!(1.0 + LEVEL_MARGIN + gain * 0.6 * DT / BETWEEN as f64 <= top);
        assert!(
            dip(gain, BETWEEN) + gain * rk4 + tol <= LEVEL_MARGIN,
            "level"
        );
    }

    /// The safe problems' rows: the paper's, the distance and obstacle ones each followed by
    /// their 3 points inside the interval (`between(4)`), with the margins of
    /// [`crate::sim::safety`]; a safe robot's neighbours are lines, `n . p - c >= RC + margin`.
    #[test]
    fn safe_problems_hold_their_rows_in_the_middle_of_each_interval_with_the_margins() {
        use crate::problems::{Centralized3Safe, RobotSafe};
        use crate::scenario::OBSTACLES;
        use ocp_runtime::ConstraintKind::{Mixed, State};
        use ocp_runtime::Problem;
        use ocp_runtime::nalgebra::SVector;
        const NCS: usize = Centralized3Safe::NC;
        assert_eq!(NCS, 3 * (4 + 2 * 4) + 3 * 4);
        let x =
            SVector::<f64, 9>::from_column_slice(&[1.0, 1.0, 0.0, 2.0, 5.0, 0.5, 4.0, 3.0, 1.0]);
        let u = SVector::<f64, 6>::from_column_slice(&[0.4, 0.3, -0.2, 0.1, 0.6, -0.7]);
        let p = SVector::<f64, 9>::zeros();
        let mut g = SVector::<f64, NCS>::zeros();
        let (mut lo, mut hi) = (SVector::<f64, NCS>::zeros(), SVector::<f64, NCS>::zeros());
        <Centralized3Safe as Problem<9, 6, 9, NCS, 0>>::constraints(&x, &u, &p, &mut g);
        <Centralized3Safe as Problem<9, 6, 9, NCS, 0>>::constraint_bounds(&p, &mut lo, &mut hi);
        let kinds = <Centralized3Safe as Problem<9, 6, 9, NCS, 0>>::CONSTRAINT_KINDS;
        // Robot 1's obstacle rows: node, then the points j dt / 4 of the interval.
        assert_eq!(
            kinds[4..12],
            [State, Mixed, Mixed, Mixed, State, Mixed, Mixed, Mixed]
        );
        assert!((g[4] - OBSTACLES[0].level(1.0, 1.0)).abs() < 1e-12);
        for j in 1..4 {
            let at = crate::sim::plant::plant(&[1.0, 1.0, 0.0], &[0.4, 0.3], 0.075 * j as f64);
            let want = OBSTACLES[0].level(at[0], at[1]);
            assert!((g[4 + j] - want).abs() < 1e-6, "RK4 partial step {j}");
        }
        for r in 4..12 {
            assert_eq!(
                (lo[r], hi[r]),
                (1.0 + LEVEL_MARGIN, f64::INFINITY),
                "row {r}"
            );
        }
        let d = (2.0 * RC + DISTANCE_MARGIN).powi(2);
        for r in NCS - 12..NCS {
            assert!((lo[r] - d).abs() < 1e-15, "row {r}");
        }
        assert!(
            (g[NCS - 12] - 17.0).abs() < 1e-12,
            "robots 1 and 2 at the node"
        );

        const NCR: usize = RobotSafe::NC;
        assert_eq!(NCR, 4 + 2 * 4 + 2 * 5);
        // Neighbour 1: the line y = 1.5 below the robot; the previous line x = 0.5.
        let mut p = SVector::<f64, 15>::zeros();
        p.as_mut_slice()[3..9].copy_from_slice(&[0.0, 1.0, 1.5, 1.0, 0.0, 0.5]);
        let x = SVector::<f64, 3>::new(1.0, 2.0, 0.0);
        let u = SVector::<f64, 2>::new(0.6, 0.0);
        let mut g = SVector::<f64, NCR>::zeros();
        let (mut lo, mut hi) = (SVector::<f64, NCR>::zeros(), SVector::<f64, NCR>::zeros());
        <RobotSafe as Problem<3, 2, 15, NCR, 0>>::constraints(&x, &u, &p, &mut g);
        <RobotSafe as Problem<3, 2, 15, NCR, 0>>::constraint_bounds(&p, &mut lo, &mut hi);
        // Rows 12..: line (node, then 3 points 0.045 m apart along x), previous line (node).
        for r in 12..17 {
            assert!((g[r] - 0.5).abs() < 1e-12, "row {r}: {}", g[r]);
        }
        for r in 12..NCR {
            assert_eq!((lo[r], hi[r]), (RC + LINE_MARGIN, f64::INFINITY), "row {r}");
        }
        let p2 = {
            let mut q = p;
            q.as_mut_slice()[3..6].copy_from_slice(&[1.0, 0.0, 0.0]);
            q
        };
        <RobotSafe as Problem<3, 2, 15, NCR, 0>>::constraints(&x, &u, &p2, &mut g);
        for j in 0..4 {
            let want = 1.0 + 0.045 * j as f64;
            assert!((g[12 + j] - want).abs() < 1e-12, "point {j}: {}", g[12 + j]);
        }
    }
}
