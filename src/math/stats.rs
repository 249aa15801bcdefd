//! The statistics a comparison of runs reports: medians and quartiles, the two-sided
//! Mann-Whitney U test, and Holm's correction for several tests at once.
//!
//! - [`quantile`]: linear interpolation between order statistics (Hyndman and Fan's type 7,
//!   the default of numpy, R and Excel): `q(p) = x[h] + (h - floor h) (x[h + 1] - x[h])`
//!   with `h = (n - 1) p` over the sorted sample.
//! - [`mann_whitney`]: the U statistic of the first sample's ranks (mid-ranks for ties), its
//!   normal approximation with the tie correction of the variance and a continuity
//!   correction of 0.5 (Mann and Whitney 1947; as `scipy.stats.mannwhitneyu(method =
//!   "asymptotic")`), two-sided: `p = erfc(z / sqrt 2)`.
//! - [`holm`]: Holm's step-down adjustment (Holm 1979), `p'(i) = max_{j <= i} min(1,
//!   (m - j + 1) p(j))` over the p-values sorted ascending, returned in the input's order.
//!
//! NaN values are refused by the callers' data (every function sorts with `total_cmp`, so a
//! NaN ranks above every number).

use super::Real;

/// The `p`-quantile (`0 <= p <= 1`) of `values` (module docs); NaN for no values.
///
/// ```
/// use graspswarm::math::stats::quantile;
/// let v = [3.0, 1.0, 4.0, 1.0, 5.0];
/// assert_eq!(quantile(&v, 0.5), 3.0);
/// assert_eq!(quantile(&v, 0.25), 1.0);
/// assert_eq!(quantile(&[1.0, 2.0], 0.5), 1.5);
/// ```
pub fn quantile(values: &[Real], p: Real) -> Real {
    if values.is_empty() {
        return Real::NAN;
    }
    let mut v = values.to_vec();
    v.sort_by(|a, b| a.total_cmp(b));
    let h = (v.len() - 1) as Real * p.clamp(0.0, 1.0);
    let lo = h.floor() as usize;
    let hi = (lo + 1).min(v.len() - 1);
    let frac = h - lo as Real;
    // Exactly on an order statistic, or between equal ones (infinite ones too): that value.
    if frac == 0.0 || v[lo].total_cmp(&v[hi]).is_eq() {
        return v[lo];
    }
    v[lo] + frac * (v[hi] - v[lo])
}

/// The median: [`quantile`] at 0.5.
pub fn median(values: &[Real]) -> Real {
    quantile(values, 0.5)
}

/// The first and third quartiles: [`quantile`] at 0.25 and 0.75.
pub fn quartiles(values: &[Real]) -> (Real, Real) {
    (quantile(values, 0.25), quantile(values, 0.75))
}

/// The two-sided p-value of the Mann-Whitney U test of `a` against `b` (module docs); NaN
/// when either is empty, 1 when every value is tied.
///
/// ```
/// use graspswarm::math::stats::mann_whitney;
/// let a: Vec<f64> = (1..=10).map(f64::from).collect();
/// let b: Vec<f64> = (11..=20).map(f64::from).collect();
/// // scipy.stats.mannwhitneyu(a, b, method="asymptotic").pvalue = 0.00018267179110955
/// assert!((mann_whitney(&a, &b) - 1.826_717_911_095_5e-4).abs() < 1e-15);
/// ```
pub fn mann_whitney(a: &[Real], b: &[Real]) -> Real {
    let (n1, n2) = (a.len() as Real, b.len() as Real);
    if a.is_empty() || b.is_empty() {
        return Real::NAN;
    }
    let mut all: Vec<(Real, bool)> = (a.iter().map(|v| (*v, true)))
        .chain(b.iter().map(|v| (*v, false)))
        .collect();
    all.sort_by(|x, y| x.0.total_cmp(&y.0));
    let (mut rank_a, mut ties, mut i) = (0.0, 0.0, 0);
    while i < all.len() {
        let mut j = i;
        while j + 1 < all.len() && all[j + 1].0.total_cmp(&all[i].0).is_eq() {
            j += 1;
        }
        let t = (j - i + 1) as Real;
        let rank = (i + j) as Real / 2.0 + 1.0;
        rank_a += rank * all[i..=j].iter().filter(|x| x.1).count() as Real;
        ties += t * t * t - t;
        i = j + 1;
    }
    let u = rank_a - n1 * (n1 + 1.0) / 2.0;
    let n = n1 + n2;
    let sd = (n1 * n2 / 12.0 * ((n + 1.0) - ties / (n * (n - 1.0)))).sqrt();
    if sd == 0.0 || sd.is_nan() {
        return 1.0;
    }
    let z = ((u - n1 * n2 / 2.0).abs() - 0.5).max(0.0) / sd;
    libm::erfc(z / std::f64::consts::SQRT_2).min(1.0)
}

/// Holm's adjusted p-values of `p`, in its order (module docs).
///
/// ```
/// use graspswarm::math::stats::holm;
/// let adjusted = holm(&[0.01, 0.04, 0.03]);
/// for (x, y) in adjusted.iter().zip([0.03, 0.06, 0.06]) {
///     assert!((x - y).abs() < 1e-15);
/// }
/// ```
pub fn holm(p: &[Real]) -> Vec<Real> {
    let m = p.len();
    let mut order: Vec<usize> = (0..m).collect();
    order.sort_by(|&i, &j| p[i].total_cmp(&p[j]));
    let mut out = vec![0.0; m];
    let mut running: Real = 0.0;
    for (k, &i) in order.iter().enumerate() {
        running = running.max(((m - k) as Real * p[i]).min(1.0));
        out[i] = running;
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Values computed by numpy (`quantile`), scipy 1.17 (`mannwhitneyu(method =
    /// "asymptotic")`) and statsmodels (`multipletests(method = "holm")`), typed here.
    #[test]
    fn agree_with_numpy_scipy_and_statsmodels() {
        // numpy.quantile([2, 4, 4, 5, 7, 9, 10], [.25, .5, .75]) = 4, 5, 8.
        let v = [2.0, 4.0, 4.0, 5.0, 7.0, 9.0, 10.0];
        let q = (quantile(&v, 0.25), median(&v), quantile(&v, 0.75));
        assert!((q.0 - 4.0).abs() + (q.1 - 5.0).abs() + (q.2 - 8.0).abs() < 1e-15);
        // An infinite value (a run without a result) is the largest, and the median of an
        // odd sample is its middle value even beside one.
        let inf = Real::INFINITY;
        assert!((median(&[0.5, inf, 0.25]) - 0.5).abs() < 1e-15);
        assert!(quantile(&[0.5, inf, 0.25], 0.75).is_infinite());
        // numpy.quantile([4, 1, 3, 2], .25) = 1.75.
        assert!((quantile(&[4.0, 1.0, 3.0, 2.0], 0.25) - 1.75).abs() < 1e-15);
        // Ties: U = 4.5, p = 0.06414661873440437.
        let a = [1.0, 2.0, 2.0, 3.0, 4.0];
        let b = [2.0, 3.0, 5.0, 6.0, 6.0, 7.0];
        assert!((mann_whitney(&a, &b) - 0.064_146_618_734_404_37).abs() < 1e-12);
        // No overlap, ten each: p = 0.00018267179110955002.
        let lo: Vec<Real> = (1..=10).map(Real::from).collect();
        let hi: Vec<Real> = (11..=20).map(Real::from).collect();
        assert!((mann_whitney(&lo, &hi) - 1.826_717_911_095_500_2e-4).abs() < 1e-15);
        // Symmetric in its arguments, 1 for identical samples.
        assert!((mann_whitney(&a, &b) - mann_whitney(&b, &a)).abs() < 1e-15);
        assert!((mann_whitney(&a, &a) - 1.0).abs() < 1e-15);
        assert!(mann_whitney(&[], &a).is_nan());
        // Holm on five: .05 .08 .09 .09 .09.
        let adj = holm(&[0.01, 0.02, 0.03, 0.04, 0.05]);
        for (x, y) in adj.iter().zip([0.05, 0.08, 0.09, 0.09, 0.09]) {
            assert!((x - y).abs() < 1e-15, "{adj:?}");
        }
    }
}
