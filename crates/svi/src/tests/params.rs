//! The guide's parameter layout.

use crate::params::GuideParams;
use crate::*;

/// Unit `τ · DA + d` of component `k` is at `2 (k · T · DA + τ · DA + d)` of the flat `φ`, the
/// `K` logits follow; the initial guide is the family's `init` with the components spread
/// symmetrically about it, and equal weights.
#[test]
fn guide_params_layout_and_initial_guide() {
    let (k_len, horizon, da) = (3, 2, 2);
    let cfg = SviConfig {
        mixture_components: k_len,
        horizon,
        ..SviConfig::paper()
    };
    let family = cfg.guide.family();
    let init = family.init();
    let phi = GuideParams::initial(&cfg, family.as_ref(), da);
    let flat = phi.as_slice();
    assert_eq!(flat.len(), 2 * k_len * horizon * da + k_len);
    assert_eq!(phi.logits(), &[0.0; 3]);
    assert_eq!(phi.mixture_weights(), vec![1.0 / 3.0; 3]);
    for k in 0..k_len {
        for h in 0..horizon {
            for d in 0..da {
                let j = h * da + d;
                let i = 2 * (k * horizon * da + h * da + d);
                assert_eq!(phi.unit(k, j), [flat[i], flat[i + 1]]);
                // The spread: opposite for the first and the last component, none in the middle.
                let off = phi.unit(k, j)[0] - init[0];
                assert!((off + (phi.unit(k, j)[1] - init[1])).abs() < 1e-12);
                let mirror = phi.unit(k_len - 1 - k, j)[0] - init[0];
                assert!((off + mirror).abs() < 1e-12, "{k} {j}: {off} {mirror}");
                assert!(
                    off.abs() < 0.025 && (k == 1) == (off == 0.0),
                    "{k} {j}: {off}"
                );
            }
        }
    }
    // One component: exactly the family's init.
    let one = GuideParams::initial(&SviConfig::paper(), family.as_ref(), da);
    assert!((0..4).all(|j| one.unit(0, j) == init));
    // A previous guide of another layout gives no warm start.
    let warm = WarmStart {
        epochs: 3,
        reset_concentration: false,
    };
    assert!(one.shifted(&[0.0; 8], warm, &cfg).is_none());
    assert!(one.shifted(&[0.0; 9], warm, &cfg).is_some());
}
