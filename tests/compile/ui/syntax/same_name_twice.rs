// Two problems of one name in one module, from two invocations: the error names the problem.
use ocp_runtime::ocp;

ocp! {
    /// A point on a line.
    problem Point {
        states   [p];
        controls [v];
        horizon  10;
        dt       0.1;
        dynamics {
            dot(p) = v;
        }
        minimize {
            stage += sq(p) + sq(v);
        }
    }
}

ocp! {
    /// The same name again.
    problem Point {
        states   [p];
        controls [v];
        horizon  10;
        dt       0.1;
        dynamics {
            dot(p) = v;
        }
        minimize {
            stage += sq(p) + sq(v);
        }
    }
}

fn main() {}
