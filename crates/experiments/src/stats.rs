//! The statistics of the result files and tables: mean, median, quantile, standard error. An
//! empty input gives `None` (or NaN where noted), never a panic.

/// Median of a slice (NaN for an empty one): the middle value, or the mean of the two middle
/// values.
pub fn median(values: &[f64]) -> f64 {
    if values.is_empty() {
        return f64::NAN;
    }
    let mut v = values.to_vec();
    v.sort_by(f64::total_cmp);
    let n = v.len();
    if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    }
}

/// The median of `values`, `None` for none.
pub fn median_opt(values: &[f64]) -> Option<f64> {
    (!values.is_empty()).then(|| median(values))
}

/// The mean of `values`, `None` for none.
pub fn mean_opt(values: &[f64]) -> Option<f64> {
    (!values.is_empty()).then(|| values.iter().sum::<f64>() / values.len() as f64)
}

/// The `q` quantile (0 ..= 1) of `values`, linearly interpolated between order statistics (NaN
/// for an empty slice).
pub fn quantile(values: &[f64], q: f64) -> f64 {
    if values.is_empty() {
        return f64::NAN;
    }
    let mut s = values.to_vec();
    s.sort_by(f64::total_cmp);
    let pos = q * (s.len() - 1) as f64;
    let (lo, hi) = (pos.floor() as usize, pos.ceil() as usize);
    s[lo] + (s[hi] - s[lo]) * (pos - lo as f64)
}

/// Standard error of the mean of `v` (sample standard deviation / sqrt n); `None` below 2
/// values.
pub fn std_error(v: &[f64]) -> Option<f64> {
    let n = v.len();
    if n < 2 {
        return None;
    }
    let mean = v.iter().sum::<f64>() / n as f64;
    let var = v.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1) as f64;
    Some((var / n as f64).sqrt())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn empty_inputs_give_none_or_nan() {
        assert!(median(&[]).is_nan() && quantile(&[], 0.5).is_nan());
        assert_eq!(
            (median_opt(&[]), mean_opt(&[]), std_error(&[1.0])),
            (None, None, None)
        );
    }

    #[test]
    fn values_of_small_samples() {
        assert_eq!(median(&[3.0, 1.0, 2.0]), 2.0);
        assert_eq!(median(&[4.0, 1.0, 2.0, 3.0]), 2.5);
        assert_eq!(mean_opt(&[1.0, 2.0, 6.0]), Some(3.0));
        assert_eq!(quantile(&[0.0, 10.0], 0.1), 1.0);
        assert_eq!(quantile(&[5.0, 1.0, 3.0], 1.0), 5.0);
        // Sample sd of [1, 3] is sqrt 2; over sqrt 2 values: 1.
        assert!((std_error(&[1.0, 3.0]).unwrap() - 1.0).abs() < 1e-12);
    }
}
