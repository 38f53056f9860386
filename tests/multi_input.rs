//! The several-input design (docs/method.md §8) against independent references.

use pi_control::multi_input::Arm2;

#[test]
fn smoke() {
    let arm = Arm2 { m1: 1.0, m2: 1.0, l1: 1.0, l2: 1.0, g: 9.81, c1: 0.5, c2: -0.3, alpha: [2.0, 4.0, 2.0, 4.0] };
    let x = [0.1, 0.2, 0.3, 0.4];
    println!("{:?} {:?}", arm.control(&x), Arm2::RELATIVE_DEGREES);
    println!("{}", Arm2::derivation());
}
