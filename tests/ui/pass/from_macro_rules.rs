use pi_runtime::pi_system;

// Declarations produced by macro_rules! (fragments arrive in invisible groups).
macro_rules! integrator_chain {
    ($name:ident, $n:literal, [$($x:ident),*], $rhs:expr) => {
        #[pi_system(state = [$($x),*], input = u, gains = alpha, dynamics = $rhs)]
        pub struct $name {
            pub alpha: [f64; $n],
        }
    };
}

integrator_chain!(Double, 2, [x1, x2], [x2, u]);
integrator_chain!(Triple, 3, [x1, x2, x3], [x2, x3, u]);

fn main() {
    assert_eq!(Double { alpha: [2.0; 2] }.control(&[0.0, 0.0]), 0.0);
    assert_eq!(Triple { alpha: [2.0; 3] }.control(&[0.0, 0.0, 0.0]), 0.0);
}
