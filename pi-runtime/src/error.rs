//! Run-time errors of generated controllers.

use core::fmt;

/// Why `try_control` could not produce a usable input.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ControlError {
    /// State component `index` (0-based) is NaN or infinite.
    NonFiniteState {
        /// 0-based index into the state array.
        index: usize,
    },
    /// |λ(x)|, the coefficient of u in the last equation, is below
    /// [`SINGULARITY_TOLERANCE`](crate::SINGULARITY_TOLERANCE) (or not finite).
    SingularInputGain {
        /// λ(x) at the state given.
        value: f64,
    },
    /// |ϑ_m(x)|, the coefficient of x_{m+1} in equation m, is below the tolerance
    /// (or not finite), so the virtual control φ_m is undefined.
    SingularCoupling {
        /// m, 1-based as in the paper (the equation number).
        equation: usize,
        /// ϑ_m(x) at the state given.
        value: f64,
    },
    /// The law evaluated to NaN or an infinity (e.g. a logarithm of a negative number).
    NonFiniteOutput {
        /// The value computed.
        value: f64,
    },
    /// The manifold law's divisor is below the tolerance: L_gΦ(x) of the manifold form, L_gΨ_R(x)
    /// of a chain of relative degree R (the same for R = 1); the input does not act on the last
    /// manifold here.
    SingularManifoldGain {
        /// L_gΦ(x), or L_gΨ_R(x), at the state given.
        value: f64,
    },
    /// |det D(x)|, the determinant of a several-input law's decoupling matrix, is below the
    /// tolerance (or not finite): the inputs cannot assign every output here.
    SingularDecoupling {
        /// det D(x) at the state given.
        determinant: f64,
    },
    /// A gain α_m (or the manifold's rate) is zero, negative or not finite: the design needs
    /// every gain > 0 (with α_m ≤ 0 the assigned eigenvalue −α_m/2 is not in the left half
    /// plane, so the law would not stabilise).
    NonPositiveGain {
        /// 0-based index into the gains (or rates) array: `alpha[index]`, the paper's α_{index+1};
        /// 0 for a scalar rate.
        index: usize,
        /// The gain's value.
        value: f64,
    },
    /// An adaptation gain γ_k of the adaptive design is zero, negative or not finite: Γ =
    /// diag(γ) must be positive definite for V = ½Σz² + ½θ̃ᵀΓ⁻¹θ̃ to be a storage.
    NonPositiveAdaptationGain {
        /// 0-based index into the adaptation array.
        index: usize,
        /// The gain's value.
        value: f64,
    },
    /// Component `index` (0-based) of the adaptive law's estimate θ̂ is NaN or infinite.
    NonFiniteEstimate {
        /// 0-based index into the estimate.
        index: usize,
    },
}

impl fmt::Display for ControlError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        // A NaN gain is not "nearly zero": the expression is undefined there (e.g. √ of a
        // negative number), which is worth saying differently.
        let size = |v: f64| if v.is_nan() { "undefined (NaN)" } else { "(nearly) zero" };
        match *self {
            ControlError::NonFiniteState { index } => {
                write!(f, "state component x[{index}] is not finite")
            }
            ControlError::SingularInputGain { value } => write!(
                f,
                "the input gain λ(x) = {value:e} is {}: u cannot act on the plant here",
                size(value)
            ),
            ControlError::SingularCoupling { equation, value } => write!(
                f,
                "the coupling ϑ_{equation}(x) = {value:e} is {}: virtual control φ_{equation} is undefined here",
                size(value)
            ),
            ControlError::NonFiniteOutput { value } => {
                write!(f, "the control law evaluated to {value}")
            }
            ControlError::NonPositiveGain { index, value } => write!(
                f,
                "gain alpha[{index}] = {value} (α_{}) is not > 0: every gain must be positive",
                index + 1
            ),
            ControlError::SingularDecoupling { determinant } => write!(
                f,
                "the decoupling matrix is singular here: det D(x) = {determinant:e} is {}, so the inputs cannot assign every output",
                size(determinant)
            ),
            ControlError::SingularManifoldGain { value } => write!(
                f,
                "the manifold law's divisor L_gΨ_R(x) = {value:e} (L_gΦ(x) in the manifold form, R = 1) is {}: the input does not act on the last manifold here",
                size(value)
            ),
            ControlError::NonPositiveAdaptationGain { index, value } => write!(
                f,
                "adaptation gain γ_{} = {value} is not > 0: every adaptation gain must be positive",
                index + 1
            ),
            ControlError::NonFiniteEstimate { index } => {
                write!(f, "estimate component θ̂[{index}] is not finite")
            }
        }
    }
}

#[cfg(all(test, feature = "std"))]
mod tests {
    use super::ControlError;
    use std::string::ToString;

    #[test]
    fn messages_tell_zero_from_undefined() {
        let zero = ControlError::SingularInputGain { value: 0.0 }.to_string();
        let nan = ControlError::SingularInputGain { value: f64::NAN }.to_string();
        assert!(zero.contains("(nearly) zero"), "{zero}");
        assert!(nan.contains("undefined (NaN)"), "{nan}");
    }

    #[test]
    fn a_singular_manifold_gain_names_both_manifold_designs() {
        let m = ControlError::SingularManifoldGain { value: 0.0 }.to_string();
        assert!(m.contains("L_gΨ_R(x) = 0e0") && m.contains("L_gΦ(x) in the manifold form"), "{m}");
    }

    #[test]
    fn a_non_positive_gain_names_the_gain_and_the_rule() {
        let m = ControlError::NonPositiveGain { index: 0, value: -2.0 }.to_string();
        assert!(m.contains("alpha[0] = -2") && m.contains("α_1") && m.contains("> 0"), "{m}");
    }
}

impl core::error::Error for ControlError {}
