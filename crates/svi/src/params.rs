//! The guide's parameters `φ` and their one layout.

use crate::config::{SviConfig, WarmStart};
use crate::guide::UnitFamily;

/// The unconstrained parameters `φ` of the guide `q_φ(Z_Mb)` (Eq. 3), and the one place that
/// knows their layout: for each of the `K` mixture components `k`, horizon steps `τ` and
/// motor-action dimensions `d` (component-major, then step, then dimension) the two parameters
/// `θ` of one [`UnitFamily`] distribution of `z_a^τ[d]`, followed by the `K` mixture logits.
///
/// The gradient of the loss has the same layout, so it is a `GuideParams` too.
/// [`Evaluation::guide`](crate::Evaluation::guide) is [`into_vec`](Self::into_vec).
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct GuideParams {
    components: usize,
    horizon: usize,
    action_dim: usize,
    phi: Vec<f64>,
}

impl GuideParams {
    /// All zeros: the layout for `components` (`K`), `horizon` (`T_delta`) and `action_dim`.
    pub(crate) fn zeros(components: usize, horizon: usize, action_dim: usize) -> Self {
        let len = 2 * components * horizon * action_dim + components;
        Self {
            components,
            horizon,
            action_dim,
            phi: vec![0.0; len],
        }
    }

    /// The same layout, all zeros (a gradient's buffer).
    pub(crate) fn zeros_like(&self) -> Self {
        Self::zeros(self.components, self.horizon, self.action_dim)
    }

    /// The initial guide of `config`: every unit at the family's `init`, the mixture logits 0
    /// (equal weights) and, with more than one component, the components' initial means spread a
    /// little to break their symmetry: `θ` of unit `j` of component `k` moved by
    /// `±0.05 ((k + ½)/K − ½)` (`+` on the first parameter of odd `j`, `−` on the second).
    pub(crate) fn initial(config: &SviConfig, family: &dyn UnitFamily, action_dim: usize) -> Self {
        let mut params = Self::zeros(config.mixture_components, config.horizon, action_dim);
        let k_len = params.components;
        for k in 0..k_len {
            for j in 0..params.units_per_component() {
                let [mut a, mut b] = family.init();
                if k_len > 1 {
                    let off = 0.05
                        * ((k as f64 + 0.5) / k_len as f64 - 0.5)
                        * ((j % 2) as f64 * 2.0 - 1.0);
                    a += off;
                    b -= off;
                }
                params.set_unit(k, j, [a, b]);
            }
        }
        params
    }

    /// A warm start ([`WarmStart`]) from `previous`, the previous decision's fitted guide, when
    /// it has this layout (else `None`): shifted by the executed step (step `τ` starts from the
    /// previous step `τ + 1`, the last one from the previous last), each unit recentred to the
    /// initial concentration under [`WarmStart::reset_concentration`], the mixture logits kept.
    pub(crate) fn shifted(
        &self,
        previous: &[f64],
        warm: WarmStart,
        config: &SviConfig,
    ) -> Option<Self> {
        if previous.len() != self.phi.len() {
            return None;
        }
        let previous = Self {
            phi: previous.to_vec(),
            ..*self
        };
        let mut params = self.zeros_like();
        let (h_len, da) = (self.horizon, self.action_dim);
        for k in 0..self.components {
            for h in 0..h_len {
                let from = (h + 1).min(h_len - 1);
                for d in 0..da {
                    let unit = previous.unit(k, from * da + d);
                    let unit = if warm.reset_concentration {
                        config.guide.recentred(unit)
                    } else {
                        unit
                    };
                    params.set_unit(k, h * da + d, unit);
                }
            }
        }
        params.logits_mut().copy_from_slice(previous.logits());
        Some(params)
    }

    /// `K`, the mixture components.
    pub(crate) fn components(&self) -> usize {
        self.components
    }

    /// `T_delta`, the horizon steps.
    pub(crate) fn horizon(&self) -> usize {
        self.horizon
    }

    /// Unit distributions per component: `T_delta × action dimension`, indexed step-major
    /// (`j = τ · DA + d`, the order of the dual numbers' variables).
    pub(crate) fn units_per_component(&self) -> usize {
        self.horizon * self.action_dim
    }

    /// Where unit `j` (step-major) of component `k` starts: `2 (k · T_delta · DA + j)`.
    fn unit_index(&self, k: usize, j: usize) -> usize {
        2 * (k * self.units_per_component() + j)
    }

    /// `θ` of unit `j` (step-major, `j = τ · DA + d`) of component `k`.
    pub(crate) fn unit(&self, k: usize, j: usize) -> [f64; 2] {
        let i = self.unit_index(k, j);
        [self.phi[i], self.phi[i + 1]]
    }

    /// Set `θ` of unit `j` of component `k`.
    pub(crate) fn set_unit(&mut self, k: usize, j: usize, theta: [f64; 2]) {
        let i = self.unit_index(k, j);
        self.phi[i] = theta[0];
        self.phi[i + 1] = theta[1];
    }

    /// The `K` mixture logits.
    pub(crate) fn logits(&self) -> &[f64] {
        &self.phi[self.unit_index(self.components, 0)..]
    }

    /// The `K` mixture logits, mutable.
    pub(crate) fn logits_mut(&mut self) -> &mut [f64] {
        let at = self.unit_index(self.components, 0);
        &mut self.phi[at..]
    }

    /// The mixture weights `softmax(logits)` into `out` (cleared first, its allocation reused).
    pub(crate) fn mixture_weights_into(&self, out: &mut Vec<f64>) {
        let logits = self.logits();
        let m = logits.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        out.clear();
        out.extend(logits.iter().map(|l| (l - m).exp()));
        let s: f64 = out.iter().sum();
        out.iter_mut().for_each(|x| *x /= s);
    }

    /// The mixture weights `softmax(logits)`.
    pub(crate) fn mixture_weights(&self) -> Vec<f64> {
        let mut out = Vec::with_capacity(self.components);
        self.mixture_weights_into(&mut out);
        out
    }

    /// Every parameter, in the layout's order (an optimiser's view).
    pub(crate) fn as_slice(&self) -> &[f64] {
        &self.phi
    }

    /// Every parameter, mutable.
    pub(crate) fn as_mut_slice(&mut self) -> &mut [f64] {
        &mut self.phi
    }

    /// The flat parameters ([`Evaluation::guide`](crate::Evaluation::guide)).
    pub(crate) fn into_vec(self) -> Vec<f64> {
        self.phi
    }
}
