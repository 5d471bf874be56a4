//! Butcher tableaus of the collocation methods: Gauss-Legendre (order `2s`) and Radau IIA
//! (order `2s - 1`, stiffly accurate, L-stable), `s = 1, 2, 3` stages. The entries are the
//! closed forms (Hairer and Wanner, *Solving ODEs II*, IV.5) rounded to the nearest `f64`.

/// The coefficients `a`, `b`, `c` of an `S`-stage Runge-Kutta method.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Tableau<const S: usize> {
    /// `a[i][j]`: weight of stage `j` in stage `i`'s state.
    pub a: [[f64; S]; S],
    /// Weights of the stages in the step.
    pub b: [f64; S],
    /// Nodes: stage `i` is at `t + c[i] h`.
    pub c: [f64; S],
}

/// The implicit midpoint rule (Gauss-Legendre, 1 stage, order 2).
pub const GAUSS_1: Tableau<1> = Tableau {
    a: [[0.5]],
    b: [1.0],
    c: [0.5],
};

/// Gauss-Legendre, 2 stages, order 4.
pub const GAUSS_2: Tableau<2> = Tableau {
    a: [[0.25, -0.038675134594812866], [0.5386751345948129, 0.25]],
    b: [0.5, 0.5],
    c: [0.21132486540518713, 0.7886751345948129],
};

/// Gauss-Legendre, 3 stages, order 6.
pub const GAUSS_3: Tableau<3> = Tableau {
    a: [
        [
            0.1388888888888889,
            -0.03597666752493894,
            0.009789444015308318,
        ],
        [
            0.3002631949808646,
            0.2222222222222222,
            -0.022485417203086805,
        ],
        [0.26798833376246944, 0.48042111196938336, 0.1388888888888889],
    ],
    b: [0.2777777777777778, 0.4444444444444444, 0.2777777777777778],
    c: [0.1127016653792583, 0.5, 0.8872983346207417],
};

/// Implicit Euler (Radau IIA, 1 stage, order 1).
pub const RADAU_1: Tableau<1> = Tableau {
    a: [[1.0]],
    b: [1.0],
    c: [1.0],
};

/// Radau IIA, 2 stages, order 3.
pub const RADAU_2: Tableau<2> = Tableau {
    a: [[0.4166666666666667, -0.08333333333333333], [0.75, 0.25]],
    b: [0.75, 0.25],
    c: [0.3333333333333333, 1.0],
};

/// Radau IIA, 3 stages, order 5.
pub const RADAU_3: Tableau<3> = Tableau {
    a: [
        [
            0.19681547722366044,
            -0.06553542585019838,
            0.02377097434822015,
        ],
        [
            0.3944243147390873,
            0.29207341166522843,
            -0.04154875212599792,
        ],
        [0.37640306270046725, 0.5124858261884216, 0.1111111111111111],
    ],
    b: [0.37640306270046725, 0.5124858261884216, 0.1111111111111111],
    c: [0.15505102572168222, 0.6449489742783178, 1.0],
};

#[cfg(test)]
mod tests {
    use super::*;

    /// The simplifying conditions `B(p)`: `sum_i b_i c_i^(k-1) = 1/k` for `k <= p`, and
    /// `C(q)`: `sum_j a_ij c_j^(k-1) = c_i^k / k` for `k <= q`; with `B(2s)`/`B(2s-1)` and
    /// `C(s)` the methods have orders `2s` and `2s - 1`.
    fn conditions<const S: usize>(t: &Tableau<S>, p: usize) {
        for k in 1..=p {
            let sum: f64 = (0..S).map(|i| t.b[i] * t.c[i].powi(k as i32 - 1)).sum();
            assert!((sum - 1.0 / k as f64).abs() < 1e-15, "B({k}): {sum}");
        }
        for i in 0..S {
            for k in 1..=S {
                let sum: f64 = (0..S).map(|j| t.a[i][j] * t.c[j].powi(k as i32 - 1)).sum();
                let want = t.c[i].powi(k as i32) / k as f64;
                assert!(
                    (sum - want).abs() < 1e-15,
                    "C({k}) row {i}: {sum} vs {want}"
                );
            }
        }
    }

    #[test]
    fn gauss_and_radau_meet_their_order_conditions() {
        conditions(&GAUSS_1, 2);
        conditions(&GAUSS_2, 4);
        conditions(&GAUSS_3, 6);
        conditions(&RADAU_1, 1);
        conditions(&RADAU_2, 3);
        conditions(&RADAU_3, 5);
        // Radau IIA is stiffly accurate: the last row of `a` is `b`.
        assert_eq!(RADAU_2.a[1], RADAU_2.b);
        assert_eq!(RADAU_3.a[2], RADAU_3.b);
    }
}
