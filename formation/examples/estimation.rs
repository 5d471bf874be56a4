//! The formation's centralized controller fed by moving horizon estimation: noisy measured
//! poses and wheels that deliver a fraction of the command, estimated by one window per robot
//! ([`formation::estimate`]); writes `out/estimation.svg` and `.png` and prints the errors and
//! the time per update.
//!
//! `cargo run --release -p formation --example estimation -- [noise] [mismatch]` (defaults 0.02
//! and 0.9).

use formation::config::Disturbance;
use formation::estimate::{WINDOW, closed_loop};

fn median(v: &[f64]) -> f64 {
    let mut v = v.to_vec();
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn rms(v: impl Iterator<Item = f64>) -> f64 {
    let (sum, n) = v.fold((0.0, 0), |(s, n), e| (s + e * e, n + 1));
    (sum / n.max(1) as f64).sqrt()
}

fn main() -> Result<(), formation::Error> {
    let mut args = std::env::args().skip(1).map(|a| a.parse::<f64>());
    let noise = args.next().transpose().ok().flatten().unwrap_or(0.02);
    let mismatch = args.next().transpose().ok().flatten().unwrap_or(0.9);
    let d = Disturbance {
        noise,
        mismatch,
        seed: 1,
    };
    let run = closed_loop(&d, 200, true)?;
    let after = WINDOW..run.estimates.len();
    let error = |pick: &dyn Fn(usize, usize) -> [f64; 3]| {
        let mut e = Vec::new();
        for j in after.clone() {
            for i in 0..3 {
                let (p, x) = (pick(j, i), run.states[j][i]);
                e.push((p[0] - x[0]).hypot(p[1] - x[1]));
            }
        }
        rms(e.into_iter())
    };
    let meas = error(&|j, i| run.measured[j][i]);
    let est = error(&|j, i| run.estimates[j][i].pose);
    let min_distance = |run: &formation::estimate::EstimatedRun| {
        (run.states[WINDOW + 1..].iter())
            .flat_map(|p| {
                [(0, 1), (0, 2), (1, 2)].map(|(i, j)| (p[i][0] - p[j][0]).hypot(p[i][1] - p[j][1]))
            })
            .fold(f64::INFINITY, f64::min)
    };
    let raw = closed_loop(&d, 200, false)?;
    let slips: Vec<String> = (run.estimates.last().unwrap().iter())
        .map(|e| format!("{:.4}", e.slip))
        .collect();
    println!("noise {noise} m/rad, wheels deliver {mismatch}, 200 updates");
    println!(
        "rms position error after the windows fill: measured {meas:.4} m, estimated {est:.4} m"
    );
    println!(
        "estimated slips at the end: {} (true {mismatch})",
        slips.join(", ")
    );
    println!(
        "smallest distance between robots after the first update from a full window: {:.4} m with the estimates, {:.4} m with the measurements as they are (2 RC = 0.5 m, planned with a margin of 2 cm)",
        min_distance(&run),
        min_distance(&raw)
    );
    println!(
        "median time per update: estimator {:.1} us, MPC of the same model and horizon {:.1} us, centralized MPC {:.1} us; {} MPC updates not converged",
        1e6 * median(&run.mhe_times[WINDOW..]),
        1e6 * median(&run.same_size_mpc_times[WINDOW..]),
        1e6 * median(&run.mpc_times[WINDOW..]),
        run.mpc_failures
    );
    for path in formation::plot::estimation(&run, &d, std::path::Path::new("out"))? {
        println!("wrote {}", path.display());
    }
    Ok(())
}
