use ocp_tests::models::Unicycle;

#[test]
fn dimensions_follow_the_declaration() {
    assert_eq!(
        (Unicycle::NX, Unicycle::NU, Unicycle::NP, Unicycle::N),
        (3, 2, 3, 30)
    );
    assert_eq!(Unicycle::DT, 0.3);
    assert_eq!(Unicycle::NC, 4);
}

#[test]
fn ode_is_the_unicycle() {
    let f = Unicycle::ode(&[1.0, 2.0, 0.3], &[0.5, 0.2], &[0.0; 3]);
    assert_eq!(f, [0.5 * 0.3f64.cos(), 0.5 * 0.3f64.sin(), 0.2]);
}
