//! Every number of the paper's experiment, each with where it comes from, and the scenario
//! family of the scaling study ([`Scenario::family`]), which extends it to more robots.
//!
//! `docs/scenario.md` is the experiment's pinned-down specification;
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

/// Closed-loop updates (paper, Sec. IV: 60 s of simulation; docs/scenario.md: 200 updates of `DT`).
pub const UPDATES: usize = 200;

/// Initial poses `(x, y, theta)` of robots 1..3 (paper, Sec. IV; docs/scenario.md "Scenario").
pub const STARTS: [[f64; 3]; K] = [[1.0, 1.0, 0.0], [1.0, 2.0, 0.0], [1.0, 3.0, 0.0]];

/// Reference poses `x_ir` of robots 1..3; the reference controls are zero (paper, Sec. IV and
/// eq. 3; docs/scenario.md "Scenario").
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
/// centres without inflation by `R_c` (paper, eq. 11 and Sec. IV; docs/scenario.md "Scenario").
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

/// The solver options of the paper: full SQP to KKT [`KKT_TOL`], at most [`MAX_ITER`]
/// iterations.
pub fn sqp_options() -> ocp_runtime::SqpOptions {
    ocp_runtime::SqpOptions {
        tol: KKT_TOL,
        max_iter: MAX_ITER,
        ..Default::default()
    }
}

/// Stage cost `e' Q e + u' R u` of one robot, no `dt` factor (docs/scenario.md "Optimal control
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

/// The paper's Table I, centralized NMPC (docs/scenario.md "The paper's Table I").
pub const PAPER_CENTRALIZED: PaperTable = PaperTable {
    final_error: [
        [0.031, -0.148, 0.022],
        [0.056, -0.138, -0.01],
        [0.013, -0.031, 0.029],
    ],
    gamma: [7.260, 7.236, 5.29],
    time_per_update: 0.0625,
};

/// The paper's Table I, distributed NMPC (docs/scenario.md "The paper's Table I").
pub const PAPER_DISTRIBUTED: PaperTable = PaperTable {
    final_error: [
        [-0.18, -0.103, 0.403],
        [-0.165, -0.114, 0.376],
        [-0.228, -0.106, 0.463],
    ],
    gamma: [8.557, 8.637, 7.247],
    time_per_update: 0.04,
};

/// `x` of every start in the scenario family (paper, Sec. IV: the robots start on a column at
/// `x = 1`).
pub const FAMILY_START_X: f64 = 1.0;

/// The two columns of the family's reference formation, `x` in m (our choice, for `K != 3`).
pub const FAMILY_REF_X: [f64; 2] = [6.0, 7.0];

/// Vertical step between consecutive references of the family's formation, in m (our choice):
/// references alternate between the two columns, so neighbours are `hypot(1, 0.5) = 1.12` m
/// apart and column mates 1 m.
pub const FAMILY_REF_DY: f64 = 0.5;

/// Free space kept above the top start of the family, in m: the map's `y` range is
/// `0..=max(8, K + 1)`, as the paper's bottom robot starts 1 m above the map's edge (our
/// choice).
pub const FAMILY_MARGIN: f64 = 1.0;

/// One member of the scenario family of the scaling study: `K` robots, their starts, reference
/// poses and the map. Obstacles, bounds, weights, horizon and closed loop are the paper's for
/// every member.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Scenario {
    /// Initial poses `(x, y, theta)` of robots 1..K.
    pub starts: Vec<[f64; 3]>,
    /// Reference poses of robots 1..K (reference controls zero).
    pub refs: Vec<[f64; 3]>,
    /// Map bounds on `x` in m.
    pub map_x: (f64, f64),
    /// Map bounds on `y` in m.
    pub map_y: (f64, f64),
}

impl Scenario {
    /// The paper's scenario: [`STARTS`], [`REFS`], the 8 m x 8 m [`MAP`].
    pub fn paper() -> Self {
        Self {
            starts: STARTS.to_vec(),
            refs: REFS.to_vec(),
            map_x: MAP,
            map_y: MAP,
        }
    }

    /// The member with `k` robots (our choice beyond the paper):
    ///
    /// - starts on a column at `x = 1`: robot `i` (1-based) at `(1, i, 0)`, as in the paper;
    /// - the map `0 <= x <= 8`, `0 <= y <= max(8, k + 1)`: the paper's, enlarged upwards so that
    ///   the top robot starts 1 m below the edge, as the bottom one starts 1 m above it;
    /// - references with heading 0 on a two-column formation centred on the map's mid-height:
    ///   robot `i` at `x = 6` (odd `i`) or `7` (even `i`), `y = y_mid + (i - (k + 1) / 2) 0.5`,
    ///   ordered as the starts, so that no two straight paths cross;
    /// - for `k = 3`, the paper's references instead ([`REFS`]), so that the member is the
    ///   paper's scenario (the starts and the map of the rule are the paper's already).
    ///
    /// ```
    /// use formation::scenario::Scenario;
    /// assert_eq!(Scenario::family(3), Scenario::paper());
    /// let s = Scenario::family(10);
    /// assert_eq!(s.starts[9], [1.0, 10.0, 0.0]);
    /// assert_eq!(s.map_y, (0.0, 11.0));
    /// assert_eq!(s.refs[0], [6.0, 3.25, 0.0]);
    /// ```
    pub fn family(k: usize) -> Self {
        let map_y = (MAP.0, MAP.1.max(k as f64 + FAMILY_MARGIN));
        let starts = (1..=k).map(|i| [FAMILY_START_X, i as f64, 0.0]).collect();
        let refs = if k == K {
            REFS.to_vec()
        } else {
            let mid = 0.5 * (map_y.0 + map_y.1);
            let centre = 0.5 * (k as f64 + 1.0);
            (1..=k)
                .map(|i| {
                    let x = FAMILY_REF_X[(i - 1) % 2];
                    [x, mid + (i as f64 - centre) * FAMILY_REF_DY, 0.0]
                })
                .collect()
        };
        Self {
            starts,
            refs,
            map_x: MAP,
            map_y,
        }
    }

    /// The number of robots `K`.
    pub fn robots(&self) -> usize {
        self.starts.len()
    }
}

/// Closed-loop times (update indices) of the six pose snapshots in the path figures
/// (paper, Fig. 2 and 3 show six snapshots; the instants are our choice): t = 0, 6, 12, 18, 30, 60 s.
pub const SNAPSHOTS: [usize; 6] = [0, 20, 40, 60, 100, 200];

/// Points per plant arc when the constraints are checked between samples (our choice).
pub const ARC_SAMPLES: usize = 50;
