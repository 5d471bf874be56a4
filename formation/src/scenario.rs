//! Every number of the paper's experiment, each with where it comes from.
//!
//! "SCENARIO.md" is the experiment's pinned-down specification (shared with the paper's text);
//! "paper" is Mehrez, Mann, Gosine, *Formation Stabilization of Nonholonomic Robots Using
//! Nonlinear Model Predictive Control*. The `ocp!` declarations in [`crate::problems`] repeat
//! these numbers as literals (the macro folds them at compile time); a unit test checks that both
//! agree.

/// Number of robots (paper, Sec. IV: k = 3).
pub const K: usize = 3;

/// Sampling time and shooting interval in seconds (paper, Sec. IV: Delta T = 0.3 s).
pub const DT: f64 = 0.3;

/// Prediction horizon in steps (paper, Sec. IV: N = 30, so T = 9 s).
pub const N: usize = 30;

/// Closed-loop updates (paper, Sec. IV: 60 s of simulation; SCENARIO.md: 200 updates of `DT`).
pub const UPDATES: usize = 200;

/// Initial poses `(x, y, theta)` of robots 1..3 (paper, Sec. IV; SCENARIO.md "Scenario").
pub const STARTS: [[f64; 3]; K] = [[1.0, 1.0, 0.0], [1.0, 2.0, 0.0], [1.0, 3.0, 0.0]];

/// Reference poses `x_ir` of robots 1..3; the reference controls are zero (paper, Sec. IV and
/// eq. 3; SCENARIO.md "Scenario").
pub const REFS: [[f64; 3]; K] = [[6.5, 4.0, 0.0], [6.0, 6.0, 0.0], [6.0, 2.0, 0.0]];

/// Linear speed bounds `v_min, v_max` in m/s (paper, eq. 9 and Sec. IV).
pub const V_BOUNDS: (f64, f64) = (-0.25, 0.6);

/// Angular speed bounds `omega_min, omega_max` in rad/s (paper, eq. 9 and Sec. IV).
pub const OMEGA_BOUNDS: (f64, f64) = (-0.7, 0.7);

/// Map bounds on `x` and on `y` in m (paper, eq. 9 and Sec. IV: 0 <= x, y <= 8).
pub const MAP: (f64, f64) = (0.0, 8.0);

/// Robot radius `R_c` in m; robots keep `(x_i - x_j)^2 + (y_i - y_j)^2 >= (2 R_c)^2`
/// (paper, eq. 10 and Sec. IV).
pub const RC: f64 = 0.25;

/// An elliptic obstacle `(x - xo)^2 / a^2 + (y - yo)^2 / b^2 >= 1` (paper, eq. 11).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Ellipse {
    /// Centre `x_obs`.
    pub x: f64,
    /// Centre `y_obs`.
    pub y: f64,
    /// Semi-axis along `x`.
    pub a: f64,
    /// Semi-axis along `y`.
    pub b: f64,
}

impl Ellipse {
    /// The obstacle level `(x - xo)^2 / a^2 + (y - yo)^2 / b^2`: at least 1 outside.
    pub fn level(&self, x: f64, y: f64) -> f64 {
        ((x - self.x) / self.a).powi(2) + ((y - self.y) / self.b).powi(2)
    }
}

/// The two obstacles: centres (3, 1.5) and (3.5, 6.5), a = 1.5, b = 0.5, applied to the robot
/// centres without inflation by `R_c` (paper, eq. 11 and Sec. IV; SCENARIO.md "Scenario").
pub const OBSTACLES: [Ellipse; 2] = [
    Ellipse {
        x: 3.0,
        y: 1.5,
        a: 1.5,
        b: 0.5,
    },
    Ellipse {
        x: 3.5,
        y: 6.5,
        a: 1.5,
        b: 0.5,
    },
];

/// State weights, the diagonal of `Q_i = P_i` (paper, Sec. IV: diag(0.5, 2, 0.5)).
pub const Q: [f64; 3] = [0.5, 2.0, 0.5];

/// Control weights, the diagonal of `R_i` (paper, Sec. IV: diag(20, 60)).
pub const R: [f64; 2] = [20.0, 60.0];

/// Factor of the terminal penalty `F = 1/2 sum_i e_iN' P_i e_iN` (paper, eq. 7).
pub const TERMINAL_FACTOR: f64 = 0.5;

/// KKT tolerance of the full SQP (paper, Sec. IV: ACADO's default 1e-6).
pub const KKT_TOL: f64 = 1e-6;

/// Iteration limit of the full SQP (paper, Sec. IV: ACADO's default 1000).
pub const MAX_ITER: usize = 1000;

/// Stage cost `e' Q e + u' R u` of one robot, no `dt` factor (SCENARIO.md "Optimal control
/// problem"; paper, eq. 6).
pub fn stage_cost(x: &[f64; 3], xr: &[f64; 3], u: &[f64; 2]) -> f64 {
    (0..3).map(|c| Q[c] * (x[c] - xr[c]).powi(2)).sum::<f64>()
        + (0..2).map(|c| R[c] * u[c].powi(2)).sum::<f64>()
}

/// Terminal cost `1/2 e' P e` of one robot (paper, eq. 7).
pub fn terminal_cost(x: &[f64; 3], xr: &[f64; 3]) -> f64 {
    TERMINAL_FACTOR * (0..3).map(|c| Q[c] * (x[c] - xr[c]).powi(2)).sum::<f64>()
}

/// The paper's Table I for one controller: per robot `[x_e, y_e, theta_e]` and `gamma`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PaperTable {
    /// Final pose errors `x_ir - x_i, y_ir - y_i, theta_ir - theta_i` of robots 1..3.
    pub final_error: [[f64; 3]; K],
    /// Control energy `gamma_i` of robots 1..3 as printed.
    pub gamma: [f64; K],
    /// Average computation time per update in seconds (paper, Sec. IV).
    pub time_per_update: f64,
}

/// The paper's Table I, centralized NMPC (SCENARIO.md "The paper's Table I").
pub const PAPER_CENTRALIZED: PaperTable = PaperTable {
    final_error: [
        [0.031, -0.148, 0.022],
        [0.056, -0.138, -0.01],
        [0.013, -0.031, 0.029],
    ],
    gamma: [7.260, 7.236, 5.29],
    time_per_update: 0.0625,
};

/// The paper's Table I, distributed NMPC (SCENARIO.md "The paper's Table I").
pub const PAPER_DISTRIBUTED: PaperTable = PaperTable {
    final_error: [
        [-0.18, -0.103, 0.403],
        [-0.165, -0.114, 0.376],
        [-0.228, -0.106, 0.463],
    ],
    gamma: [8.557, 8.637, 7.247],
    time_per_update: 0.04,
};

/// Closed-loop times (update indices) of the six pose snapshots in the path figures
/// (paper, Fig. 2 and 3 show six snapshots; the instants are our choice): t = 0, 6, 12, 18, 30, 60 s.
pub const SNAPSHOTS: [usize; 6] = [0, 20, 40, 60, 100, 200];

/// Points per plant arc when the constraints are checked between samples (our choice).
pub const ARC_SAMPLES: usize = 50;
