//! Windows and moving statistics.

/// Hanning (Hann) window weights of length `n` (MATLAB `hanning(n)`: zero end points excluded),
/// normalised to sum 1.
pub fn hanning(n: usize) -> Vec<f64> {
    let n = n.max(1);
    let w: Vec<f64> = (1..=n)
        .map(|k| 0.5 * (1.0 - (2.0 * std::f64::consts::PI * k as f64 / (n as f64 + 1.0)).cos()))
        .collect();
    let s: f64 = w.iter().sum();
    w.into_iter().map(|x| x / s).collect()
}

/// Centred moving weighted average with the window `w` (odd length), edges renormalised over the
/// part of the window inside the signal. Output has the input's length.
pub fn smooth_with(x: &[f64], w: &[f64]) -> Vec<f64> {
    let n = x.len();
    let h = w.len() / 2;
    let mut out = vec![0.0; n];
    for (i, o) in out.iter_mut().enumerate() {
        let lo = i.saturating_sub(h);
        let hi = (i + h).min(n.saturating_sub(1));
        let mut acc = 0.0;
        let mut ws = 0.0;
        for j in lo..=hi {
            let wj = w[j + h - i];
            acc += wj * x[j];
            ws += wj;
        }
        *o = if ws > 0.0 { acc / ws } else { x[i] };
    }
    out
}

/// Local variance over `±half` samples (thesis eq. 6.1–6.2), population form (divide by the count),
/// windows truncated at the ends. O(n) with running sums.
pub fn moving_variance(x: &[f64], half: usize) -> Vec<f64> {
    let n = x.len();
    let mut p1 = vec![0.0; n + 1];
    let mut p2 = vec![0.0; n + 1];
    // Centre on the mean to keep the running sums well conditioned.
    let m = if n > 0 { x.iter().sum::<f64>() / n as f64 } else { 0.0 };
    for i in 0..n {
        let d = x[i] - m;
        p1[i + 1] = p1[i] + d;
        p2[i + 1] = p2[i] + d * d;
    }
    (0..n)
        .map(|i| {
            let lo = i.saturating_sub(half);
            let hi = (i + half + 1).min(n);
            let c = (hi - lo) as f64;
            let s1 = p1[hi] - p1[lo];
            let s2 = p2[hi] - p2[lo];
            (s2 / c - (s1 / c) * (s1 / c)).max(0.0)
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hanning_matches_matlab_n3() {
        // MATLAB hanning(3) = [0.5 1 0.5] → normalised [0.25 0.5 0.25].
        let w = hanning(3);
        assert!((w[0] - 0.25).abs() < 1e-12 && (w[1] - 0.5).abs() < 1e-12);
    }

    #[test]
    fn moving_variance_hand_case() {
        let x = [0.0, 0.0, 3.0, 0.0, 0.0];
        let v = moving_variance(&x, 1);
        // window at i=2: [0,3,0] → mean 1, var (1+4+1)/3 = 2
        assert!((v[2] - 2.0).abs() < 1e-12);
        // i=0: [0,0] → 0
        assert!(v[0].abs() < 1e-12);
        // i=1: [0,0,3] → mean 1, var (1+1+4)/3=2
        assert!((v[1] - 2.0).abs() < 1e-12);
    }

    #[test]
    fn smoothing_keeps_constant() {
        let x = vec![2.0; 20];
        let y = smooth_with(&x, &hanning(7));
        assert!(y.iter().all(|v| (v - 2.0).abs() < 1e-12));
    }
}
