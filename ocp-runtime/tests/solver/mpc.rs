//! The `Mpc` trait: the solvers of two different problems, driven through `&mut dyn Mpc` in
//! one closed loop, do exactly what their own methods do; errors and reports come through the
//! trait unchanged.

use crate::models::{LqBox, UnicycleObs};
use ocp_runtime::{Error, Mpc, SolveStatus, SqpOptions};

const XR: [f64; 3] = [6.5, 4.0, 0.0];

fn options() -> SqpOptions {
    SqpOptions {
        tol: 1e-8,
        max_iter: 200,
        ..Default::default()
    }
}

/// One update of a closed loop written once for any problem: shift (after the first), set the
/// measured state, solve by full SQP or one real-time iteration; the plant is the model, which
/// the solution's stage 1 predicts.
fn update(mpc: &mut dyn Mpc, first: bool, rti: bool) -> Result<Vec<f64>, Error> {
    let x = mpc.state(1).to_vec();
    mpc.shift();
    let report = if first || !rti {
        mpc.set_initial_state(&x)?;
        mpc.solve()?
    } else {
        mpc.rti_prepare();
        mpc.rti_feedback(&x)?
    };
    assert_eq!(
        mpc.last_report(),
        Some(report),
        "the last report is the one returned"
    );
    Ok(mpc.control(0).to_vec())
}

#[test]
fn one_loop_drives_the_solvers_of_two_problems_as_their_own_methods_do() {
    let mut unicycle = UnicycleObs::solver_with(options());
    unicycle.set_params(&XR).unwrap();
    unicycle.set_initial_state(&[1.0, 1.0, 0.0]).unwrap();
    let mut lq = LqBox::solver_with(options());
    lq.set_initial_state(&[1.0, 0.0, -0.5, 0.2]).unwrap();
    // The same problems, driven by their inherent methods: the oracle.
    let mut twin_u = UnicycleObs::solver_with(options());
    twin_u.set_params(&XR).unwrap();
    twin_u.set_initial_state(&[1.0, 1.0, 0.0]).unwrap();
    let mut twin_l = LqBox::solver_with(options());
    twin_l.set_initial_state(&[1.0, 0.0, -0.5, 0.2]).unwrap();

    {
        let fleet: [&mut dyn Mpc; 2] = [&mut unicycle, &mut lq];
        let want = [
            (3, 2, 3, UnicycleObs::N, UnicycleObs::DT),
            (4, 2, 0, LqBox::N, LqBox::DT),
        ];
        for (mpc, want) in fleet.into_iter().zip(want) {
            assert_eq!(
                (mpc.nx(), mpc.nu(), mpc.np(), mpc.horizon(), mpc.dt()),
                want
            );
            assert_eq!(mpc.last_report(), None, "no solve yet");
            let r = mpc.solve().unwrap();
            assert_eq!(r.status, SolveStatus::Converged);
        }
    }
    assert_eq!(twin_u.solve().unwrap().status, SolveStatus::Converged);
    assert_eq!(twin_l.solve().unwrap().status, SolveStatus::Converged);

    for j in 0..6 {
        let rti = j >= 3;
        let mut fleet: Vec<&mut dyn Mpc> = vec![&mut unicycle, &mut lq];
        let got: Vec<Vec<f64>> = fleet
            .iter_mut()
            .map(|m| update(&mut **m, false, rti).unwrap())
            .collect();
        // The oracle, the same update by the inherent methods.
        let x = twin_u.state(1).to_vec();
        twin_u.shift();
        let y = twin_l.state(1).to_vec();
        twin_l.shift();
        if rti {
            twin_u.rti_prepare();
            twin_u.rti_feedback(&x).unwrap();
            twin_l.rti_prepare();
            twin_l.rti_feedback(&y).unwrap();
        } else {
            twin_u.set_initial_state(&x).unwrap();
            twin_u.solve().unwrap();
            twin_l.set_initial_state(&y).unwrap();
            twin_l.solve().unwrap();
        }
        assert_eq!(got[0], twin_u.control(0), "unicycle, update {j}");
        assert_eq!(got[1], twin_l.control(0), "box LQ, update {j}");
        assert_eq!(fleet[0].state(0), x.as_slice(), "x_0 is the measurement");
        assert_eq!(fleet[1].state(0), y.as_slice());
        assert!((-0.25..=0.6).contains(&got[0][0]) && (-1.0..=1.0).contains(&got[1][0]));
    }
    let fleet: [&dyn Mpc; 2] = [&unicycle, &lq];
    for m in fleet {
        assert_eq!(m.path_slack(m.horizon()).len(), m.path_slack(0).len());
        assert!(m.path_slack(0).iter().all(|s| *s == 0.0), "no soft rows");
        assert!(m.objective().is_finite());
    }
    assert_eq!(unicycle.params(UnicycleObs::N), XR);
    assert_eq!(lq.terminal_slack(), twin_l.terminal_slack());
    assert_eq!(lq.terminal_slack().len(), 1);
    assert_eq!(unicycle.objective(), twin_u.objective());
}

#[test]
fn errors_come_through_the_trait_and_clear_the_last_report() {
    let mut boxed: Vec<Box<dyn Mpc>> = vec![
        Box::new(UnicycleObs::solver_with(options())),
        Box::new(LqBox::solver_with(options())),
    ];
    for m in &mut boxed {
        assert_eq!(m.solve(), Err(Error::MissingInitialState));
        let nx = m.nx();
        let err = m.set_initial_state(&[0.0; 5]).unwrap_err();
        assert_eq!(
            err,
            Error::WrongLength {
                what: "initial state",
                expected: nx,
                found: 5
            }
        );
        let horizon = m.horizon();
        assert!(matches!(
            m.set_state_guess(horizon + 1, &vec![0.0; nx]),
            Err(Error::StageOutOfRange { .. })
        ));
        m.set_initial_state(&vec![0.5; nx]).unwrap();
        assert!(m.solve().is_ok() && m.last_report().is_some());
        // A feedback without a prepared QP fails, and leaves no report behind.
        assert_eq!(m.rti_feedback(&vec![0.5; nx]), Err(Error::NotPrepared));
        assert_eq!(m.last_report(), None);
    }
    // A boxed solver is an `impl Mpc` too.
    fn horizon_of(m: &impl Mpc) -> usize {
        m.horizon()
    }
    assert_eq!(horizon_of(&boxed[0]), UnicycleObs::N);
}
