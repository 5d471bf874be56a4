//! The command line: help written for a terminal, and options that do not fit together
//! refused with a message.

use std::process::Command;

fn formation(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_formation"))
        .args(args)
        .output()
        .expect("the binary runs")
}

#[test]
fn help_is_plain_text() {
    let out = formation(&["--help"]);
    assert!(out.status.success());
    let help = String::from_utf8(out.stdout).unwrap();
    for option in [
        "--controller",
        "--robots",
        "--transport",
        "--share",
        "--kill",
    ] {
        assert!(help.contains(option), "{option} missing:\n{help}");
    }
    // No rustdoc link syntax, and the robot processes' own arguments stay hidden.
    assert!(!help.contains("[`") && !help.contains("`]"), "{help}");
    assert!(!help.contains("--robot-process"), "{help}");
}

#[test]
fn zenoh_runs_the_distributed_controller_only() {
    let out = formation(&[
        "--transport",
        "zenoh",
        "--controller",
        "both",
        "--updates",
        "1",
    ]);
    assert!(!out.status.success());
    let err = String::from_utf8(out.stderr).unwrap();
    assert!(err.contains("--controller distributed"), "{err}");
}

#[test]
fn safe_needs_shared_plans_and_the_paper_s_problems() {
    for (args, says) in [
        (&["--safe", "--updates", "1"][..], "--share plan"),
        (
            &[
                "--safe",
                "--controller",
                "distributed",
                "--transport",
                "zenoh",
                "--updates",
                "1",
            ],
            "--share plan",
        ),
        (
            &[
                "--safe",
                "--share",
                "plan",
                "--robots",
                "6",
                "--updates",
                "1",
            ],
            "three robots",
        ),
        (
            &[
                "--safe",
                "--share",
                "plan",
                "--hessian",
                "exact",
                "--updates",
                "1",
            ],
            "gauss-newton",
        ),
        (
            &["--safe", "--soft", "--share", "plan", "--updates", "1"],
            "--soft",
        ),
    ] {
        let out = formation(args);
        assert!(!out.status.success(), "{args:?}");
        let err = String::from_utf8(out.stderr).unwrap();
        assert!(err.contains(says), "{args:?}: {err}");
    }
    let help = String::from_utf8(formation(&["--help"]).stdout).unwrap();
    assert!(help.contains("--safe"), "{help}");
}

#[test]
fn disturbances_out_of_range_and_soft_for_other_fleets_are_refused() {
    for args in [
        &["--noise", "-0.1", "--updates", "1"][..],
        &["--mismatch", "0", "--updates", "1"],
        &["--soft", "--robots", "6", "--updates", "1"],
    ] {
        let out = formation(args);
        assert!(!out.status.success(), "{args:?}");
        let err = String::from_utf8(out.stderr).unwrap();
        assert!(err.starts_with("error: "), "{args:?}: {err}");
    }
    let help = String::from_utf8(formation(&["--help"]).stdout).unwrap();
    for option in ["--noise", "--mismatch", "--soft", "--seed"] {
        assert!(help.contains(option), "{option} missing:\n{help}");
    }
}
