//! The optimal control problems, declared with `ocp!`: the paper's ([`Centralized3`],
//! [`Robot`]), their versions with soft distance and obstacle constraints ([`Centralized3Soft`],
//! [`RobotSoft`]), their versions that hold the distance and obstacle constraints between the
//! samples too ([`Centralized3Safe`], [`RobotSafe`]: `between(M)` rows) and those of the
//! scaling study, for 6 and 10 robots ([`Centralized6`],
//! [`Robot6`], [`Centralized10`], [`Robot10`]).
//!
//! The numbers are those of [`crate::scenario`] (the macro needs literals); the unit tests below
//! check both against each other. Each fleet size is a separate problem, compiled into its own
//! solver: the dimensions are type parameters of the generated code.

use crate::scenario::Scenario;
use ocp_runtime::ocp;

/// Declares the centralized problem of a scenario family member ([`Scenario::family`]) for `$k`
/// robots, with the map's `y` range `0..=$ymax`, optionally a `hessian` setting and optionally
/// soft distance and obstacle constraints (`soft(l1 = .., l2 = ..)`, the DSL's weights): the one
/// declaration of the model (paper, eq. 4-11) behind [`Centralized3`], [`Centralized6`],
/// [`Centralized10`] and [`Centralized3Soft`]. With `grid(horizon = N, dt = [..])` (and no
/// soft or safe rows), the horizon and the grid are those instead of the paper's 30 steps of
/// 0.3 s.
macro_rules! centralized {
    ($(#[doc = $doc:tt])* $name:ident, robots = $k:tt, map_y_max = $ymax:tt
     $(, hessian = $hessian:ident)? $(, soft(l1 = $l1:tt, l2 = $l2:tt))?
     $(, safe(between = $m:tt, distance = $dm:tt, level = $lm:tt))?) => {
        centralized! { @grid [30] [0.3] $(#[doc = $doc])* $name, robots = $k, map_y_max = $ymax
            $(, hessian = $hessian)? $(, soft(l1 = $l1, l2 = $l2))?
            $(, safe(between = $m, distance = $dm, level = $lm))? }
    };
    ($(#[doc = $doc:tt])* $name:ident, robots = $k:tt, map_y_max = $ymax:tt,
     hessian = $hessian:ident, soft(l1 = $l1:tt, l2 = $l2:tt), margin = $mg:tt) => {
        centralized! { @grid [30] [0.3] $(#[doc = $doc])* $name, robots = $k,
            map_y_max = $ymax, hessian = $hessian, soft(l1 = $l1, l2 = $l2), margin = $mg }
    };
    ($(#[doc = $doc:tt])* $name:ident, robots = $k:tt, map_y_max = $ymax:tt,
     hessian = $hessian:ident, grid(horizon = $n:tt, dt = [$($dt:tt)+])) => {
        centralized! { @grid [$n] [$($dt)+] $(#[doc = $doc])* $name, robots = $k,
            map_y_max = $ymax, hessian = $hessian }
    };
    (@grid [$n:tt] [$($dt:tt)+] $(#[doc = $doc:tt])* $name:ident, robots = $k:tt,
     map_y_max = $ymax:tt $(, hessian = $hessian:ident)? $(, soft(l1 = $l1:tt, l2 = $l2:tt))?
     $(, margin = $mg:tt)? $(, safe(between = $m:tt, distance = $dm:tt, level = $lm:tt))?) => {
        ocp! {
            $(#[doc = $doc])*
            pub problem $name {
                const K = $k;
                const RC = 0.25;
                const YMAX = $ymax;
                states   [x, y, theta; K];
                controls [v, omega; K];
                params   [xr, yr, thr; K];
                horizon  $n;
                dt       $($dt)+;
                integrator rk4;
                $(hessian $hessian;)?

                dynamics {
                    for i in 0..K {
                        dot(x[i])     = v[i] * cos(theta[i]);
                        dot(y[i])     = v[i] * sin(theta[i]);
                        dot(theta[i]) = omega[i];
                    }
                }

                minimize {
                    for i in 0..K {
                        stage += 0.5 * sq(x[i] - xr[i]) + 2.0 * sq(y[i] - yr[i])
                               + 0.5 * sq(theta[i] - thr[i])
                               + 20.0 * sq(v[i]) + 60.0 * sq(omega[i]);
                        terminal += 0.5 * (0.5 * sq(x[i] - xr[i]) + 2.0 * sq(y[i] - yr[i])
                                         + 0.5 * sq(theta[i] - thr[i]));
                    }
                }

                subject_to {
                    for i in 0..K {
                        v[i] in -0.25..=0.6;
                        omega[i] in -0.7..=0.7;
                        x[i] in 0.0..=8.0;
                        y[i] in 0.0..=YMAX;
                        sq(x[i] - 3.0) / sq(1.5) + sq(y[i] - 1.5) / sq(0.5) >= 1.0 $(+ $lm)?
                            $(, soft(l1 = $l1, l2 = $l2))? $(, between($m))?;
                        sq(x[i] - 3.5) / sq(1.5) + sq(y[i] - 6.5) / sq(0.5) >= 1.0 $(+ $lm)?
                            $(, soft(l1 = $l1, l2 = $l2))? $(, between($m))?;
                    }
                    for i in 0..K, j in (i + 1)..K {
                        sq(x[i] - x[j]) + sq(y[i] - y[j]) >= sq(2.0 * RC $(+ $dm)? $(+ $mg)?)
                            $(, soft(l1 = $l1, l2 = $l2))? $(, between($m))?;
                    }
                }
            }
        }
    };
}

/// Declares one robot's problem of the distributed scheme for a scenario family member, with
/// `$k - 1` neighbours as per-stage params, the map's `y` range `0..=$ymax`, optionally a
/// `hessian` setting and optionally soft distance and obstacle constraints: the one declaration
/// behind [`Robot`], [`Robot6`], [`Robot10`] and [`RobotSoft`]. With `safe(between = M, line =
/// e, level = l)` instead, the neighbours are separating lines (two per neighbour and stage,
/// see [`RobotSafe`]) and the obstacle and line rows also hold at `M - 1` points inside each
/// interval, with margins `e` (m) and `l` (level) for what the path does between the points.
macro_rules! robot {
    ($(#[doc = $doc:tt])* $name:ident, robots = $k:tt, map_y_max = $ymax:tt
     $(, hessian = $hessian:ident)? $(, soft(l1 = $l1:tt, l2 = $l2:tt))?) => {
        robot! { @body [$(#[doc = $doc])*] $name, $k, $ymax, [$(hessian $hessian;)?]
            [params [ox, oy; M];]
            [$(, soft(l1 = $l1, l2 = $l2))?]
            [for j in 0..M {
                sq(x - ox[j]) + sq(y - oy[j]) >= sq(2.0 * RC)
                    $(, soft(l1 = $l1, l2 = $l2))?;
            }]
        }
    };
    ($(#[doc = $doc:tt])* $name:ident, robots = $k:tt, map_y_max = $ymax:tt,
     safe(between = $m:tt, line = $e:tt, level = $lm:tt)) => {
        robot! { @body [$(#[doc = $doc])*] $name, $k, $ymax, []
            [params [nx, ny, c, pnx, pny, pc; M];]
            [+ $lm, between($m)]
            [for j in 0..M {
                nx[j] * x + ny[j] * y - c[j] >= RC + $e, between($m);
                pnx[j] * x + pny[j] * y - pc[j] >= RC + $e;
            }]
        }
    };
    (@body [$($attr:tt)*] $name:ident, $k:tt, $ymax:tt, [$($hessian:tt)*]
     [$($neighbours:tt)*] [$($obstacle:tt)*] [$($rows:tt)*]) => {
        ocp! {
            $($attr)*
            pub problem $name {
                const M = $k - 1;
                const RC = 0.25;
                const YMAX = $ymax;
                states   [x, y, theta];
                controls [v, omega];
                params   [xr, yr, thr];
                $($neighbours)*
                horizon  30;
                dt       0.3;
                integrator rk4;
                $($hessian)*

                dynamics {
                    dot(x)     = v * cos(theta);
                    dot(y)     = v * sin(theta);
                    dot(theta) = omega;
                }

                minimize {
                    stage += 0.5 * sq(x - xr) + 2.0 * sq(y - yr) + 0.5 * sq(theta - thr)
                           + 20.0 * sq(v) + 60.0 * sq(omega);
                    terminal += 0.5 * (0.5 * sq(x - xr) + 2.0 * sq(y - yr) + 0.5 * sq(theta - thr));
                }

                subject_to {
                    v in -0.25..=0.6;
                    omega in -0.7..=0.7;
                    x in 0.0..=8.0;
                    y in 0.0..=YMAX;
                    sq(x - 3.0) / sq(1.5) + sq(y - 1.5) / sq(0.5) >= 1.0 $($obstacle)*;
                    sq(x - 3.5) / sq(1.5) + sq(y - 6.5) / sq(0.5) >= 1.0 $($obstacle)*;
                    $($rows)*
                }
            }
        }
    };
}

centralized! {
    /// The centralized problem (paper, eq. 4-11): the augmented model of three unicycles, their
    /// reference poses as params, all pairwise distance constraints, both ellipses, map and input
    /// bounds. Explicit RK4, one step per interval (docs/scenario.md). With the Lagrangian
    /// Hessian, for `HessianApprox::Exact`.
    Centralized3, robots = 3, map_y_max = 8.0, hessian = exact
}

robot! {
    /// One robot of the distributed scheme (paper, Sec. III-B): its own pose and reference
    /// (`xr, yr, thr`), and the predicted positions of the two other robots as per-stage params
    /// (`ox[j], oy[j]` at stage `k` is robot `j`'s predicted position at time `k dt`), with the
    /// same weights, bounds and obstacles as [`Centralized3`](crate::problems::Centralized3).
    /// With the Lagrangian Hessian, for `HessianApprox::Exact`.
    Robot, robots = 3, map_y_max = 8.0, hessian = exact
}

centralized! {
    /// [`Centralized3`](crate::problems::Centralized3) with soft distance and obstacle
    /// constraints, `, soft(l1 = 1000.0, l2 = 100.0)` on each: the exact l1 penalty keeps the
    /// hard solution wherever it exists, and the problem stays feasible when noise or mismatch
    /// put a measured pose inside a constraint (`--soft`). Map and input bounds stay hard.
    Centralized3Soft, robots = 3, map_y_max = 8.0, hessian = exact, soft(l1 = 1000.0, l2 = 100.0)
}

robot! {
    /// [`Robot`](crate::problems::Robot) with soft distance and obstacle constraints, as
    /// [`Centralized3Soft`](crate::problems::Centralized3Soft).
    RobotSoft, robots = 3, map_y_max = 8.0, hessian = exact, soft(l1 = 1000.0, l2 = 100.0)
}

centralized! {
    /// [`Centralized3`](crate::problems::Centralized3) that holds its distance and obstacle
    /// constraints along the whole path, not only at the nodes (`--safe`): each of those rows
    /// also holds at the 3 points `t_k + j dt / 4` inside every interval (`, between(4)`), with
    /// the bounds raised by what the exact path can lose between two such points
    /// ([`crate::sim::safety`]: 6e-4 m on the distance `2 RC`, 1.5e-3 on the obstacle level).
    /// Gauss-Newton Hessian only.
    Centralized3Safe, robots = 3, map_y_max = 8.0,
        safe(between = 4, distance = 6e-4, level = 1.5e-3)
}

robot! {
    /// One robot of the distributed scheme that cannot collide (`--safe`, with plans shared):
    /// for each neighbour `j` and stage `k`, the separating line of the two robots' shared plans
    /// at stage `k` (`nx[j] x + ny[j] y = c[j]`, unit normal towards this robot; both robots
    /// compute it from the same plans, [`crate::sim::safety::separating_line`]) and the line of
    /// stage `k - 1` (`pnx, pny, pc`: the end of the previous interval). The robot keeps
    /// `RC + 3e-4` m on its side of the line at the node and, with the obstacle rows, at the 3
    /// points inside the interval (`between(4)`); the margin covers what the exact path can
    /// lose between the points. Gauss-Newton Hessian only.
    RobotSafe, robots = 3, map_y_max = 8.0, safe(between = 4, line = 3e-4, level = 1.5e-3)
}

centralized! {
    /// [`Centralized3Soft`](crate::problems::Centralized3Soft) with its distance rows raised
    /// by 2 cm, three times the error of the pose estimates it is fed in
    /// [`crate::estimate::closed_loop`], so that the true poses keep `2 RC`.
    Centralized3Margin, robots = 3, map_y_max = 8.0, hessian = exact,
    soft(l1 = 1000.0, l2 = 100.0), margin = 0.02
}

centralized! {
    /// [`Centralized3`](crate::problems::Centralized3) over the same 9 s in 15 steps: 0.3 s
    /// first, each step 1.0927 times the one before (fine near now, coarse far ahead), for the
    /// grid study of the benches.
    Centralized3Geometric, robots = 3, map_y_max = 8.0, hessian = exact,
    grid(horizon = 15, dt = [geometric(0.3, 1.0927367728116395)])
}

centralized! {
    /// [`Centralized3`](crate::problems::Centralized3) over 15 steps of 0.3 s (4.5 s), the
    /// uniform grid with as many steps as
    /// [`Centralized3Geometric`](crate::problems::Centralized3Geometric).
    Centralized3Short, robots = 3, map_y_max = 8.0, hessian = exact,
    grid(horizon = 15, dt = [0.3])
}

centralized! {
    /// The centralized problem of the 6-robot scenario (`Scenario::family(6)`): as
    /// [`Centralized3`](crate::problems::Centralized3), with 18 states, 12 controls, 15 distance constraints per stage, and the
    /// paper's 8 m x 8 m map.
    Centralized6, robots = 6, map_y_max = 8.0
}

robot! {
    /// One robot of the distributed scheme in the 6-robot scenario: as [`Robot`](crate::problems::Robot), with the
    /// predicted positions of 5 neighbours as per-stage params (`ox[j], oy[j]`).
    Robot6, robots = 6, map_y_max = 8.0
}

centralized! {
    /// The centralized problem of the 10-robot scenario (`Scenario::family(10)`): as
    /// [`Centralized3`](crate::problems::Centralized3), with 30 states, 20 controls, 45 distance constraints per stage, and the
    /// map enlarged to `0 <= y <= 11`.
    Centralized10, robots = 10, map_y_max = 11.0
}

robot! {
    /// One robot of the distributed scheme in the 10-robot scenario: as [`Robot`](crate::problems::Robot), with the
    /// predicted positions of 9 neighbours as per-stage params, and the map enlarged to
    /// `0 <= y <= 11`.
    Robot10, robots = 10, map_y_max = 11.0
}

/// The fleet sizes with compiled problems: the paper's 3 robots, and 6 and 10 for the scaling
/// study. Each selects a member of [`Scenario::family`].
#[derive(
    Clone,
    Copy,
    Debug,
    Default,
    PartialEq,
    Eq,
    Hash,
    PartialOrd,
    Ord,
    clap::ValueEnum,
    serde::Serialize,
    serde::Deserialize,
)]
#[serde(try_from = "usize", into = "usize")]
pub enum Robots {
    /// The paper's three robots ([`Centralized3`], [`Robot`]).
    #[default]
    #[value(name = "3", help = "The paper's three robots")]
    Three,
    /// Six robots ([`Centralized6`], [`Robot6`]).
    #[value(name = "6", help = "Six robots")]
    Six,
    /// Ten robots ([`Centralized10`], [`Robot10`]).
    #[value(name = "10", help = "Ten robots")]
    Ten,
}

impl Robots {
    /// Every size, smallest first.
    pub const ALL: [Self; 3] = [Self::Three, Self::Six, Self::Ten];

    /// The number of robots `K`.
    pub fn count(self) -> usize {
        match self {
            Self::Three => 3,
            Self::Six => 6,
            Self::Ten => 10,
        }
    }

    /// The scenario of this size: [`Scenario::family`]`(K)` (the paper's for 3 robots).
    pub fn scenario(self) -> Scenario {
        Scenario::family(self.count())
    }
}

impl From<Robots> for usize {
    fn from(r: Robots) -> usize {
        r.count()
    }
}

impl TryFrom<usize> for Robots {
    type Error = String;

    /// The size of `k` robots, if its problems are compiled.
    fn try_from(k: usize) -> Result<Self, String> {
        Robots::ALL
            .into_iter()
            .find(|r| r.count() == k)
            .ok_or_else(|| format!("{k} robots: the problems are compiled for 3, 6 and 10"))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scenario::{self, DT, K, N, OBSTACLES, RC};
    use ocp_runtime::Problem;
    use ocp_runtime::nalgebra::SVector;

    const NC3: usize = Centralized3::NC;
    const NCR: usize = Robot::NC;

    fn point(seed: u64, len: usize, scale: f64) -> Vec<f64> {
        // A small deterministic generator: the test needs varied points, not randomness.
        let mut s = seed
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (0..len)
            .map(|_| {
                s = s
                    .wrapping_mul(6364136223846793005)
                    .wrapping_add(1442695040888963407);
                scale * (((s >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0)
            })
            .collect()
    }

    #[test]
    fn horizon_and_step_match_the_scenario() {
        assert_eq!(Centralized3::N, N);
        assert_eq!(Robot::N, N);
        assert_eq!(Centralized3::DT, DT);
        assert_eq!(Robot::DT, DT);
        assert_eq!(
            (Centralized3::NX, Centralized3::NU, Centralized3::NP),
            (9, 6, 9)
        );
        assert_eq!((Robot::NX, Robot::NU, Robot::NP), (3, 2, 7));
    }

    #[test]
    fn costs_match_the_scenario() {
        for seed in 0..20 {
            let x = SVector::<f64, 9>::from_column_slice(&point(seed, 9, 4.0));
            let u = SVector::<f64, 6>::from_column_slice(&point(seed + 100, 6, 0.7));
            let p = SVector::<f64, 9>::from_column_slice(&point(seed + 200, 9, 4.0));
            let mut want = 0.0;
            let mut want_t = 0.0;
            for i in 0..K {
                let xi = [x[3 * i], x[3 * i + 1], x[3 * i + 2]];
                let pi = [p[3 * i], p[3 * i + 1], p[3 * i + 2]];
                want += scenario::stage_cost(&xi, &pi, &[u[2 * i], u[2 * i + 1]]);
                want_t += scenario::terminal_cost(&xi, &pi);
            }
            let got = <Centralized3 as Problem<9, 6, 9, NC3, 0>>::stage_cost(&x, &u, &p);
            let got_t = <Centralized3 as Problem<9, 6, 9, NC3, 0>>::terminal_cost(&x, &p);
            assert!((got - want).abs() <= 1e-12 * want.max(1.0), "stage cost");
            assert!(
                (got_t - want_t).abs() <= 1e-12 * want_t.max(1.0),
                "terminal"
            );

            let xr = SVector::<f64, 3>::from_column_slice(&point(seed + 300, 3, 4.0));
            let ur = SVector::<f64, 2>::from_column_slice(&point(seed + 400, 2, 0.7));
            let pr = SVector::<f64, 7>::from_column_slice(&point(seed + 500, 7, 4.0));
            let want = scenario::stage_cost(
                &[xr[0], xr[1], xr[2]],
                &[pr[0], pr[1], pr[2]],
                &[ur[0], ur[1]],
            );
            let got = <Robot as Problem<3, 2, 7, NCR, 0>>::stage_cost(&xr, &ur, &pr);
            assert!(
                (got - want).abs() <= 1e-12 * want.max(1.0),
                "robot stage cost"
            );
        }
    }

    /// A centralized problem of `k` robots against the scenario family's numbers: dimensions,
    /// costs, and every constraint row with its bounds, in declaration order, at varied points.
    fn check_centralized<P, const NX: usize, const NU: usize, const NP: usize, const NC: usize>(
        k: usize,
    ) where
        P: Problem<NX, NU, NP, NC, 0>,
    {
        assert_eq!((NX, NU, NP), (3 * k, 2 * k, 3 * k));
        assert_eq!(NC, 6 * k + k * (k - 1) / 2, "rows of {k} robots");
        assert_eq!((P::N, P::DT), (N, DT));
        let s = Scenario::family(k);
        for seed in 0..5 {
            let x = SVector::<f64, NX>::from_column_slice(&point(seed, NX, 5.0)).add_scalar(4.0);
            let u = SVector::<f64, NU>::from_column_slice(&point(seed + 10, NU, 0.7));
            let p = SVector::<f64, NP>::from_column_slice(&point(seed + 20, NP, 4.0));
            let (mut cost, mut cost_t) = (0.0, 0.0);
            for i in 0..k {
                let xi = [x[3 * i], x[3 * i + 1], x[3 * i + 2]];
                let pi = [p[3 * i], p[3 * i + 1], p[3 * i + 2]];
                cost += scenario::stage_cost(&xi, &pi, &[u[2 * i], u[2 * i + 1]]);
                cost_t += scenario::terminal_cost(&xi, &pi);
            }
            let got = P::stage_cost(&x, &u, &p);
            assert!((got - cost).abs() <= 1e-12 * cost, "{k} robots: stage cost");
            let got = P::terminal_cost(&x, &p);
            assert!(
                (got - cost_t).abs() <= 1e-12 * cost_t,
                "{k} robots: terminal"
            );

            let mut g = SVector::<f64, NC>::zeros();
            let (mut lo, mut hi) = (SVector::<f64, NC>::zeros(), SVector::<f64, NC>::zeros());
            P::constraints(&x, &u, &p, &mut g);
            P::constraint_bounds(&p, &mut lo, &mut hi);
            let mut want = Vec::new();
            for i in 0..k {
                let (xi, yi) = (x[3 * i], x[3 * i + 1]);
                want.extend([
                    (u[2 * i], scenario::V_BOUNDS.0, scenario::V_BOUNDS.1),
                    (
                        u[2 * i + 1],
                        scenario::OMEGA_BOUNDS.0,
                        scenario::OMEGA_BOUNDS.1,
                    ),
                    (xi, s.map_x.0, s.map_x.1),
                    (yi, s.map_y.0, s.map_y.1),
                    (OBSTACLES[0].level(xi, yi), 1.0, f64::INFINITY),
                    (OBSTACLES[1].level(xi, yi), 1.0, f64::INFINITY),
                ]);
            }
            for i in 0..k {
                for j in (i + 1)..k {
                    let d2 = (x[3 * i] - x[3 * j]).powi(2) + (x[3 * i + 1] - x[3 * j + 1]).powi(2);
                    want.push((d2, (2.0 * RC).powi(2), f64::INFINITY));
                }
            }
            assert_eq!(want.len(), NC);
            for (r, (gw, lw, hw)) in want.iter().enumerate() {
                assert!(
                    (g[r] - gw).abs() <= 1e-12 * gw.abs().max(1.0),
                    "{k} robots, row {r}"
                );
                assert!(lo[r] == *lw && hi[r] == *hw, "{k} robots, row {r} bounds");
            }
        }
    }

    /// A distributed robot's problem for `k` robots against the scenario family's numbers.
    fn check_robot<P, const NP: usize, const NC: usize>(k: usize)
    where
        P: Problem<3, 2, NP, NC, 0>,
    {
        assert_eq!((NP, NC), (3 + 2 * (k - 1), 6 + (k - 1)), "{k} robots");
        assert_eq!((P::N, P::DT), (N, DT));
        let s = Scenario::family(k);
        for seed in 0..5 {
            let x = SVector::<f64, 3>::from_column_slice(&point(seed, 3, 5.0)).add_scalar(4.0);
            let u = SVector::<f64, 2>::from_column_slice(&point(seed + 10, 2, 0.7));
            let p = SVector::<f64, NP>::from_column_slice(&point(seed + 20, NP, 4.0));
            let want =
                scenario::stage_cost(&[x[0], x[1], x[2]], &[p[0], p[1], p[2]], &[u[0], u[1]]);
            let got = P::stage_cost(&x, &u, &p);
            assert!((got - want).abs() <= 1e-12 * want, "{k} robots: stage cost");

            let mut g = SVector::<f64, NC>::zeros();
            let (mut lo, mut hi) = (SVector::<f64, NC>::zeros(), SVector::<f64, NC>::zeros());
            P::constraints(&x, &u, &p, &mut g);
            P::constraint_bounds(&p, &mut lo, &mut hi);
            let mut want = vec![
                (u[0], scenario::V_BOUNDS.0, scenario::V_BOUNDS.1),
                (u[1], scenario::OMEGA_BOUNDS.0, scenario::OMEGA_BOUNDS.1),
                (x[0], s.map_x.0, s.map_x.1),
                (x[1], s.map_y.0, s.map_y.1),
                (OBSTACLES[0].level(x[0], x[1]), 1.0, f64::INFINITY),
                (OBSTACLES[1].level(x[0], x[1]), 1.0, f64::INFINITY),
            ];
            for j in 0..k - 1 {
                let d2 = (x[0] - p[3 + 2 * j]).powi(2) + (x[1] - p[4 + 2 * j]).powi(2);
                want.push((d2, (2.0 * RC).powi(2), f64::INFINITY));
            }
            for (r, (gw, lw, hw)) in want.iter().enumerate() {
                assert!(
                    (g[r] - gw).abs() <= 1e-12 * gw.abs().max(1.0),
                    "{k} robots, row {r}"
                );
                assert!(lo[r] == *lw && hi[r] == *hw, "{k} robots, row {r} bounds");
            }
        }
    }

    #[test]
    fn family_problems_match_the_scenario_family() {
        check_centralized::<Centralized3, 9, 6, 9, NC3>(3);
        check_centralized::<Centralized6, 18, 12, 18, { Centralized6::NC }>(6);
        check_centralized::<Centralized10, 30, 20, 30, { Centralized10::NC }>(10);
        check_robot::<Robot, 7, NCR>(3);
        check_robot::<Robot6, 13, { Robot6::NC }>(6);
        check_robot::<Robot10, 21, { Robot10::NC }>(10);
    }

    /// `--robots K` selects the size of `K` robots, whose scenario has `K` robots.
    #[test]
    fn each_size_parses_from_its_count_and_has_its_scenario() {
        use clap::ValueEnum;
        for r in Robots::ALL {
            let k = r.count();
            assert_eq!(
                Robots::from_str(&k.to_string(), false),
                Ok(r),
                "--robots {k}"
            );
            assert_eq!(r.scenario().robots(), k);
        }
        assert!(Robots::from_str("4", false).is_err());
    }

    /// A soft problem has the hard one's rows, its obstacle and distance rows soft with the
    /// declared weights, its map and input bounds hard.
    fn check_soft<H, S, const NX: usize, const NU: usize, const NP: usize, const NC: usize>(
        soft_rows: &[usize],
    ) where
        H: Problem<NX, NU, NP, NC, 0>,
        S: Problem<NX, NU, NP, NC, 0>,
    {
        for seed in 0..3 {
            let x = SVector::<f64, NX>::from_column_slice(&point(seed, NX, 5.0)).add_scalar(4.0);
            let u = SVector::<f64, NU>::from_column_slice(&point(seed + 10, NU, 0.7));
            let p = SVector::<f64, NP>::from_column_slice(&point(seed + 20, NP, 4.0));
            let (mut gh, mut gs) = (SVector::<f64, NC>::zeros(), SVector::<f64, NC>::zeros());
            H::constraints(&x, &u, &p, &mut gh);
            S::constraints(&x, &u, &p, &mut gs);
            assert_eq!(gh, gs);
            let (mut l1, mut l2) = (SVector::<f64, NC>::zeros(), SVector::<f64, NC>::zeros());
            S::soft_weights(&p, &mut l1, &mut l2);
            for r in 0..NC {
                let soft = soft_rows.contains(&r);
                assert_eq!((S::SOFT[r], H::SOFT[r]), (soft, false), "row {r}");
                let want = if soft { (1000.0, 100.0) } else { (0.0, 0.0) };
                assert_eq!((l1[r], l2[r]), want, "row {r}");
            }
        }
    }

    #[test]
    fn soft_problems_soften_the_distance_and_obstacle_rows() {
        // Per robot: v, omega, x, y, two obstacles; then the pairs (distance rows).
        let centralized: Vec<usize> = (0..K)
            .flat_map(|i| [6 * i + 4, 6 * i + 5])
            .chain(18..21)
            .collect();
        check_soft::<Centralized3, Centralized3Soft, 9, 6, 9, NC3>(&centralized);
        check_soft::<Robot, RobotSoft, 3, 2, 7, NCR>(&[4, 5, 6, 7]);
    }

    /// The constraint rows of `Robot`, in declaration order, against the scenario's numbers.
    #[test]
    fn robot_constraints_match_the_scenario() {
        let x = SVector::<f64, 3>::new(2.0, 5.0, 0.3);
        let u = SVector::<f64, 2>::new(0.1, -0.2);
        let p = SVector::<f64, 7>::from_column_slice(&[6.5, 4.0, 0.0, 2.5, 5.5, 1.0, 4.0]);
        let mut g = SVector::<f64, NCR>::zeros();
        let (mut lo, mut hi) = (SVector::<f64, NCR>::zeros(), SVector::<f64, NCR>::zeros());
        <Robot as Problem<3, 2, 7, NCR, 0>>::constraints(&x, &u, &p, &mut g);
        <Robot as Problem<3, 2, 7, NCR, 0>>::constraint_bounds(&p, &mut lo, &mut hi);
        let d2 = |ox: f64, oy: f64| (x[0] - ox).powi(2) + (x[1] - oy).powi(2);
        let want = [
            (u[0], scenario::V_BOUNDS.0, scenario::V_BOUNDS.1),
            (u[1], scenario::OMEGA_BOUNDS.0, scenario::OMEGA_BOUNDS.1),
            (x[0], scenario::MAP.0, scenario::MAP.1),
            (x[1], scenario::MAP.0, scenario::MAP.1),
            (OBSTACLES[0].level(x[0], x[1]), 1.0, f64::INFINITY),
            (OBSTACLES[1].level(x[0], x[1]), 1.0, f64::INFINITY),
            (d2(2.5, 5.5), (2.0 * RC).powi(2), f64::INFINITY),
            (d2(1.0, 4.0), (2.0 * RC).powi(2), f64::INFINITY),
        ];
        assert_eq!(NCR, want.len());
        for (r, (gw, lw, hw)) in want.iter().enumerate() {
            assert!((g[r] - gw).abs() <= 1e-12, "row {r}: {} vs {gw}", g[r]);
            assert!(lo[r] == *lw && hi[r] == *hw, "row {r} bounds");
        }
    }
}
