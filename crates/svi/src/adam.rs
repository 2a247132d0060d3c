//! Clipped Adam with learning-rate decay (as Pyro's `ClippedAdam`).

/// Adam whose gradients are clamped elementwise to `[−clip, clip]` and whose learning rate is
/// multiplied by `lrd` after every step (or before it, [`decaying_before_update`](Self::decaying_before_update)).
#[derive(Clone, Debug)]
pub(crate) struct ClippedAdam {
    lr: f64,
    lrd: f64,
    clip: f64,
    beta1: f64,
    beta2: f64,
    eps: f64,
    step: i32,
    decay_before: bool,
    m: Vec<f64>,
    v: Vec<f64>,
}

impl ClippedAdam {
    /// An optimiser for `n` parameters.
    pub(crate) fn new(n: usize, lr: f64, lrd: f64, clip: f64, beta1: f64, beta2: f64) -> Self {
        Self {
            lr,
            lrd,
            clip,
            beta1,
            beta2,
            eps: 1e-8,
            step: 0,
            decay_before: false,
            m: vec![0.0; n],
            v: vec![0.0; n],
        }
    }

    /// The current learning rate.
    pub(crate) fn lr(&self) -> f64 {
        self.lr
    }

    /// Decay the learning rate before each update instead of after it (the reference's order,
    /// [`SviConfig::decay_before_update`](crate::SviConfig::decay_before_update)).
    pub(crate) fn decaying_before_update(mut self, on: bool) -> Self {
        self.decay_before = on;
        self
    }

    /// One descent step on `params` with gradient `grad` of the loss.
    pub(crate) fn step(&mut self, params: &mut [f64], grad: &[f64]) {
        if self.decay_before {
            self.lr *= self.lrd;
        }
        self.step += 1;
        let bc1 = 1.0 - self.beta1.powi(self.step);
        let bc2 = 1.0 - self.beta2.powi(self.step);
        let step_size = self.lr * bc2.sqrt() / bc1;
        for i in 0..params.len() {
            let g = if grad[i].is_finite() {
                grad[i].clamp(-self.clip, self.clip)
            } else {
                0.0
            };
            self.m[i] = self.beta1 * self.m[i] + (1.0 - self.beta1) * g;
            self.v[i] = self.beta2 * self.v[i] + (1.0 - self.beta2) * g * g;
            params[i] -= step_size * self.m[i] / (self.v[i].sqrt() + self.eps);
        }
        if !self.decay_before {
            self.lr *= self.lrd;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// With a constant unit gradient every Adam step moves a parameter by the learning rate it
    /// uses, so the parameter's path sums the rates: 0.766 over the paper's 30 steps with the
    /// decay after each update, 0.726 with the reference's decay before it (reference-notes.md
    /// Corrections 7).
    #[test]
    fn decay_before_update_sums_the_reference_rates() {
        let lrd = 0.2f64.powf(1.0 / 30.0);
        for (before, first, total) in [(false, 0.05, 0.766), (true, 0.05 * lrd, 0.726)] {
            let mut adam =
                ClippedAdam::new(1, 0.05, lrd, 10.0, 0.9, 0.999).decaying_before_update(before);
            let mut p = [0.0];
            adam.step(&mut p, &[1.0]);
            assert!((-p[0] - first).abs() < 1e-6, "{before}: {}", p[0]);
            for _ in 1..30 {
                adam.step(&mut p, &[1.0]);
            }
            assert!((-p[0] - total).abs() < 5e-4, "{before}: {}", p[0]);
        }
    }
}
