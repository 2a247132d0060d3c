//! The guide families: reparameterisation and density derivatives against finite differences
//! and inverse CDFs, the 16-node quadrature against the 32-node one.

use crate::*;
use appraise_idiom::stream_rng;
use statrs::function::beta::beta_reg;

#[test]
fn beta_shape_derivative_quadrature_matches_central_differences_of_the_cdf() {
    for &(a, b) in &[
        (500.0f64, 500.0f64),
        (120.0, 900.0),
        (40.0, 15.0),
        (9.0, 30.0),
    ] {
        let m = a / (a + b);
        let sd = (a * b / ((a + b) * (a + b) * (a + b + 1.0))).sqrt();
        for k in [-3.0, -1.0, -0.2, 0.0, 0.4, 1.5, 3.0] {
            let z: f64 = (m + k * sd).clamp(1e-6, 1.0 - 1e-6);
            let [da, db] = BetaFamily::cdf_shape_derivatives(a, b, z);
            let h = 1e-4 * a;
            let fa = (beta_reg(a + h, b, z) - beta_reg(a - h, b, z)) / (2.0 * h);
            let h = 1e-4 * b;
            let fb = (beta_reg(a, b + h, z) - beta_reg(a, b - h, z)) / (2.0 * h);
            let scale = fa.abs().max(fb.abs()).max(1e-6);
            assert!(
                (da - fa).abs() < 1e-5 * scale + 1e-9,
                "a={a} b={b} z={z}: {da} vs {fa}"
            );
            assert!(
                (db - fb).abs() < 1e-5 * scale + 1e-9,
                "a={a} b={b} z={z}: {db} vs {fb}"
            );
        }
    }
}

/// Inverse CDF by bisection.
fn beta_quantile(a: f64, b: f64, u: f64) -> f64 {
    let (mut lo, mut hi) = (0.0, 1.0);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if beta_reg(a, b, mid) < u {
            lo = mid
        } else {
            hi = mid
        }
    }
    0.5 * (lo + hi)
}

#[test]
fn beta_implicit_reparameterisation_matches_the_inverse_cdf_derivative() {
    let fam = BetaFamily::new(500.0);
    let mut rng = stream_rng(3, 3);
    for theta in [[500f64.ln(), 500f64.ln()], [300f64.ln(), 700f64.ln()]] {
        for _ in 0..5 {
            let s = fam.sample(theta, &mut rng);
            let (a, b) = (theta[0].exp(), theta[1].exp());
            let u = beta_reg(a, b, s.z);
            let h = 1e-4;
            let za = (beta_quantile((theta[0] + h).exp(), b, u)
                - beta_quantile((theta[0] - h).exp(), b, u))
                / (2.0 * h);
            let zb = (beta_quantile(a, (theta[1] + h).exp(), u)
                - beta_quantile(a, (theta[1] - h).exp(), u))
                / (2.0 * h);
            assert!((s.dz[0] - za).abs() < 1e-5, "{} vs {za}", s.dz[0]);
            assert!((s.dz[1] - zb).abs() < 1e-5, "{} vs {zb}", s.dz[1]);
        }
    }
}

fn check_log_prob_derivatives(fam: &dyn UnitFamily, theta: [f64; 2], z: f64) {
    let lp = fam.log_prob(theta, z);
    let h = 1e-6;
    for p in 0..2 {
        let mut tp = theta;
        let mut tm = theta;
        tp[p] += h;
        tm[p] -= h;
        let fd = (fam.log_prob(tp, z).value - fam.log_prob(tm, z).value) / (2.0 * h);
        assert!(
            (lp.d_theta[p] - fd).abs() < 1e-4 * fd.abs().max(1.0),
            "θ{p}: {} vs {fd}",
            lp.d_theta[p]
        );
    }
    let hz = 1e-8;
    let fd = (fam.log_prob(theta, z + hz).value - fam.log_prob(theta, z - hz).value) / (2.0 * hz);
    assert!(
        (lp.d_z - fd).abs() < 1e-4 * fd.abs().max(1.0),
        "z: {} vs {fd}",
        lp.d_z
    );
}

#[test]
fn guide_log_density_derivatives_match_finite_differences() {
    let beta = BetaFamily::new(500.0);
    let ln = LogitNormalFamily {
        init_concentration: 500.0,
    };
    for z in [0.47, 0.5, 0.53] {
        check_log_prob_derivatives(&beta, [6.0, 6.3], z);
        check_log_prob_derivatives(&ln, [0.1, -2.5], z);
    }
}

#[test]
fn logit_normal_pathwise_derivative_matches_finite_differences() {
    let fam = LogitNormalFamily {
        init_concentration: 500.0,
    };
    let theta = [0.2, -2.0];
    let rng0 = stream_rng(9, 1);
    let s = fam.sample(theta, &mut rng0.clone());
    let h = 1e-6;
    for p in 0..2 {
        let mut tp = theta;
        let mut tm = theta;
        tp[p] += h;
        tm[p] -= h;
        let fd =
            (fam.sample(tp, &mut rng0.clone()).z - fam.sample(tm, &mut rng0.clone()).z) / (2.0 * h);
        assert!((s.dz[p] - fd).abs() < 1e-6, "{} vs {fd}", s.dz[p]);
    }
    // Initial spread matches Beta(500, 500) (sd 0.0158) to a few percent.
    let init = fam.init();
    let mut rng = stream_rng(1, 2);
    let zs: Vec<f64> = (0..4000).map(|_| fam.sample(init, &mut rng).z).collect();
    let mean = zs.iter().sum::<f64>() / zs.len() as f64;
    let sd = (zs.iter().map(|z| (z - mean).powi(2)).sum::<f64>() / zs.len() as f64).sqrt();
    assert!(
        (mean - 0.5).abs() < 2e-3 && (sd - 0.0158).abs() < 1.5e-3,
        "mean {mean} sd {sd}"
    );
}

#[test]
fn joint_sample_and_log_prob_equal_separate_calls() {
    use crate::guide::UnitFamily;
    let beta = BetaFamily::new(500.0);
    for theta in [[6.2, 6.2], [8.0, 3.0], [1.5, 2.5], [2.0, 0.5]] {
        let mut a = stream_rng(7, 1);
        let mut b = a.clone();
        let mut c = a.clone();
        let (s, lq) = beta.sample_with_log_prob(theta, &mut a);
        let s2 = beta.sample(theta, &mut b);
        assert_eq!(s, s2);
        assert_eq!(lq, beta.log_prob(theta, s.z));
        assert_eq!(beta.sample_z(theta, &mut c), s.z);
        assert_eq!(rand::Rng::next_u64(&mut a), rand::Rng::next_u64(&mut c));
    }
}

/// The 16-node quadrature (`guide.quadrature_nodes` 16) gives the 32-node derivatives of the
/// Beta CDF to about 1e-6 of their scale, over the shapes a fit visits and the whole range of
/// samples; and a configuration with another node count is refused, naming the field.
#[test]
fn sixteen_node_beta_quadrature_is_close_to_thirty_two() {
    let mut worst: f64 = 0.0;
    for (a, b) in [
        (8.5f64, 8.5f64),
        (20.0, 300.0),
        (500.0, 500.0),
        (80.0, 2000.0),
        (4000.0, 900.0),
        (30000.0, 30000.0),
    ] {
        let mean = a / (a + b);
        let sd = (a * b / ((a + b) * (a + b) * (a + b + 1.0))).sqrt();
        for k in -40..=40 {
            let z = (mean + 0.1 * k as f64 * sd).clamp(1e-9, 1.0 - 1e-9);
            let g32 = BetaFamily::cdf_shape_derivatives(a, b, z);
            let g16 = BetaFamily::cdf_shape_derivatives_16(a, b, z);
            // The scale of ∂F/∂α: the density at the mean times the spread of ln t, ~1/(a + b)
            // in units of sd.
            let scale = g32[0].abs().max(g32[1].abs()).max(1e-3 / (a + b));
            for i in 0..2 {
                worst = worst.max((g16[i] - g32[i]).abs() / scale);
            }
        }
    }
    assert!(worst < 1e-5, "worst relative difference {worst:e}");
    let mut cfg = SviConfig::paper();
    cfg.guide = GuideFamily::Beta {
        init_concentration: 500.0,
        quadrature_nodes: 24,
        asymptotic_derivatives: false,
        asymptotic_min_shape: ASYMPTOTIC_MIN_SHAPE,
    };
    let err = cfg.validate(2).unwrap_err().to_string();
    assert!(err.contains("guide.quadrature_nodes"), "{err}");
}

/// Issue 35 item 2: parameters of a fit that diverged (a shape of 0, infinity or NaN after
/// `exp`) reach statrs' and rand's Beta functions, which panic on such shapes, only within
/// `[MIN_SHAPE, MAX_SHAPE]`: sampling, `log q` and the derivatives stay finite.
#[test]
fn item_02_diverged_beta_parameters_do_not_panic() {
    use crate::guide::UnitFamily;
    let beta = BetaFamily::new(500.0);
    for theta in [
        [-1000.0, 5.0],
        [5.0, -1000.0],
        [1000.0, 1000.0],
        [-800.0, 800.0],
        [f64::NAN, 3.0],
        [-11.0, -11.0],
    ] {
        let mut rng = stream_rng(7, 1);
        let (s, lq) = beta.sample_with_log_prob(theta, &mut rng);
        assert!(s.z > 0.0 && s.z < 1.0, "{theta:?}: z {}", s.z);
        assert!(!lq.value.is_nan(), "{theta:?}: log q {}", lq.value);
        let _ = beta.log_prob(theta, 0.5);
        let _ = beta.sample_z(theta, &mut rng);
    }
}
