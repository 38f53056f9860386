//! Sampled-data closed loop: the controller is evaluated every `T` (1 kHz) and its output held
//! (zero-order hold) while the plant is integrated with `substeps` classical RK4 steps.
//! Nothing here allocates; the loop runs in `no_std`.

use pi_runtime::integrate::{Integrator, Rk4};

/// What one closed-loop run did.
pub struct Outcome<T> {
    pub x_final: [T; 3],
    /// ‖x(0) − x*‖∞.
    pub err_initial: T,
    /// ‖x(t_end) − x*‖∞.
    pub err_final: T,
    pub max_abs_u: T,
    /// Every state and input stayed finite.
    pub finite: bool,
}

macro_rules! closed_loop {
    ($name:ident, $t:ty) => {
        /// Runs `periods` control periods of length `t_s`, each split into `substeps` RK4 steps.
        pub fn $name(
            dynamics: impl Fn(&[$t; 3], $t) -> [$t; 3],
            control: impl Fn(&[$t; 3]) -> $t,
            x0: [$t; 3],
            x_star: [$t; 3],
            t_s: $t,
            substeps: u32,
            periods: u32,
        ) -> Outcome<$t> {
            let h = t_s / substeps as $t;
            let mut x = x0;
            let (mut max_u, mut finite) = (0.0 as $t, true);
            for _ in 0..periods {
                let u = control(&x); // sample, then hold for one period
                if !u.is_finite() || x.iter().any(|v| !v.is_finite()) {
                    finite = false;
                    break;
                }
                max_u = max_u.max(u.abs());
                for _ in 0..substeps {
                    x = Rk4.step(|x| dynamics(x, u), &x, h);
                }
            }
            finite &= x.iter().all(|v| v.is_finite());
            let err = |x: &[$t; 3]| (0..3).map(|i| (x[i] - x_star[i]).abs()).fold(0.0 as $t, <$t>::max);
            Outcome { x_final: x, err_initial: err(&x0), err_final: err(&x), max_abs_u: max_u, finite }
        }
    };
}
closed_loop!(closed_loop_f64, f64);
closed_loop!(closed_loop_f32, f32);
