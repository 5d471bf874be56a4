//! Runs the centralized problem's real-time iteration many times, for a profiler:
//! `valgrind --tool=callgrind target/release/examples/profile_rti`.

use ocp_benches::central::first_update;
use ocp_runtime::SqpOptions;

fn main() {
    let mut s = first_update(SqpOptions {
        tol: 1e-6,
        max_iter: 1000,
        ..Default::default()
    });
    s.solve().expect("first update");
    let x0 = s.state(0).to_vec();
    for _ in 0..200 {
        s.rti_prepare();
        s.rti_feedback(&x0).expect("feedback");
    }
}
