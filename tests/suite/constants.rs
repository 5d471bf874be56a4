//! A problem's `const`s are associated constants of its type, as `f64`, so that the user's own
//! code (plant, plots, references) can use the numbers the model was declared with.

use ocp_runtime::ocp;

ocp! {
    /// A ring of `K` masses.
    pub problem Ring {
        const K = 3;
        const RC = 0.25;
        const HALF = 3 / 2;
        const AREA = RC * RC * 3.0;
        states [p, v; K];
        controls [f];
        horizon 4;
        dt 0.1;
        dynamics {
            for i in 0..K {
                dot(p[i]) = v[i];
                dot(v[i]) = f - RC * p[i];
            }
        }
        minimize {
            stage += sq(f);
        }
    }
}

#[test]
fn constants_are_associated_with_their_values() {
    assert_eq!(Ring::K, 3.0);
    assert_eq!(Ring::RC, 0.25);
    // As inside an expression, `3 / 2` is 1.5.
    assert_eq!(Ring::HALF, 1.5);
    assert_eq!(Ring::AREA, 0.1875);
    // The family size sizes the model.
    assert_eq!(Ring::NX, 2 * Ring::K as usize);
    let d = Ring::ode(&[1.0; 6], &[0.0], &[]);
    assert_eq!(d[1], -Ring::RC);
}
