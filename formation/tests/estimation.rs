//! Moving horizon estimation in the formation's closed loop: with noisy measurements and wheels
//! that deliver 90 % of the command, the estimators' pose error falls below the measurement
//! noise once their windows fill, the slips come out at 0.9, and the centralized controller fed
//! by the estimates brings the robots to their references keeping its distance and obstacle
//! constraints.

use formation::config::Disturbance;
use formation::estimate::{WINDOW, closed_loop};
use formation::scenario::Scenario;

fn rms(v: impl Iterator<Item = f64>) -> f64 {
    let (sum, n) = v.fold((0.0, 0), |(s, n), e| (s + e * e, n + 1));
    (sum / n as f64).sqrt()
}

#[test]
fn the_estimates_beat_the_measurements_and_the_loop_keeps_its_constraints() {
    let d = Disturbance {
        noise: 0.02,
        mismatch: 0.9,
        seed: 7,
    };
    let run = closed_loop(&d, 120, true).unwrap();
    assert_eq!(run.mpc_failures, 0);
    // The position error of the estimates and of the measurements, once the windows are full.
    let after = WINDOW..run.estimates.len();
    let est = rms(after.clone().flat_map(|j| {
        (0..3).flat_map({
            let run = &run;
            move |i| (0..2).map(move |c| run.estimates[j][i].pose[c] - run.states[j][i][c])
        })
    }));
    let meas = rms(after.clone().flat_map(|j| {
        (0..3).flat_map({
            let run = &run;
            move |i| (0..2).map(move |c| run.measured[j][i][c] - run.states[j][i][c])
        })
    }));
    eprintln!("rms position error: estimates {est:.4} m, measurements {meas:.4} m");
    assert!(est < 0.5 * meas, "estimates {est}, measurements {meas}");
    assert!(est < d.noise);
    let last = run.estimates.last().unwrap();
    for e in last {
        assert!(e.from_window);
        assert!((e.slip - 0.9).abs() < 0.02, "{last:?}");
    }
    // The true poses keep the obstacles, the map and the distance of 2 RC = 0.5 m (planned
    // with a margin of 2 cm for the estimates' error), from the first update planned from a
    // full window, and keep it better than the same controller fed by the measurements.
    let min_distance = |states: &[Vec<[f64; 3]>]| {
        (states.iter())
            .flat_map(|p| {
                [(0, 1), (0, 2), (1, 2)].map(|(i, j)| (p[i][0] - p[j][0]).hypot(p[i][1] - p[j][1]))
            })
            .fold(f64::INFINITY, f64::min)
    };
    for poses in &run.states {
        for (i, &[x, y, _]) in poses.iter().enumerate() {
            let e1 = (x - 3.0).powi(2) / 2.25 + (y - 1.5).powi(2) / 0.25;
            let e2 = (x - 3.5).powi(2) / 2.25 + (y - 6.5).powi(2) / 0.25;
            assert!(
                e1 >= 0.9 && e2 >= 0.9,
                "robot {i} in an obstacle at {x}, {y}"
            );
            assert!((-0.05..=8.05).contains(&x) && (-0.05..=8.05).contains(&y));
        }
    }
    let raw = closed_loop(&d, 120, false).unwrap();
    let (with, without) = (
        min_distance(&run.states[WINDOW + 1..]),
        min_distance(&raw.states[WINDOW + 1..]),
    );
    eprintln!("smallest distance {with:.4} m with the estimates, {without:.4} m without");
    assert!(with >= 0.5, "{with}");
    assert!(with > without, "{with} {without}");
    // The references are reached.
    let sc = Scenario::paper();
    let end = run.states.last().unwrap();
    for i in 0..3 {
        let e = (end[i][0] - sc.refs[i][0]).hypot(end[i][1] - sc.refs[i][1]);
        assert!(e < 0.3, "robot {i} ends {e} m from its reference");
    }
}
