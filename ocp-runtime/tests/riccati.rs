//! The Riccati interior point allocates nothing after construction: a counting global
//! allocator watches `RiccatiSolver::solve`, cold and warm started, with active bounds, state
//! bounds and general rows (so the polishing runs too).

#![allow(unsafe_code)] // a global allocator is unsafe by nature

use ocp_runtime::nalgebra::DMatrix;
use ocp_runtime::qp::{OcpQp, OcpQpDims, OcpQpSolution, RiccatiSettings, RiccatiSolver};
use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::sync::atomic::{AtomicUsize, Ordering};

struct Counting;

static ALLOCATIONS: AtomicUsize = AtomicUsize::new(0);

thread_local! {
    static COUNTING: Cell<bool> = const { Cell::new(false) };
}

fn note_allocation() {
    if COUNTING.try_with(Cell::get).unwrap_or(false) {
        ALLOCATIONS.fetch_add(1, Ordering::SeqCst);
    }
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        note_allocation();
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        note_allocation();
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

fn count<R>(f: impl FnOnce() -> R) -> (R, usize) {
    let before = ALLOCATIONS.load(Ordering::SeqCst);
    COUNTING.with(|c| c.set(true));
    let r = f();
    COUNTING.with(|c| c.set(false));
    (r, ALLOCATIONS.load(Ordering::SeqCst) - before)
}

/// Two double integrators coupled by a row, with force limits, a speed limit and a row bound.
fn qp(n: usize) -> OcpQp {
    let dims = OcpQpDims::uniform(n, 4, 2, 1, 0);
    let mut qp = OcpQp::new(&dims);
    let a1 = [[1.0, 0.1], [0.0, 1.0]];
    for k in 0..=n {
        qp.Q[k] = DMatrix::identity(4, 4);
        qp.Q[k][(1, 1)] = 0.0; // unweighted speed: a semidefinite Q
        if k < n {
            qp.R[k] = DMatrix::identity(2, 2) * 0.01;
            for b in 0..2 {
                for i in 0..2 {
                    for j in 0..2 {
                        qp.A[k][(2 * b + i, 2 * b + j)] = a1[i][j];
                    }
                }
                qp.B[k][(2 * b, b)] = 0.005;
                qp.B[k][(2 * b + 1, b)] = 0.1;
                qp.lbu[k][b] = -1.0;
                qp.ubu[k][b] = 1.0;
            }
            qp.C[k][(0, 0)] = 1.0;
            qp.C[k][(0, 2)] = -1.0;
            qp.lg[k][0] = -0.3;
            qp.ug[k][0] = 0.3;
        }
        if k > 0 {
            qp.lbx[k][1] = -0.55;
        }
    }
    qp.fix_initial_state(&[1.0, 0.0, 0.8, 0.2]).unwrap();
    qp
}

#[test]
fn solve_allocates_nothing() {
    let qp = qp(30);
    let mut s = RiccatiSolver::new(&qp.dims, RiccatiSettings::default());
    let mut sol = OcpQpSolution::new(&qp.dims);
    let (r, n) = count(|| s.solve(&qp, &mut sol));
    assert!(r.unwrap().iterations > 3);
    assert_eq!(n, 0, "cold solve allocated {n} times");
    assert!(
        (sol.u[0][0] + 1.0).abs() < 1e-9,
        "the force limit is active"
    );
    s.settings_mut().warm_start = true;
    let mut q2 = qp.clone();
    q2.fix_initial_state(&[0.9, -0.1, 0.7, 0.1]).unwrap();
    let (r, n) = count(|| s.solve(&q2, &mut sol));
    r.unwrap();
    assert_eq!(n, 0, "warm solve allocated {n} times");
    // an error allocates nothing either
    let mut bad = qp.clone();
    bad.lbu[3][0] = 2.0;
    let (r, n) = count(|| s.solve(&bad, &mut sol));
    assert!(r.is_err());
    assert_eq!(n, 0, "a failed solve allocated {n} times");
}
