#[doc(hidden)]
#[allow(non_snake_case)]
mod __ocp_Cart_3_24 {
    #[doc = " A cart pushed to the origin."]
    #[doc = ""]
    #[doc = " 2 states, 1 controls, 1 params, horizon 10, 2 path and 1 terminal constraint rows."]
    #[derive(
        :: core :: clone :: Clone,
        :: core :: marker :: Copy,
        :: core :: fmt :: Debug,
        :: core :: default :: Default,
    )]
    pub struct Cart;
    #[doc = " The solver type of this problem, as returned by its `solver()`."]
    pub type CartSolver = ::ocp_runtime::Solver<Cart, 2usize, 1usize, 1usize, 2usize, 1usize>;
    mod __impls {
        #[allow(
            non_snake_case,
            unused_variables,
            non_upper_case_globals,
            clippy::needless_late_init,
            clippy::eq_op,
            clippy::approx_constant,
            clippy::too_many_arguments
        )]
        impl super::Cart {
            #[doc = " Number of states."]
            pub const NX: ::core::primitive::usize = 2usize;
            #[doc = " Number of controls."]
            pub const NU: ::core::primitive::usize = 1usize;
            #[doc = " Number of params (per stage)."]
            pub const NP: ::core::primitive::usize = 1usize;
            #[doc = " Number of shooting intervals."]
            pub const N: ::core::primitive::usize = 10usize;
            #[doc = " Interval length in seconds."]
            pub const DT: ::core::primitive::f64 = 0.1f64;
            #[doc = " Number of path constraint rows."]
            pub const NC: ::core::primitive::usize = 2usize;
            #[doc = " Number of terminal constraint rows."]
            pub const NT: ::core::primitive::usize = 1usize;
            #[doc = " The problem's constant `W`."]
            pub const W: ::core::primitive::f64 = 0.1f64;
            #[doc = " The continuous-time dynamics `dx/dt = f(x, u, p)`."]
            #[inline]
            pub fn ode(
                x: &[::core::primitive::f64; 2usize],
                u: &[::core::primitive::f64; 1usize],
                p: &[::core::primitive::f64; 1usize],
            ) -> [::core::primitive::f64; 2usize] {
                let (t0, t1);
                t0 = 0.1f64 * x[1usize];
                t1 = u[0usize] - t0;
                [x[1usize], t1]
            }
            #[doc = " The state after one interval `DT` with the declared integrator."]
            #[inline]
            pub fn discrete_dynamics(
                x: &[::core::primitive::f64; 2usize],
                u: &[::core::primitive::f64; 1usize],
                p: &[::core::primitive::f64; 1usize],
            ) -> [::core::primitive::f64; 2usize] {
                let x = ::core::convert::From::from(*x);
                let u = ::core::convert::From::from(*u);
                let p = ::core::convert::From::from(*p);
                let next = <Self as ::ocp_runtime::Problem<
                    2usize,
                    1usize,
                    1usize,
                    2usize,
                    1usize,
                >>::dynamics(&x, &u, &p);
                ::core::convert::From::from(next)
            }
            #[doc = " The state after one interval, or why the step fails: `Error::IntegratorFailed` where the Newton iteration of an implicit integrator (`gauss`, `radau`) does not converge, `Error::ModelNonFinite` where a value is not finite (`stage` 0: one interval)."]
            #[inline]
            pub fn try_discrete_dynamics(
                x: &[::core::primitive::f64; 2usize],
                u: &[::core::primitive::f64; 1usize],
                p: &[::core::primitive::f64; 1usize],
            ) -> ::core::result::Result<[::core::primitive::f64; 2usize], ::ocp_runtime::Error>
            {
                let x = ::core::convert::From::from(*x);
                let u = ::core::convert::From::from(*u);
                let p = ::core::convert::From::from(*p);
                let next = <Self as ::ocp_runtime::Problem<
                    2usize,
                    1usize,
                    1usize,
                    2usize,
                    1usize,
                >>::dynamics(&x, &u, &p);
                if ::core::iter::Iterator::all(&mut next.iter(), |v| {
                    <::core::primitive::f64>::is_finite(*v)
                }) {
                    return ::core::result::Result::Ok(::core::convert::From::from(next));
                }
                :: core :: result :: Result :: Err (match < Self as :: ocp_runtime :: Problem < 2usize , 1usize , 1usize , 2usize , 1usize > > :: dynamics_failure (& x , & u , & p) { :: core :: option :: Option :: Some (failure) => :: ocp_runtime :: Error :: IntegratorFailed { stage : 0 , step : failure . step , residual : failure . residual , singular : failure . singular , } , :: core :: option :: Option :: None => :: ocp_runtime :: Error :: ModelNonFinite { what : "dynamics" , stage : 0 , } , })
            }
            #[doc = " The exact Jacobians of `discrete_dynamics`, row-major: `a[i][j]` = d next_i / d x_j, `b[i][j]` = d next_i / d u_j."]
            #[inline]
            pub fn discrete_dynamics_jacobian(
                x: &[::core::primitive::f64; 2usize],
                u: &[::core::primitive::f64; 1usize],
                p: &[::core::primitive::f64; 1usize],
            ) -> (
                [[::core::primitive::f64; 2usize]; 2usize],
                [[::core::primitive::f64; 1usize]; 2usize],
            ) {
                let x = ::core::convert::From::from(*x);
                let u = ::core::convert::From::from(*u);
                let p = ::core::convert::From::from(*p);
                let mut next = ::ocp_runtime::nalgebra::zero();
                let mut A = ::ocp_runtime::nalgebra::zero();
                let mut B = ::ocp_runtime::nalgebra::zero();
                < Self as :: ocp_runtime :: Problem < 2usize , 1usize , 1usize , 2usize , 1usize > > :: dynamics_sens (& x , & u , & p , & mut next , & mut A , & mut B) ;
                (
                    ::core::convert::From::from(A.transpose()),
                    ::core::convert::From::from(B.transpose()),
                )
            }
            #[doc = " A solver with default options."]
            #[inline]
            pub fn solver() -> ::ocp_runtime::Solver<Self, 2usize, 1usize, 1usize, 2usize, 1usize> {
                ::ocp_runtime::Solver::new(
                    <::ocp_runtime::SqpOptions as ::core::default::Default>::default(),
                )
            }
            #[doc = " A solver with the given options (checked when the solver is used)."]
            #[inline]
            pub fn solver_with(
                options: ::ocp_runtime::SqpOptions,
            ) -> ::ocp_runtime::Solver<Self, 2usize, 1usize, 1usize, 2usize, 1usize> {
                ::ocp_runtime::Solver::new(options)
            }
            #[doc = " A solver with the given options, or the error of the first invalid one."]
            #[inline]
            pub fn try_solver_with(
                options: ::ocp_runtime::SqpOptions,
            ) -> ::core::result::Result<
                ::ocp_runtime::Solver<Self, 2usize, 1usize, 1usize, 2usize, 1usize>,
                ::ocp_runtime::Error,
            > {
                ::ocp_runtime::Solver::try_new(options)
            }
        }
        #[allow(
            non_snake_case,
            unused_variables,
            non_upper_case_globals,
            clippy::needless_late_init,
            clippy::eq_op,
            clippy::approx_constant,
            clippy::too_many_arguments
        )]
        impl ::ocp_runtime::Problem<2usize, 1usize, 1usize, 2usize, 1usize> for super::Cart {
            const N: ::core::primitive::usize = 10usize;
            const DT: ::core::primitive::f64 = 0.1f64;
            const STATE_NAMES: [&'static ::core::primitive::str; 2usize] = ["p", "v"];
            const CONTROL_NAMES: [&'static ::core::primitive::str; 1usize] = ["f"];
            const PARAM_NAMES: [&'static ::core::primitive::str; 1usize] = ["target"];
            const CONSTRAINT_KINDS: [::ocp_runtime::ConstraintKind; 2usize] = [
                ::ocp_runtime::ConstraintKind::Control,
                ::ocp_runtime::ConstraintKind::State,
            ];
            const SIMPLE_BOUNDS: [::ocp_runtime::SimpleBound; 2usize] = [
                ::ocp_runtime::SimpleBound::Control(0usize),
                ::ocp_runtime::SimpleBound::No,
            ];
            const TERMINAL_SIMPLE_BOUNDS: [::ocp_runtime::SimpleBound; 1usize] =
                [::ocp_runtime::SimpleBound::State(1usize)];
            const CONSTRAINT_TEXT: [&'static ::core::primitive::str; 2usize] =
                ["f in -1.0..=1.0", "p * v <= 2.0"];
            const TERMINAL_CONSTRAINT_TEXT: [&'static ::core::primitive::str; 1usize] =
                ["v == 0.0"];
            const A_PATTERN: [[::core::primitive::bool; 2usize]; 2usize] =
                [[true, true], [false, true]];
            const B_PATTERN: [[::core::primitive::bool; 1usize]; 2usize] = [[false], [true]];
            const CX_PATTERN: [[::core::primitive::bool; 2usize]; 2usize] =
                [[false, false], [true, true]];
            const CU_PATTERN: [[::core::primitive::bool; 1usize]; 2usize] = [[true], [false]];
            const CONSTANT_COST_HESSIAN: ::core::primitive::bool = true;
            const Q_PATTERN: [[::core::primitive::bool; 2usize]; 2usize] =
                [[true, false], [false, false]];
            const S_PATTERN: [[::core::primitive::bool; 2usize]; 1usize] = [[false, false]];
            const R_PATTERN: [[::core::primitive::bool; 1usize]; 1usize] = [[true]];
            const QN_PATTERN: [[::core::primitive::bool; 2usize]; 2usize] =
                [[true, false], [false, true]];
            const ROW_CURVATURE: ::core::primitive::bool = true;
            #[inline]
            fn dynamics(
                x: &::ocp_runtime::nalgebra::SVector<::core::primitive::f64, 2usize>,
                u: &::ocp_runtime::nalgebra::SVector<::core::primitive::f64, 1usize>,
                p: &::ocp_runtime::nalgebra::SVector<::core::primitive::f64, 1usize>,
            ) -> ::ocp_runtime::nalgebra::SVector<::core::primitive::f64, 2usize> {
                let (t0, t1, t2, t3, t4);
                t0 = 0.1f64 * x[1usize];
                t1 = u[0usize] - t0;
                t2 = x[0usize] + t0;
                t3 = 0.1f64 * t1;
                t4 = x[1usize] + t3;
                < :: ocp_runtime :: nalgebra :: SVector < :: core :: primitive :: f64 , 2usize > as :: core :: convert :: From < [:: core :: primitive :: f64 ; 2usize] >> :: from ([t2 , t4])
            }
            #[inline]
            fn dynamics_sens(
                x: &::ocp_runtime::nalgebra::SVector<::core::primitive::f64, 2usize>,
                u: &::ocp_runtime::nalgebra::SVector<::core::primitive::f64, 1usize>,
                p: &::ocp_runtime::nalgebra::SVector<::core::primitive::f64, 1usize>,
                next: &mut ::ocp_runtime::nalgebra::SVector<::core::primitive::f64, 2usize>,
                A: &mut ::ocp_runtime::nalgebra::SMatrix<::core::primitive::f64, 2usize, 2usize>,
                B: &mut ::ocp_runtime::nalgebra::SMatrix<::core::primitive::f64, 2usize, 1usize>,
            ) -> () {
                let (t0, t1, t2, t3, t4);
                t0 = 0.1f64 * x[1usize];
                t1 = u[0usize] - t0;
                t2 = x[0usize] + t0;
                t3 = 0.1f64 * t1;
                t4 = x[1usize] + t3;
                next[0usize] = t2;
                next[1usize] = t4;
                A[(0usize, 0usize)] = 1f64;
                A[(0usize, 1usize)] = 0.1f64;
                A[(1usize, 1usize)] = 0.99f64;
                B[(1usize, 0usize)] = 0.1f64;
            }
            #[inline]
            fn stage_cost(
                x: &::ocp_runtime::nalgebra::SVector<::core::primitive::f64, 2usize>,
                u: &::ocp_runtime::nalgebra::SVector<::core::primitive::f64, 1usize>,
                p: &::ocp_runtime::nalgebra::SVector<::core::primitive::f64, 1usize>,
            ) -> ::core::primitive::f64 {
                let (t0, t1, t2, t3, t4);
                t0 = x[0usize] - p[0usize];
                t1 = t0 * t0;
                t2 = u[0usize] * u[0usize];
                t3 = 0.1f64 * t2;
                t4 = t1 + t3;
                t4
            }
            #[inline]
            fn stage_cost_grad(
                x: &::ocp_runtime::nalgebra::SVector<::core::primitive::f64, 2usize>,
                u: &::ocp_runtime::nalgebra::SVector<::core::primitive::f64, 1usize>,
                p: &::ocp_runtime::nalgebra::SVector<::core::primitive::f64, 1usize>,
                gx: &mut ::ocp_runtime::nalgebra::SVector<::core::primitive::f64, 2usize>,
                gu: &mut ::ocp_runtime::nalgebra::SVector<::core::primitive::f64, 1usize>,
            ) -> ::core::primitive::f64 {
                let (t0, t1, t2, t3, t4, t5, t6, t7);
                t0 = x[0usize] - p[0usize];
                t1 = t0 * t0;
                t2 = u[0usize] * u[0usize];
                t3 = 0.1f64 * t2;
                t4 = t1 + t3;
                t5 = t0 * 2f64;
                t6 = u[0usize] * 2f64;
                t7 = 0.1f64 * t6;
                gx[0usize] = t5;
                gu[0usize] = t7;
                t4
            }
            #[inline]
            fn stage_cost_hess(
                x: &::ocp_runtime::nalgebra::SVector<::core::primitive::f64, 2usize>,
                u: &::ocp_runtime::nalgebra::SVector<::core::primitive::f64, 1usize>,
                p: &::ocp_runtime::nalgebra::SVector<::core::primitive::f64, 1usize>,
                Q: &mut ::ocp_runtime::nalgebra::SMatrix<::core::primitive::f64, 2usize, 2usize>,
                S: &mut ::ocp_runtime::nalgebra::SMatrix<::core::primitive::f64, 1usize, 2usize>,
                R: &mut ::ocp_runtime::nalgebra::SMatrix<::core::primitive::f64, 1usize, 1usize>,
            ) -> () {
                Q[(0usize, 0usize)] = 2f64;
                R[(0usize, 0usize)] = 0.2f64;
            }
            #[inline]
            fn terminal_cost(
                x: &::ocp_runtime::nalgebra::SVector<::core::primitive::f64, 2usize>,
                p: &::ocp_runtime::nalgebra::SVector<::core::primitive::f64, 1usize>,
            ) -> ::core::primitive::f64 {
                let (t0, t1, t2, t3, t4);
                t0 = x[0usize] - p[0usize];
                t1 = t0 * t0;
                t2 = t1 * 10f64;
                t3 = x[1usize] * x[1usize];
                t4 = t2 + t3;
                t4
            }
            #[inline]
            fn terminal_cost_grad(
                x: &::ocp_runtime::nalgebra::SVector<::core::primitive::f64, 2usize>,
                p: &::ocp_runtime::nalgebra::SVector<::core::primitive::f64, 1usize>,
                gx: &mut ::ocp_runtime::nalgebra::SVector<::core::primitive::f64, 2usize>,
            ) -> ::core::primitive::f64 {
                let (t0, t1, t2, t3, t4, t5, t6, t7);
                t0 = x[0usize] - p[0usize];
                t1 = t0 * t0;
                t2 = t1 * 10f64;
                t3 = x[1usize] * x[1usize];
                t4 = t2 + t3;
                t5 = t0 * 2f64;
                t6 = 10f64 * t5;
                t7 = x[1usize] * 2f64;
                gx[0usize] = t6;
                gx[1usize] = t7;
                t4
            }
            #[inline]
            fn terminal_cost_hess(
                x: &::ocp_runtime::nalgebra::SVector<::core::primitive::f64, 2usize>,
                p: &::ocp_runtime::nalgebra::SVector<::core::primitive::f64, 1usize>,
                Q: &mut ::ocp_runtime::nalgebra::SMatrix<::core::primitive::f64, 2usize, 2usize>,
            ) -> () {
                Q[(0usize, 0usize)] = 20f64;
                Q[(1usize, 1usize)] = 2f64;
            }
            #[inline]
            fn constraints(
                x: &::ocp_runtime::nalgebra::SVector<::core::primitive::f64, 2usize>,
                u: &::ocp_runtime::nalgebra::SVector<::core::primitive::f64, 1usize>,
                p: &::ocp_runtime::nalgebra::SVector<::core::primitive::f64, 1usize>,
                g: &mut ::ocp_runtime::nalgebra::SVector<::core::primitive::f64, 2usize>,
            ) -> () {
                let (t0,);
                t0 = x[1usize] * x[0usize];
                g[0usize] = u[0usize];
                g[1usize] = t0;
            }
            #[inline]
            fn constraints_jac(
                x: &::ocp_runtime::nalgebra::SVector<::core::primitive::f64, 2usize>,
                u: &::ocp_runtime::nalgebra::SVector<::core::primitive::f64, 1usize>,
                p: &::ocp_runtime::nalgebra::SVector<::core::primitive::f64, 1usize>,
                g: &mut ::ocp_runtime::nalgebra::SVector<::core::primitive::f64, 2usize>,
                Cx: &mut ::ocp_runtime::nalgebra::SMatrix<::core::primitive::f64, 2usize, 2usize>,
                Cu: &mut ::ocp_runtime::nalgebra::SMatrix<::core::primitive::f64, 2usize, 1usize>,
            ) -> () {
                let (t0,);
                t0 = x[1usize] * x[0usize];
                g[0usize] = u[0usize];
                g[1usize] = t0;
                Cx[(1usize, 0usize)] = x[1usize];
                Cx[(1usize, 1usize)] = x[0usize];
                Cu[(0usize, 0usize)] = 1f64;
            }
            #[inline]
            fn constraint_bounds(
                p: &::ocp_runtime::nalgebra::SVector<::core::primitive::f64, 1usize>,
                lo: &mut ::ocp_runtime::nalgebra::SVector<::core::primitive::f64, 2usize>,
                hi: &mut ::ocp_runtime::nalgebra::SVector<::core::primitive::f64, 2usize>,
            ) -> () {
                lo[0usize] = (-1f64);
                lo[1usize] = ::core::primitive::f64::NEG_INFINITY;
                hi[0usize] = 1f64;
                hi[1usize] = 2f64;
            }
            #[inline]
            fn terminal_constraints(
                x: &::ocp_runtime::nalgebra::SVector<::core::primitive::f64, 2usize>,
                p: &::ocp_runtime::nalgebra::SVector<::core::primitive::f64, 1usize>,
                g: &mut ::ocp_runtime::nalgebra::SVector<::core::primitive::f64, 1usize>,
            ) -> () {
                g[0usize] = x[1usize];
            }
            #[inline]
            fn terminal_constraints_jac(
                x: &::ocp_runtime::nalgebra::SVector<::core::primitive::f64, 2usize>,
                p: &::ocp_runtime::nalgebra::SVector<::core::primitive::f64, 1usize>,
                g: &mut ::ocp_runtime::nalgebra::SVector<::core::primitive::f64, 1usize>,
                Cx: &mut ::ocp_runtime::nalgebra::SMatrix<::core::primitive::f64, 1usize, 2usize>,
            ) -> () {
                g[0usize] = x[1usize];
                Cx[(0usize, 1usize)] = 1f64;
            }
            #[inline]
            fn terminal_constraint_bounds(
                p: &::ocp_runtime::nalgebra::SVector<::core::primitive::f64, 1usize>,
                lo: &mut ::ocp_runtime::nalgebra::SVector<::core::primitive::f64, 1usize>,
                hi: &mut ::ocp_runtime::nalgebra::SVector<::core::primitive::f64, 1usize>,
            ) -> () {
                lo[0usize] = 0f64;
                hi[0usize] = 0f64;
            }
            #[inline]
            fn stage_rows_hess(
                x: &::ocp_runtime::nalgebra::SVector<::core::primitive::f64, 2usize>,
                u: &::ocp_runtime::nalgebra::SVector<::core::primitive::f64, 1usize>,
                p: &::ocp_runtime::nalgebra::SVector<::core::primitive::f64, 1usize>,
                mu: &::ocp_runtime::nalgebra::SVector<::core::primitive::f64, 2usize>,
                Q: &mut ::ocp_runtime::nalgebra::SMatrix<::core::primitive::f64, 2usize, 2usize>,
                S: &mut ::ocp_runtime::nalgebra::SMatrix<::core::primitive::f64, 1usize, 2usize>,
                R: &mut ::ocp_runtime::nalgebra::SMatrix<::core::primitive::f64, 1usize, 1usize>,
            ) -> () {
                Q[(0usize, 1usize)] = mu[1usize];
                Q[(1usize, 0usize)] = mu[1usize];
            }
            #[inline]
            fn terminal_rows_hess(
                x: &::ocp_runtime::nalgebra::SVector<::core::primitive::f64, 2usize>,
                p: &::ocp_runtime::nalgebra::SVector<::core::primitive::f64, 1usize>,
                mu: &::ocp_runtime::nalgebra::SVector<::core::primitive::f64, 2usize>,
                mu_t: &::ocp_runtime::nalgebra::SVector<::core::primitive::f64, 1usize>,
                Q: &mut ::ocp_runtime::nalgebra::SMatrix<::core::primitive::f64, 2usize, 2usize>,
            ) -> () {
                Q[(0usize, 1usize)] = mu[1usize];
                Q[(1usize, 0usize)] = mu[1usize];
            }
        }
    }
}
#[allow(unused_imports)]
pub use __ocp_Cart_3_24::{Cart, CartSolver};
