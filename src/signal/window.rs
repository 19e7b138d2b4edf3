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
    let mut out = Vec::new();
    moving_variance_into(x, half, &mut out);
    out
}

/// As [`moving_variance`], into `out` (cleared first). Direct sums over the window: the window is a
/// few samples wide, and this is exact where running sums would lose precision.
pub fn moving_variance_into(x: &[f64], half: usize, out: &mut Vec<f64>) {
    let n = x.len();
    out.clear();
    out.extend((0..n).map(|i| {
        let lo = i.saturating_sub(half);
        let hi = (i + half + 1).min(n);
        let w = &x[lo..hi];
        let c = w.len() as f64;
        let m = w.iter().sum::<f64>() / c;
        w.iter().map(|v| (v - m) * (v - m)).sum::<f64>() / c
    }));
}

type Prefix = (nalgebra::Vector3<f64>, nalgebra::Vector3<f64>, nalgebra::Vector3<f64>, f64, f64, f64);

/// Reusable buffers of [`hann_smooth_vectors`].
#[derive(Debug, Clone, Default)]
pub struct HannScratch {
    theta: f64,
    trig: Vec<(f64, f64)>,
    prefix: Vec<Prefix>,
}

/// Hanning smoothing of 3-vectors with a window of `n_win` samples (odd), exactly as [`smooth_with`]
/// with [`hanning`] weights (edges renormalised over the part of the window inside `x`), but in O(len)
/// instead of O(len · n_win): the Hann weights `½(1 + cos θm)`, θ = π/(h+1), m = −h…h, are split into a
/// boxcar and a cosine term whose sliding sums come from prefix sums of `x_j`, `cos(θj)·x_j`, `sin(θj)·x_j`.
/// Appends `x.len()` values to `out`; `scratch` is reused between calls (no allocation once warm).
pub fn hann_smooth_vectors(
    x: &[nalgebra::Vector3<f64>],
    n_win: usize,
    scratch: &mut HannScratch,
    out: &mut Vec<nalgebra::Vector3<f64>>,
) {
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
    // Prefix sums (exclusive): [Σx, Σcos·x, Σsin·x] and [count, Σcos, Σsin].
    use nalgebra::Vector3;
    let mut p0 = Vector3::zeros();
    let mut pc = Vector3::zeros();
    let mut ps = Vector3::zeros();
    let (mut q0, mut qc, mut qs) = (0.0, 0.0, 0.0);
    let pre = &mut scratch.prefix;
    pre.clear();
    pre.push((p0, pc, ps, q0, qc, qs));
    for (j, xj) in x.iter().enumerate() {
        let (c, s) = trig[j];
        p0 += xj;
        pc += xj * c;
        ps += xj * s;
        q0 += 1.0;
        qc += c;
        qs += s;
        pre.push((p0, pc, ps, q0, qc, qs));
    }
    for i in 0..n {
        let lo = i.saturating_sub(h);
        let hi = (i + h + 1).min(n);
        let (a, b) = (&pre[lo], &pre[hi]);
        let (ci, si) = trig[i];
        let sx0 = b.0 - a.0;
        let sxc = (b.1 - a.1) * ci + (b.2 - a.2) * si;
        let w0 = b.3 - a.3;
        let wc = (b.4 - a.4) * ci + (b.5 - a.5) * si;
        let ws = w0 + wc;
        out.push(if ws > 1e-12 { (sx0 + sxc) / ws } else { x[i] });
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
    fn smoothing_keeps_constant() {
        let x = vec![2.0; 20];
        let y = smooth_with(&x, &hanning(7));
        assert!(y.iter().all(|v| (v - 2.0).abs() < 1e-12));
    }
}
