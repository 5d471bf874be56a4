//! The library's outputs on a short run of both controllers: `summary.json` has the contract's
//! shape, and the CSV histories and figures are written.

use formation::config::{ControllerKind, Mode, RunConfig};
use formation::sim::simulate;
use serde_json::Value;
use std::path::PathBuf;

fn out_dir() -> PathBuf {
    let dir = std::env::temp_dir().join(format!("formation-summary-test-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

fn number(v: &Value, path: &str) -> f64 {
    let mut at = v;
    for key in path.split('.') {
        at = at
            .get(key)
            .unwrap_or_else(|| panic!("missing key `{path}`"));
    }
    at.as_f64()
        .unwrap_or_else(|| panic!("`{path}` is not a number: {at}"))
}

#[test]
fn summary_json_has_every_key() {
    let runs: Vec<_> = [ControllerKind::Centralized, ControllerKind::Distributed]
        .into_iter()
        .map(|controller| {
            // A full solve first, then real-time iterations: short, and cheap in a debug build.
            let config = RunConfig {
                mode: Mode::Rti,
                updates: 4,
                ..Default::default()
            };
            simulate(&config, controller, |_| {}).unwrap()
        })
        .collect();
    let dir = out_dir();
    let (_, files) = formation::write_outputs(&dir, &runs).unwrap();

    let text = std::fs::read_to_string(dir.join("summary.json")).unwrap();
    let v: Value = serde_json::from_str(&text).unwrap();
    for name in ["centralized", "distributed"] {
        let c = &v[name];
        assert!(c.is_object(), "`{name}` missing");
        let robots = c["robots"].as_array().expect("`robots` is an array");
        assert_eq!(robots.len(), 3);
        for r in robots {
            let e = r["final_error"]
                .as_array()
                .expect("`final_error` is an array");
            assert_eq!(e.len(), 3);
            assert!(e.iter().all(Value::is_f64));
            assert!(number(r, "energy_sq") > 0.0);
            assert!(number(r, "energy") > 0.0);
        }
        for key in [
            "min_distance",
            "min_obstacle_level",
            "min_map_margin",
            "min_distance_between_samples",
            "min_obstacle_level_between_samples",
            "first_objective",
            "time_ms.mean",
            "time_ms.median",
            "time_ms.max",
            "time_ms_after_first.mean",
            "time_ms_after_first.median",
            "time_ms_after_first.max",
            "sqp_iterations.mean",
        ] {
            assert!(number(c, key).is_finite(), "`{name}.{key}`");
        }
        assert!(c["sqp_iterations"]["max"].is_u64());
        assert_eq!(c["qp_failures"].as_u64(), Some(0));
        assert!(number(c, "min_distance") >= number(c, "min_distance_between_samples"));
    }
    for key in ["mean", "median", "max"] {
        let slowest = number(&v["distributed"]["time_ms"], key);
        let sum = number(&v["distributed"]["time_ms_sum"], key);
        assert!(
            sum >= slowest,
            "distributed time_ms_sum.{key} {sum} < time_ms.{key} {slowest}"
        );
    }

    for stem in ["centralized", "distributed"] {
        let csv = std::fs::read_to_string(dir.join(format!("{stem}.csv"))).unwrap();
        assert_eq!(csv.lines().count(), 1 + 5, "header and 5 nodes");
        for fig in ["paths", "states", "controls"] {
            for ext in ["svg", "png"] {
                let f = dir.join(format!("{stem}_{fig}.{ext}"));
                assert!(files.contains(&f), "{} not reported", f.display());
                assert!(
                    std::fs::metadata(&f).unwrap().len() > 1000,
                    "{} is empty",
                    f.display()
                );
            }
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
}
