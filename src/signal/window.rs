//! Windows and moving statistics.

/// Hanning (Hann) window weights of length `n` (MATLAB `hanning(n)`: zero end points excluded),
/// normalised to sum 1.
pub fn hanning(n: usize) -> Vec<f64> {
    let n = n.max(1);
    let w: Vec<f64> =
        (1..=n).map(|k| 0.5 * (1.0 - (2.0 * std::f64::consts::PI * k as f64 / (n as f64 + 1.0)).cos())).collect();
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
    let mut out = Vec::new();
    moving_variance_into(x, half, &mut out);
    out
}

/// As [`moving_variance`], into `out` (cleared first). Sliding window sums of the values centred on
/// their first sample (so the squares stay small), recomputed exactly every 1024 samples so rounding
/// cannot accumulate ([`MovingVariance`], which the streaming estimator steps one sample at a time).
pub fn moving_variance_into(x: &[f64], half: usize, out: &mut Vec<f64>) {
    let n = x.len();
    out.clear();
    let mut mv = MovingVariance::default();
    for _ in 0..n {
        out.push(mv.step(|j| x[j], n, half));
    }
}

/// The running state of [`moving_variance_into`]: the local variance over `±half` samples (population
/// form, windows truncated at the ends), one sample at a time, the same arithmetic in the same order.
/// Output `i` needs the values `x(i − half) … x(min(i + half, n − 1))`, so a causal user gets it `half`
/// samples after sample `i` arrives (the local-variance latency of the streaming estimator).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct MovingVariance {
    /// The first value: the sums are of `x − c0`.
    c0: f64,
    lo: usize,
    hi: usize,
    s1: f64,
    s2: f64,
    /// Index of the next output.
    next: usize,
}

impl MovingVariance {
    /// Index of the sample whose variance [`Self::step`] returns next.
    pub fn next_index(&self) -> usize {
        self.next
    }

    /// The local variance of sample [`Self::next_index`], (unit of x)². `x(j)` must give every value of
    /// the window `[i − half, min(i + half + 1, n))` (and `x(0)` on the first call); `n` is the signal's
    /// length, or `usize::MAX` while it is not known (a stream that has not ended).
    pub fn step(&mut self, x: impl Fn(usize) -> f64, n: usize, half: usize) -> f64 {
        let i = self.next;
        if i == 0 {
            self.c0 = x(0);
        }
        let c0 = self.c0;
        let new_lo = i.saturating_sub(half);
        let new_hi = (i + half + 1).min(n);
        if i.is_multiple_of(1024) {
            let (mut s1, mut s2) = (0.0, 0.0);
            for j in new_lo..new_hi {
                let d = x(j) - c0;
                s1 += d;
                s2 += d * d;
            }
            (self.s1, self.s2) = (s1, s2);
        } else {
            while self.hi < new_hi {
                let d = x(self.hi) - c0;
                self.s1 += d;
                self.s2 += d * d;
                self.hi += 1;
            }
            while self.lo < new_lo {
                let d = x(self.lo) - c0;
                self.s1 -= d;
                self.s2 -= d * d;
                self.lo += 1;
            }
        }
        (self.lo, self.hi) = (new_lo, new_hi);
        self.next = i + 1;
        let c = (self.hi - self.lo) as f64;
        let m = self.s1 / c;
        (self.s2 / c - m * m).max(0.0)
    }
}

/// Reusable buffers of [`hann_smooth_vectors`].
#[derive(Debug, Clone, Default)]
pub struct HannScratch {
    theta: f64,
    trig: Vec<(f64, f64)>,
}

/// Hanning smoothing of 3-vectors with a window of `n_win` samples (odd), exactly as [`smooth_with`]
/// with [`hanning`] weights (edges renormalised over the part of the window inside `x`), but in O(len)
/// instead of O(len · n_win): the Hann weights `½(1 + cos θm)`, θ = π/(h+1), m = −h…h, are split into a
/// boxcar and a cosine term, `cos θ(j−i) = cos θj·cos θi + sin θj·sin θi`, whose window sums of `x_j`,
/// `cos(θj)·x_j`, `sin(θj)·x_j` slide along the signal.
/// Appends `x.len()` values to `out`; `scratch` is reused between calls (no allocation once warm).
pub fn hann_smooth_vectors(
    x: &[nalgebra::Vector3<f64>],
    n_win: usize,
    scratch: &mut HannScratch,
    out: &mut Vec<nalgebra::Vector3<f64>>,
) {
    use nalgebra::Vector3;
    let n = x.len();
    if n == 0 {
        return;
    }
    let h = n_win.max(1) / 2;
    if h == 0 {
        out.extend_from_slice(x);
        return;
    }
    let theta = std::f64::consts::PI / (h as f64 + 1.0);
    if scratch.theta != theta {
        scratch.theta = theta;
        scratch.trig.clear();
    }
    let trig = &mut scratch.trig;
    if trig.len() < n {
        let start = trig.len();
        trig.extend((start..n).map(|j| {
            let (s, c) = (theta * j as f64).sin_cos();
            (c, s)
        }));
    }
    // Window sums over j ∈ [i−h, i+h] ∩ [0, n): Σx, Σcos·x, Σsin·x and the same of the weights.
    let (mut s0, mut sc, mut ss) = (Vector3::zeros(), Vector3::zeros(), Vector3::zeros());
    let (mut w0, mut wc, mut ws) = (0.0, 0.0, 0.0);
    let mut add = |j: usize, sign: f64, s0: &mut Vector3<f64>, sc: &mut Vector3<f64>, ss: &mut Vector3<f64>| {
        let (c, s) = trig[j];
        *s0 += x[j] * sign;
        *sc += x[j] * (c * sign);
        *ss += x[j] * (s * sign);
        w0 += sign;
        wc += c * sign;
        ws += s * sign;
        (w0, wc, ws)
    };
    let mut w = (0.0, 0.0, 0.0);
    for j in 0..=h.min(n - 1) {
        w = add(j, 1.0, &mut s0, &mut sc, &mut ss);
    }
    for i in 0..n {
        let (ci, si) = trig[i];
        let num = s0 + sc * ci + ss * si;
        let den = w.0 + w.1 * ci + w.2 * si;
        out.push(if den > 1e-12 { num / den } else { x[i] });
        if i + h + 1 < n {
            w = add(i + h + 1, 1.0, &mut s0, &mut sc, &mut ss);
        }
        if i >= h {
            w = add(i - h, -1.0, &mut s0, &mut sc, &mut ss);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fast_hann_matches_direct_convolution() {
        use nalgebra::Vector3;
        let x: Vec<Vector3<f64>> = (0..157)
            .map(|i| {
                let t = i as f64;
                Vector3::new((0.3 * t).sin() * 5.0, (0.05 * t * t).cos(), if i % 17 == 0 { 9.0 } else { -1.0 })
            })
            .collect();
        for n_win in [1usize, 3, 7, 31, 61, 201] {
            let w = hanning(n_win);
            let mut fast = Vec::new();
            hann_smooth_vectors(&x, n_win, &mut HannScratch::default(), &mut fast);
            for k in 0..3 {
                let comp: Vec<f64> = x.iter().map(|v| v[k]).collect();
                let direct = smooth_with(&comp, &w);
                for (i, d) in direct.iter().enumerate() {
                    assert!((fast[i][k] - d).abs() < 1e-9, "n_win {n_win} i {i}: {} vs {d}", fast[i][k]);
                }
            }
        }
    }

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
    fn sliding_variance_matches_direct() {
        let x: Vec<f64> =
            (0..5000).map(|i| 9.81 + 3.0 * ((i as f64) * 0.37).sin() + if i % 97 == 0 { 20.0 } else { 0.0 }).collect();
        for half in [0usize, 1, 3, 10] {
            let v = moving_variance(&x, half);
            for (i, vi) in v.iter().enumerate() {
                let lo = i.saturating_sub(half);
                let hi = (i + half + 1).min(x.len());
                let w = &x[lo..hi];
                let m = w.iter().sum::<f64>() / w.len() as f64;
                let d = w.iter().map(|a| (a - m) * (a - m)).sum::<f64>() / w.len() as f64;
                assert!((vi - d).abs() < 1e-9, "half {half} i {i}: {vi} vs {d}");
            }
        }
    }

    #[test]
    fn smoothing_keeps_constant() {
        let x = vec![2.0; 20];
        let y = smooth_with(&x, &hanning(7));
        assert!(y.iter().all(|v| (v - 2.0).abs() < 1e-12));
    }
}
