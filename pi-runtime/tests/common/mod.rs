//! Hand-written Theorem 1 controllers for the paper's examples E1–E3 (docs/examples.md), derived by
//! hand from docs/method.md §1, so the runtime can be tested independently of `#[pi_system]`.
#![allow(dead_code, clippy::neg_cmp_op_on_partial_ord)]

use pi_runtime::{ControlError, Controller, Plant};

fn finite_or<const N: usize>(x: &[f64; N]) -> Result<(), ControlError> {
    match x.iter().position(|v| !v.is_finite()) {
        Some(index) => Err(ControlError::NonFiniteState { index }),
        None => Ok(()),
    }
}

fn checked(u: f64) -> Result<f64, ControlError> {
    if u.is_finite() {
        Ok(u)
    } else {
        Err(ControlError::NonFiniteOutput { value: u })
    }
}

fn bidiagonal<const N: usize>(alpha: &[f64; N], theta: &[f64]) -> [[f64; N]; N] {
    let mut a = [[0.0; N]; N];
    for m in 0..N {
        a[m][m] = -alpha[m] / 2.0;
        if m + 1 < N {
            a[m][m + 1] = theta[m];
        }
    }
    a
}

/// `impl PiSystem<N, S> for Ty` of a hand-written strict-feedback law from its virtual controls
/// (0, φ1, …, φ_{n−1}): ζ = x − (0, φ1, …), S = ½|ζ|².
macro_rules! hand_pi_system {
    ($ty:ty, $n:literal, $s:ty, |$this:ident, $x:ident| virtual_controls: $v:expr, equilibrium: $eq:expr, zeta_matrix: $a:expr $(,)?) => {
        #[allow(unused_variables)]
        impl pi_runtime::PiSystem<$n, $s> for $ty {
            fn virtual_controls(&self, $x: &[$s; $n]) -> [$s; $n] {
                let $this = self;
                $v
            }
            fn zeta(&self, x: &[$s; $n]) -> [$s; $n] {
                let v = self.virtual_controls(x);
                core::array::from_fn(|i| x[i] - v[i])
            }
            fn storage(&self, x: &[$s; $n]) -> $s {
                0.5 * self.zeta(x).iter().map(|z| z * z).sum::<$s>()
            }
            fn equilibrium(&self) -> [$s; $n] {
                let $this = self;
                $eq
            }
            fn zeta_matrix(&self, $x: &[$s; $n]) -> [[$s; $n]; $n] {
                let $this = self;
                $a
            }
        }
    };
}
#[allow(unused_imports)]
pub(crate) use hand_pi_system;

/// Inside the `impl` of a test's wrapper `Ty(inner)`: the named methods, passed through to the inner
/// system (`pass_through!(N, S: dynamics, control, …)`). A wrapper that changes one method of a
/// system writes that one out and passes the others through.
#[allow(unused_macros)]
macro_rules! pass_through {
    ($n:literal, $s:ty: $($method:ident),* $(,)?) => {
        $($crate::common::pass_through!(@ $method $n $s);)*
    };
    (@ dynamics $n:literal $s:ty) => {
        fn dynamics(&self, x: &[$s; $n], u: $s) -> [$s; $n] {
            self.0.dynamics(x, u)
        }
    };
    (@ control $n:literal $s:ty) => {
        fn control(&self, x: &[$s; $n]) -> $s {
            self.0.control(x)
        }
    };
    (@ try_control $n:literal $s:ty) => {
        fn try_control(&self, x: &[$s; $n]) -> Result<$s, pi_runtime::ControlError> {
            self.0.try_control(x)
        }
    };
    (@ virtual_controls $n:literal $s:ty) => {
        fn virtual_controls(&self, x: &[$s; $n]) -> [$s; $n] {
            self.0.virtual_controls(x)
        }
    };
    (@ zeta $n:literal $s:ty) => {
        fn zeta(&self, x: &[$s; $n]) -> [$s; $n] {
            self.0.zeta(x)
        }
    };
    (@ storage $n:literal $s:ty) => {
        fn storage(&self, x: &[$s; $n]) -> $s {
            self.0.storage(x)
        }
    };
    (@ equilibrium $n:literal $s:ty) => {
        fn equilibrium(&self) -> [$s; $n] {
            self.0.equilibrium()
        }
    };
    (@ zeta_matrix $n:literal $s:ty) => {
        fn zeta_matrix(&self, x: &[$s; $n]) -> [[$s; $n]; $n] {
            self.0.zeta_matrix(x)
        }
    };
}
#[allow(unused_imports)]
pub(crate) use pass_through;

/// `impl Plant` and `impl Controller` for a test's wrapper `Ty(inner)`, both passed through: the
/// wrapper changes one of the inner system's design methods.
#[allow(unused_macros)]
macro_rules! pass_through_loop {
    ($ty:ty, $n:literal, $s:ty) => {
        impl pi_runtime::Plant<$n, $s> for $ty {
            $crate::common::pass_through!($n, $s: dynamics);
        }
        impl pi_runtime::Controller<$n, $s> for $ty {
            $crate::common::pass_through!($n, $s: control, try_control);
        }
    };
}
#[allow(unused_imports)]
pub(crate) use pass_through_loop;

/// E1: x1' = −x1³ + x2, x2' = x3, x3' = u.
#[derive(Clone, Copy, Debug)]
pub struct Exa2 {
    pub alpha: [f64; 3],
}

impl Exa2 {
    fn phis(&self, x: &[f64; 3]) -> (f64, f64, f64, f64, f64) {
        let (a1, a2) = (self.alpha[0] / 2.0, self.alpha[1] / 2.0);
        let (x1, x2) = (x[0], x[1]);
        let phi1 = x1.powi(3) - a1 * x1;
        let dphi1 = 3.0 * x1 * x1 - a1;
        let om1 = -x1.powi(3) + x2;
        let phi2 = -(a2 * (x2 - phi1) - dphi1 * om1);
        let dphi2_dx1 = a2 * dphi1 + 6.0 * x1 * om1 + dphi1 * (-3.0 * x1 * x1);
        let dphi2_dx2 = -a2 + dphi1;
        (phi1, phi2, dphi2_dx1, dphi2_dx2, om1)
    }
}

impl Plant<3> for Exa2 {
    fn dynamics(&self, x: &[f64; 3], u: f64) -> [f64; 3] {
        [-x[0].powi(3) + x[1], x[2], u]
    }
}

impl Controller<3> for Exa2 {
    fn control(&self, x: &[f64; 3]) -> f64 {
        let (_, phi2, d1, d2, om1) = self.phis(x);
        let b3 = self.alpha[2] / 2.0 * (x[2] - phi2) - (d1 * om1 + d2 * x[2]);
        -b3
    }
    fn try_control(&self, x: &[f64; 3]) -> Result<f64, ControlError> {
        finite_or(x)?;
        checked(self.control(x))
    }
}

/// E2 (magnetic levitation) by hand, in the scalar `$s`: every operation of the law in `$s`, the
/// way `#[pi_system(scalar = …)]` writes it.
macro_rules! maglev_by_hand {
    ($(#[$doc:meta])* $vis:vis $name:ident, $s:ty) => {
        $(#[$doc])*
        #[derive(Clone, Copy, Debug)]
        $vis struct $name {
            pub m_b: $s,
            pub g: $s,
            pub r_c: $s,
            pub c_c: $s,
            pub alpha: [$s; 3],
        }

        impl $name {
            pub fn paper() -> Self {
                $name { m_b: 3.0, g: 9.81, r_c: 10.0, c_c: 2.0, alpha: [2.0; 3] }
            }
            fn phis(&self, x: &[$s; 3]) -> ($s, $s) {
                let (a1, a2) = (self.alpha[0] / 2.0, self.alpha[1] / 2.0);
                let phi1 = -self.m_b * a1 * x[0];
                let b2 = a2 * (x[1] - phi1) + a1 * x[1];
                (phi1, 2.0 * self.c_c * self.m_b * self.g - 2.0 * self.c_c * b2)
            }
        }

        impl pi_runtime::Plant<3, $s> for $name {
            fn dynamics(&self, x: &[$s; 3], u: $s) -> [$s; 3] {
                [
                    x[1] / self.m_b,
                    x[2] / (2.0 * self.c_c) - self.m_b * self.g,
                    -2.0 * self.r_c / self.c_c * (1.0 - x[0]) * x[2] + 2.0 * x[2].sqrt() * u,
                ]
            }
        }

        impl pi_runtime::Controller<3, $s> for $name {
            fn control(&self, x: &[$s; 3]) -> $s {
                let (a1, a2, a3) = (self.alpha[0] / 2.0, self.alpha[1] / 2.0, self.alpha[2] / 2.0);
                let (_, phi2) = self.phis(x);
                let d1 = -2.0 * self.c_c * a2 * self.m_b * a1;
                let d2 = -2.0 * self.c_c * (a2 + a1);
                let om1 = x[1] / self.m_b;
                let om2 = x[2] / (2.0 * self.c_c) - self.m_b * self.g;
                let b3 = a3 * (x[2] - phi2) - (d1 * om1 + d2 * om2);
                let gamma3 = -2.0 * self.r_c / self.c_c * (1.0 - x[0]) * x[2];
                -(gamma3 + b3) / (2.0 * x[2].sqrt())
            }
            fn try_control(&self, x: &[$s; 3]) -> Result<$s, pi_runtime::ControlError> {
                use pi_runtime::ControlError;
                if let Some(index) = x.iter().position(|v| !v.is_finite()) {
                    return Err(ControlError::NonFiniteState { index });
                }
                let lambda = 2.0 * x[2].sqrt();
                if !(lambda.abs() as f64 >= pi_runtime::SINGULARITY_TOLERANCE) {
                    return Err(ControlError::SingularInputGain { value: lambda as f64 });
                }
                let u = self.control(x);
                if u.is_finite() {
                    Ok(u)
                } else {
                    Err(ControlError::NonFiniteOutput { value: u as f64 })
                }
            }
        }

        $crate::common::hand_pi_system!($name, 3, $s, |s, x|
            virtual_controls: {
                let (p1, p2) = s.phis(x);
                [0.0, p1, p2]
            },
            equilibrium: [0.0, 0.0, 2.0 * s.c_c * s.m_b * s.g],
            zeta_matrix: {
                let a = s.alpha.map(|a| -a / 2.0);
                [[a[0], 1.0 / s.m_b, 0.0], [0.0, a[1], 1.0 / (2.0 * s.c_c)], [0.0, 0.0, a[2]]]
            },
        );
    };
}
#[allow(unused_imports)]
pub(crate) use maglev_by_hand;

maglev_by_hand!(
    /// E2: magnetic levitation.
    pub MagLev, f64
);

/// E3: DC motor driving an arm. `printed_typo` reproduces the paper's misprinted b_2
/// (`(α1/2) x1` instead of `(α1/2) x2`) so tests can show the checks catch it.
#[derive(Clone, Copy, Debug)]
pub struct DcMotor {
    pub theta: [f64; 4],
    pub alpha: [f64; 3],
    pub printed_typo: bool,
}

impl DcMotor {
    pub fn paper(alpha: [f64; 3]) -> Self {
        DcMotor {
            theta: [35.5391, 0.2821, 2.3112, 3.11e3],
            alpha,
            printed_typo: false,
        }
    }
    /// (φ1, φ2, ∂φ2/∂x1, ∂φ2/∂x2)
    fn phis(&self, x: &[f64; 3]) -> (f64, f64, f64, f64) {
        let [ta, tb, _, _] = self.theta;
        let (a1, a2) = (self.alpha[0] / 2.0, self.alpha[1] / 2.0);
        let phi1 = -a1 * x[0];
        let last = if self.printed_typo { x[0] } else { x[1] };
        let b2 = a2 * (x[1] - phi1) + a1 * last;
        let phi2 = ta * x[0].sin() + tb * x[1] - b2;
        let d1 = ta * x[0].cos() - a2 * a1 - if self.printed_typo { a1 } else { 0.0 };
        let d2 = tb - a2 - if self.printed_typo { 0.0 } else { a1 };
        (phi1, phi2, d1, d2)
    }
}

impl Plant<3> for DcMotor {
    fn dynamics(&self, x: &[f64; 3], u: f64) -> [f64; 3] {
        let [ta, tb, tc, td] = self.theta;
        [x[1], x[2] - ta * x[0].sin() - tb * x[1], -tc * x[1] - td * x[2] + u]
    }
}

impl Controller<3> for DcMotor {
    fn control(&self, x: &[f64; 3]) -> f64 {
        let [ta, tb, tc, td] = self.theta;
        let (_, phi2, d1, d2) = self.phis(x);
        let b3 = self.alpha[2] / 2.0 * (x[2] - phi2) - (d1 * x[1] + d2 * (x[2] - ta * x[0].sin() - tb * x[1]));
        -(-tc * x[1] - td * x[2] + b3)
    }
    fn try_control(&self, x: &[f64; 3]) -> Result<f64, ControlError> {
        finite_or(x)?;
        checked(self.control(x))
    }
}

/// The `PiSystem` of E1 and E3, whose couplings are ϑ_1 = ϑ_2 = 1 and whose equilibrium is 0.
macro_rules! unit_coupling_pi_system {
    ($($ty:ty),*) => {$(
        hand_pi_system!($ty, 3, f64, |s, x|
            virtual_controls: {
                let (p1, p2, ..) = s.phis(x);
                [0.0, p1, p2]
            },
            equilibrium: [0.0; 3],
            zeta_matrix: bidiagonal(&s.alpha, &[1.0, 1.0]),
        );
    )*};
}
unit_coupling_pi_system!(Exa2, DcMotor);

/// The Moore–Greitzer compressor, two-state form in strict feedback: x1 = φ (mass flow),
/// x2 = ψ (pressure rise): φ' = −ψ − 1.5φ² − 0.5φ³, ψ' = u. So γ1 = −1.5x1² − 0.5x1³,
/// ϑ1 = −1, γ2 = 0, λ = 1, and with a_m = α_m/2 (docs/method.md §1):
/// φ1 = γ1 + a1 x1, b2 = a2 (x2 − φ1) − φ1'(x1)(γ1 − x2), u = −b2.
#[derive(Clone, Copy, Debug)]
pub struct MooreGreitzer {
    pub alpha: [f64; 2],
}

impl MooreGreitzer {
    fn gamma1(x1: f64) -> f64 {
        -1.5 * x1 * x1 - 0.5 * x1 * x1 * x1
    }
    fn phi1(&self, x1: f64) -> f64 {
        Self::gamma1(x1) + self.alpha[0] / 2.0 * x1
    }
}

impl Plant<2> for MooreGreitzer {
    fn dynamics(&self, x: &[f64; 2], u: f64) -> [f64; 2] {
        [-x[1] + Self::gamma1(x[0]), u]
    }
}

impl Controller<2> for MooreGreitzer {
    fn control(&self, x: &[f64; 2]) -> f64 {
        let (a1, a2) = (self.alpha[0] / 2.0, self.alpha[1] / 2.0);
        let dphi1 = -3.0 * x[0] - 1.5 * x[0] * x[0] + a1;
        let b2 = a2 * (x[1] - self.phi1(x[0])) - dphi1 * (Self::gamma1(x[0]) - x[1]);
        -b2
    }
    fn try_control(&self, x: &[f64; 2]) -> Result<f64, ControlError> {
        finite_or(x)?;
        checked(self.control(x))
    }
}

hand_pi_system!(MooreGreitzer, 2, f64, |s, x|
    virtual_controls: [0.0, s.phi1(x[0])],
    equilibrium: [0.0, 0.0],
    zeta_matrix: bidiagonal(&s.alpha, &[-1.0]),
);

/// `impl Certify<N, S> for Ty` calling the design's certificate: `certify_by!(Ty, N, S, Cert,
/// |system, controller, options| design::…(system, controller, options))`.
macro_rules! certify_by {
    ($ty:ty, $n:literal, $s:ty, $cert:ty, |$this:ident, $c:ident, $o:ident| $body:expr) => {
        impl pi_runtime::check::Certify<$n, $s> for $ty {
            type Certificate = $cert;
            fn certificate<C, I>(&self, $c: &C, $o: &pi_runtime::check::CertifyOptions<$n, I, $s>) -> $cert
            where
                C: pi_runtime::Controller<$n, $s> + ?Sized,
                I: pi_runtime::integrate::Integrator,
            {
                let $this = self;
                $body
            }
        }
    };
}
#[allow(unused_imports)]
pub(crate) use certify_by;

certify_by!(Exa2, 3, f64, pi_runtime::check::Certificate<3>, |s, c, o| pi_runtime::check::design::theorem1(s, c, o));
certify_by!(MagLev, 3, f64, pi_runtime::check::Certificate<3>, |s, c, o| pi_runtime::check::design::theorem1(s, c, o));
certify_by!(DcMotor, 3, f64, pi_runtime::check::Certificate<3>, |s, c, o| pi_runtime::check::design::theorem1(s, c, o));
certify_by!(MooreGreitzer, 2, f64, pi_runtime::check::Certificate<2>, |s, c, o| pi_runtime::check::design::theorem1(s, c, o));
