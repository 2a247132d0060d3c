//! Beams for information gain drawn towards unknown cells (beyond the paper).

use super::LidarPerception;
use appraise_gridworld::traverse_ray;
use appraise_idiom::{DecisionRng, sample_distinct_indices};
use rand::RngExt;
use serde::{Deserialize, Serialize};

/// Beams for information gain drawn towards unknown cells (beyond the paper; see
/// [`LidarSettings::informative_beams`](crate::LidarSettings::informative_beams)).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct InformativeBeams {
    /// How far beyond the lidar range unknown cells count, metres (the reach of the predicted
    /// states; 1).
    pub reach: f64,
    /// The share of the draw kept uniform over all beams, in `0 ..= 1` (every beam keeps a
    /// chance; 1 is the paper's uniform draw).
    pub uniform_share: f64,
}
impl LidarPerception<'_> {
    /// The same perception drawing the beams of information gain towards unknown cells as seen
    /// from `position` (`Some`), or uniformly (`None`, the paper). Beam `k` is drawn with
    /// probability `u / K + (1 − u) · n_k / Σ n`, `n_k` being the unknown cells the beam crosses
    /// within `range + reach` before a known wall, `u` the uniform share (uniform when no beam
    /// sees an unknown cell).
    pub fn with_informative_beams(mut self, from: Option<([f64; 2], InformativeBeams)>) -> Self {
        self.information_weights = from.map(|(position, ib)| {
            let spec = &self.belief.spec;
            let counts: Vec<f64> = self
                .directions
                .iter()
                .map(|&d| {
                    let mut n = 0usize;
                    traverse_ray(
                        spec,
                        position,
                        d,
                        self.likelihood.range + ib.reach,
                        |ix, iy, _| {
                            let p = self.belief.get_i64(ix, iy);
                            if p >= 1.0 {
                                return false;
                            }
                            if p > 0.0 {
                                n += 1;
                            }
                            true
                        },
                    );
                    n as f64
                })
                .collect();
            let total: f64 = counts.iter().sum();
            let k = counts.len() as f64;
            let u = if total > 0.0 { ib.uniform_share } else { 1.0 };
            let mut acc = 0.0;
            counts
                .iter()
                .map(|&n| {
                    acc += u / k
                        + if total > 0.0 {
                            (1.0 - u) * n / total
                        } else {
                            0.0
                        };
                    acc
                })
                .collect()
        });
        self
    }

    /// [`PerceptionModel::sample_information_contexts`](appraise_idiom::PerceptionModel::sample_information_contexts)
    /// of the lidar: uniform, or by the weights of
    /// [`with_informative_beams`](LidarPerception::with_informative_beams).
    #[inline]
    pub(super) fn sample_informative_contexts(
        &self,
        count: usize,
        rng: &mut DecisionRng,
        out: &mut Vec<u16>,
    ) {
        let Some(cum) = &self.information_weights else {
            return sample_distinct_indices(count, self.directions.len(), rng, out);
        };
        out.clear();
        let count = count.min(cum.len());
        let total = cum.last().copied().unwrap_or(1.0);
        let mut tries = 0;
        while out.len() < count && tries < 16 * count {
            tries += 1;
            let x = rng.random::<f64>() * total;
            let k = cum.partition_point(|&c| c <= x).min(cum.len() - 1) as u16;
            if !out.contains(&k) {
                out.push(k);
            }
        }
        while out.len() < count {
            let k = rng.random_range(0..cum.len()) as u16;
            if !out.contains(&k) {
                out.push(k);
            }
        }
    }
}
