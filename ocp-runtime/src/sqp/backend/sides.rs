//! What the elastic QP and the QP with the soft rows' slacks have in common: the condensed
//! QP's variables first, slack variables after them, and one row per finite side of a relaxed
//! row, `a'z + s >= lbA` (sign `1`) and `a'z - s <= ubA` (sign `-1`); sign `0` is a row kept
//! whole. A row list holds, per row of the extended QP, the condensed QP's row and the sign.

use crate::qp::{DenseQp, QpSolution};

/// Appends the sides of row `i` of `qp` to `rows`: one per finite bound.
pub(super) fn push_sides(qp: &DenseQp, i: usize, rows: &mut Vec<(usize, f64)>) {
    if qp.lbA[i].is_finite() {
        rows.push((i, 1.0));
    }
    if qp.ubA[i].is_finite() {
        rows.push((i, -1.0));
    }
}

/// Copies the Hessian, gradient and simple bounds of the condensed QP `qp` into the leading
/// variables of `e`.
pub(super) fn copy_variables(qp: &DenseQp, e: &mut DenseQp) {
    let nv = qp.H.nrows();
    for j in 0..nv {
        e.H.col_as_slice_mut(j)[..nv].copy_from_slice(qp.H.col_as_slice(j));
    }
    e.g[..nv].copy_from_slice(&qp.g);
    e.lb[..nv].copy_from_slice(&qp.lb);
    e.ub[..nv].copy_from_slice(&qp.ub);
}

/// Writes the rows `rows` of `e` (sized for them) from the rows of `qp`: their entries in the
/// condensed QP's variables, and the bound of each side (the other one infinite). The slack
/// columns are left as they are.
pub(super) fn copy_rows(qp: &DenseQp, rows: &[(usize, f64)], e: &mut DenseQp) {
    for j in 0..qp.H.nrows() {
        let (src, dst) = (qp.A.col_as_slice(j), e.A.col_as_slice_mut(j));
        for (d, &(i, _)) in dst.iter_mut().zip(rows) {
            *d = src[i];
        }
    }
    for (l, &(i, sign)) in rows.iter().enumerate() {
        (e.lbA[l], e.ubA[l]) = if sign > 0.0 {
            (qp.lbA[i], f64::INFINITY)
        } else if sign < 0.0 {
            (f64::NEG_INFINITY, qp.ubA[i])
        } else {
            (qp.lbA[i], qp.ubA[i])
        };
    }
}

/// The solution of the condensed QP of `nv` variables from the solution `ext` of the extended
/// one with the rows `rows`: the variables, their bounds' multipliers, and each row's
/// multiplier summed over its sides.
pub(super) fn sum_sides(ext: &QpSolution, rows: &[(usize, f64)], nv: usize, sol: &mut QpSolution) {
    sol.z[..nv].copy_from_slice(&ext.z[..nv]);
    sol.y_bounds[..nv].copy_from_slice(&ext.y_bounds[..nv]);
    sol.y_constraints.fill(0.0);
    for (l, &(i, _)) in rows.iter().enumerate() {
        sol.y_constraints[i] += ext.y_constraints[l];
    }
}
