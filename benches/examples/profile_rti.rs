//! Runs the centralized problem's real-time iteration many times, for a profiler:
//! `valgrind --tool=callgrind target/release/examples/profile_rti`, at a converged point by
//! default, `profile_rti first` for the first update's iteration from the straight-line guess, or
//! `profile_rti solve` for the first update's full solve.

use ocp_benches::central::first_update;
use ocp_runtime::SqpOptions;

fn main() {
    let options = SqpOptions {
        tol: 1e-6,
        max_iter: 1000,
        ..Default::default()
    };
    if std::env::args().nth(1).as_deref() == Some("solve") {
        for _ in 0..5 {
            let r = first_update(options).solve().expect("first update");
            if std::env::var("SHOW").is_ok() {
                eprintln!("{r:?}");
            }
        }
        return;
    }
    if std::env::args().nth(1).as_deref() == Some("first") {
        for _ in 0..50 {
            let mut s = first_update(options);
            let x0 = s.state(0).to_vec();
            s.rti_prepare();
            let r = s.rti_feedback(&x0).expect("feedback");
            if std::env::var("SHOW").is_ok() {
                eprintln!("{r:?}");
            }
        }
        return;
    }
    let mut s = first_update(options);
    s.solve().expect("first update");
    let x0 = s.state(0).to_vec();
    for _ in 0..200 {
        s.rti_prepare();
        s.rti_feedback(&x0).expect("feedback");
    }
}
