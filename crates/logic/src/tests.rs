use super::*;
use proptest::prelude::*;

fn prob() -> impl Strategy<Value = f64> {
    prop_oneof![Just(0.0), Just(1.0), 0.0..=1.0f64]
}

proptest! {
    #[test]
    fn binary_ops_stay_in_unit_interval(p in prob(), q in prob()) {
        for r in [and(p, q), or(p, q), not(p)] {
            prop_assert!((0.0..=1.0).contains(&r), "{r}");
        }
    }

    #[test]
    fn identities_with_zero_and_one(p in prob()) {
        prop_assert!((and(p, 1.0) - p).abs() < 1e-15);
        prop_assert!(and(p, 0.0).abs() < 1e-15);
        prop_assert!((or(p, 0.0) - p).abs() < 1e-15);
        prop_assert!((or(p, 1.0) - 1.0).abs() < 1e-15);
        prop_assert!((not(not(p)) - p).abs() < 1e-15);
    }

    #[test]
    fn commutative_and_monotone(p in prob(), q in prob(), d in 0.0..0.5f64) {
        prop_assert!((and(p, q) - and(q, p)).abs() < 1e-15);
        prop_assert!((or(p, q) - or(q, p)).abs() < 1e-15);
        let p2 = (p + d).min(1.0);
        prop_assert!(and(p2, q) >= and(p, q) - 1e-15);
        prop_assert!(or(p2, q) >= or(p, q) - 1e-15);
        // AND never exceeds either operand, OR never falls below either.
        prop_assert!(and(p, q) <= p.min(q) + 1e-15);
        prop_assert!(or(p, q) >= p.max(q) - 1e-15);
    }

    #[test]
    fn n_ary_forms_equal_folded_binary_forms(ps in proptest::collection::vec(prob(), 0..12)) {
        let folded_and = ps.iter().fold(1.0, |a, &p| and(a, p));
        let folded_or = ps.iter().fold(0.0, |a, &p| or(a, p));
        prop_assert!((and_all(ps.iter().copied()) - folded_and).abs() < 1e-12);
        prop_assert!((or_all(ps.iter().copied()) - folded_or).abs() < 1e-12);
        // De Morgan: the n-ary OR is 1 - prod(1 - p).
        let demorgan = 1.0 - ps.iter().fold(1.0, |a, &p| a * (1.0 - p));
        prop_assert!((or_all(ps.iter().copied()) - demorgan).abs() < 1e-12);
        prop_assert!((0.0..=1.0).contains(&and_all(ps.iter().copied())));
        prop_assert!((0.0..=1.0).contains(&or_all(ps.iter().copied())));
    }

    #[test]
    fn dual_numbers_give_the_same_values_and_exact_gradients(p in prob(), q in prob()) {
        let gp = Grad::<2>::variable(p, 0);
        let gq = Grad::<2>::variable(q, 1);
        let a = and(gp, gq);
        let o = or(gp, gq);
        prop_assert!((a.value() - and(p, q)).abs() < 1e-15);
        prop_assert!((o.value() - or(p, q)).abs() < 1e-15);
        let ga = a.gradient();
        let go = o.gradient();
        prop_assert!((ga[0] - q).abs() < 1e-12 && (ga[1] - p).abs() < 1e-12);
        prop_assert!((go[0] - (1.0 - q)).abs() < 1e-12 && (go[1] - (1.0 - p)).abs() < 1e-12);
    }

    #[test]
    fn sigmoid_is_stable_and_differentiated(x in -5000.0..5000.0f64) {
        let g = sigmoid(Grad::<1>::variable(x, 0));
        let s = g.value();
        prop_assert!((0.0..=1.0).contains(&s));
        prop_assert!(g.gradient()[0].is_finite());
        prop_assert!((g.gradient()[0] - s * (1.0 - s)).abs() < 1e-12);
    }
}

/// From 40 on `sigmoid` returns 1 with derivative 0 without the `exp`: the full formula gives
/// the same bits there (`1 + e^{−x}` is exactly 1 from 37.5 on), for plain values and duals.
#[test]
fn sigmoid_beyond_forty_is_the_full_formula_to_the_bit() {
    let full = |x: f64| 1.0 / (1.0 + (-x).exp());
    let mut x = 37.5;
    while x < 1e6 {
        assert_eq!(full(x).to_bits(), 1.0f64.to_bits(), "{x}");
        let s = full(x);
        assert_eq!((s * (1.0 - s)).to_bits(), 0.0f64.to_bits(), "{x}");
        assert_eq!(sigmoid(x).to_bits(), s.to_bits(), "{x}");
        let g = sigmoid(Grad::<2>::variable(x, 0) * Grad::<2>::from(3.0));
        assert_eq!(g.value().to_bits(), s.to_bits(), "{x}");
        assert_eq!(g.gradient(), [0.0, 0.0], "{x}");
        x = x * 1.001 + 1e-3;
    }
    // Below the shortcut the derivative is still carried.
    assert!(sigmoid(Grad::<1>::variable(20.0, 0)).gradient()[0] > 0.0);
}

/// Plain values skip the terms of `log_sum_exp` that underflow, and add 1 for the largest term
/// and its ties: the same bits as the full sum, for gaps around the underflow (−745.13) and the
/// shortcut (−746), with and without ties.
#[test]
fn log_sum_exp_skips_underflowing_terms_to_the_bit() {
    assert_eq!(0.0f64.exp(), 1.0);
    assert_eq!((-0.0f64).exp(), 1.0);
    let full = |xs: &[f64]| {
        let m = xs.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        m + xs.iter().fold(0.0, |acc, &x| acc + (x - m).exp()).ln()
    };
    assert_eq!((-746.0f64).exp(), 0.0);
    let mut gap = 700.0;
    while gap < 2000.0 {
        for xs in [
            vec![-3.0, -3.0 - gap],
            vec![-3.0 - gap, 1.5, -2.0],
            vec![-gap, -0.5 * gap, 0.0, -gap - 1.0],
            // Ties at the largest term, which add `e^0 = 1` each.
            vec![-0.01 * gap, -0.01 * gap, -0.01 * gap],
            vec![2.5, -0.001 * gap, 2.5, -gap],
        ] {
            assert_eq!(log_sum_exp(&xs).to_bits(), full(&xs).to_bits(), "{xs:?}");
            let zero_width: Vec<Grad<0>> = xs.iter().map(|&x| Grad::<0>::from(x)).collect();
            assert_eq!(
                log_sum_exp(&zero_width).value().to_bits(),
                full(&xs).to_bits()
            );
        }
        gap += 0.37;
    }
}

#[test]
fn empty_forms_are_the_identities() {
    assert_eq!(and_all(std::iter::empty::<f64>()), 1.0);
    assert_eq!(or_all(std::iter::empty::<f64>()), 0.0);
}

#[test]
fn log_sum_exp_matches_direct_sum_and_its_gradient_is_softmax() {
    let xs = [
        Grad::<3>::variable(-1.0, 0),
        Grad::<3>::variable(0.5, 1),
        Grad::<3>::variable(2.0, 2),
    ];
    let l = log_sum_exp(&xs);
    let direct: f64 = [-1.0f64, 0.5, 2.0]
        .iter()
        .map(|x| x.exp())
        .sum::<f64>()
        .ln();
    assert!((l.value() - direct).abs() < 1e-12);
    let g = l.gradient();
    for (i, x) in [-1.0f64, 0.5, 2.0].iter().enumerate() {
        assert!((g[i] - (x - direct).exp()).abs() < 1e-12);
    }
    assert_eq!(log_sum_exp::<f64>(&[]), f64::NEG_INFINITY);
}

#[test]
fn safe_sqrt_and_safe_norm_have_finite_gradients_at_zero() {
    // Away from 0: the square root and its derivative, the norm and its gradient.
    let x = Grad::<1>::variable(4.0, 0);
    let r = safe_sqrt(x);
    assert!((r.value() - 2.0).abs() < 1e-15);
    assert!((r.gradient()[0] - 0.25).abs() < 1e-15);
    let v = [Grad::<2>::variable(3.0, 0), Grad::<2>::variable(-4.0, 1)];
    let n = safe_norm(&v);
    assert!((n.value() - 5.0).abs() < 1e-15);
    assert!((n.gradient()[0] - 0.6).abs() < 1e-15);
    assert!((n.gradient()[1] + 0.8).abs() < 1e-15);
    // At 0: value 0, gradient 0 (the plain square root gives an infinite derivative, NaN after
    // the chain rule through x²).
    let z = [Grad::<2>::variable(0.0, 0), Grad::<2>::variable(0.0, 1)];
    let n = safe_norm(&z);
    assert_eq!(n.value(), 0.0);
    assert!(n.gradient().iter().all(|g| g.is_finite()));
    assert_eq!(n.gradient()[0], 0.0);
    let plain = nalgebra::ComplexField::sqrt(z[0] * z[0] + z[1] * z[1]);
    assert!(plain.gradient().iter().any(|g| !g.is_finite()));
    let r = safe_sqrt(Grad::<1>::variable(0.0, 0));
    assert_eq!((r.value(), r.gradient()[0]), (0.0, 0.0));
    // A negative argument from rounding: 0, not NaN.
    assert_eq!(safe_sqrt(-1e-18_f64), 0.0);
    // Plain f64 agrees with sqrt.
    assert_eq!(safe_norm(&[3.0_f64, 4.0]), 5.0);
}
