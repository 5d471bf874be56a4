// Two problems with the same name in one invocation: one error at the second name, and the first
// problem is still generated.
use ocp_runtime::ocp;

ocp! {
    /// A point moved by its velocity.
    problem Point {
        states [s]; controls [c]; horizon 2; dt 1.0;
        dynamics { dot(s) = c; }
        minimize { stage += sq(c); }
    }
    /// The same name again.
    problem Point {
        states [s]; controls [c]; horizon 3; dt 1.0;
        dynamics { dot(s) = 2.0 * c; }
        minimize { stage += sq(c); }
    }
}

fn main() {
    let _ = Point::discrete_dynamics(&[1.0], &[0.5], &[]);
}
