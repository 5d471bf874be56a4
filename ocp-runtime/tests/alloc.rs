//! The solver allocates nothing after construction: a counting global allocator watches
//! `solve`, `rti_prepare`, `rti_feedback` and `shift`.

#![allow(unsafe_code)] // a global allocator is unsafe by nature

mod common;

use common::{Central3, Central3Exact, REFS, STARTS};
use ocp_runtime::{HessianApprox, SqpOptions};
use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::sync::atomic::{AtomicUsize, Ordering};

struct Counting;

static ALLOCATIONS: AtomicUsize = AtomicUsize::new(0);

thread_local! {
    /// Whether this thread's allocations are counted: only the measured calls', not those of
    /// the test harness's other threads.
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

#[test]
fn solve_rti_and_shift_allocate_nothing() {
    let mut s = Central3::solver_with(SqpOptions {
        tol: 1e-6,
        max_iter: 1000,
        ..Default::default()
    });
    let x0: Vec<f64> = STARTS.concat();
    let xr: Vec<f64> = REFS.concat();
    s.set_params(&xr).unwrap();
    s.set_initial_state(&x0).unwrap();
    for k in 0..=Central3::N {
        let x: Vec<f64> = x0
            .iter()
            .zip(&xr)
            .map(|(a, b)| a + (k as f64 / 30.0) * (b - a))
            .collect();
        s.set_state_guess(k, &x).unwrap();
    }
    let (r, n) = count(|| s.solve());
    let r = r.unwrap();
    assert!(r.iterations > 1);
    assert_eq!(n, 0, "solve allocated {n} times");
    let (_, n) = count(|| s.shift());
    assert_eq!(n, 0, "shift allocated {n} times");
    let (r, n) = count(|| s.solve());
    r.unwrap();
    assert_eq!(n, 0, "warm solve allocated {n} times");
    let x1 = s.state(1).to_vec();
    s.shift();
    let (_, n) = count(|| s.rti_prepare());
    assert_eq!(n, 0, "rti_prepare allocated {n} times");
    let (r, n) = count(|| s.rti_feedback(&x1));
    r.unwrap();
    assert_eq!(n, 0, "rti_feedback allocated {n} times");
}

#[test]
fn exact_hessian_solve_allocates_nothing() {
    let mut s = Central3Exact::solver_with(SqpOptions {
        tol: 1e-6,
        max_iter: 1000,
        hessian: HessianApprox::Exact,
        ..Default::default()
    });
    let x0: Vec<f64> = STARTS.concat();
    let xr: Vec<f64> = REFS.concat();
    s.set_params(&xr).unwrap();
    s.set_initial_state(&x0).unwrap();
    let (r, n) = count(|| s.solve());
    assert!(r.unwrap().iterations > 1);
    assert_eq!(n, 0, "solve allocated {n} times");
}
