//! Clipped Adam with learning-rate decay (as Pyro's `ClippedAdam`).

/// Adam whose gradients are clamped elementwise to `[−clip, clip]` and whose learning rate is
/// multiplied by `lrd` after every step.
#[derive(Clone, Debug)]
pub struct ClippedAdam {
    lr: f64,
    lrd: f64,
    clip: f64,
    beta1: f64,
    beta2: f64,
    eps: f64,
    step: i32,
    m: Vec<f64>,
    v: Vec<f64>,
}

impl ClippedAdam {
    /// An optimiser for `n` parameters.
    pub fn new(n: usize, lr: f64, lrd: f64, clip: f64, beta1: f64, beta2: f64) -> Self {
        Self {
            lr,
            lrd,
            clip,
            beta1,
            beta2,
            eps: 1e-8,
            step: 0,
            m: vec![0.0; n],
            v: vec![0.0; n],
        }
    }

    /// The current learning rate.
    pub fn lr(&self) -> f64 {
        self.lr
    }

    /// One descent step on `params` with gradient `grad` of the loss.
    pub fn step(&mut self, params: &mut [f64], grad: &[f64]) {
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
        self.lr *= self.lrd;
    }
}
