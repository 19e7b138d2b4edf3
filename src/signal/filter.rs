//! Zero-phase Butterworth low-pass filtering (thesis §8.1: marker trajectories, 4th order, 7 Hz).
//!
//! [`butter_lowpass`] designs the digital filter exactly as `scipy.signal.butter(N, fc, fs=fs)` does
//! (analog prototype poles, pre-warped cut-off, bilinear transform, transfer-function form), and
//! [`filtfilt`] runs it forwards and backwards as `scipy.signal.filtfilt(b, a, x)` does by default
//! (odd extension of `3·max(len(a), len(b))` samples, initial state from [`lfilter_zi`] scaled by the
//! first sample). The tests compare both against scipy 1.17.1 values.
//!
//! Signals with missing samples ([`filtfilt_gappy`]) are filtered run by run between the gaps; a gap is
//! never bridged unless it is at most `max_fill` samples long, in which case it is filled linearly first.

use nalgebra::{DMatrix, DVector};
type Complex64 = nalgebra::Complex<f64>;

/// Transfer-function coefficients `(b, a)` of a digital filter, `a[0] = 1`.
#[derive(Debug, Clone, PartialEq)]
pub struct TransferFunction {
    pub b: Vec<f64>,
    pub a: Vec<f64>,
}

/// Butterworth low-pass of `order` with cut-off `cutoff_hz` at sample rate `rate_hz`
/// (`scipy.signal.butter(order, cutoff_hz, 'low', fs=rate_hz)`).
///
/// Returns `None` when the cut-off is not inside `(0, rate/2)` or the order is 0.
pub fn butter_lowpass(order: usize, cutoff_hz: f64, rate_hz: f64) -> Option<TransferFunction> {
    if order == 0 || !(cutoff_hz > 0.0 && cutoff_hz < rate_hz / 2.0) || !rate_hz.is_finite() {
        return None;
    }
    let n = order as f64;
    // Analog prototype poles (scipy buttap): p = -exp(iπ m / (2N)), m = -N+1, -N+3, …, N-1.
    // Work at scipy's normalised rate fs = 2 with Wn = 2·fc/rate.
    let wn = 2.0 * cutoff_hz / rate_hz;
    let fs = 2.0;
    let warped = 2.0 * fs * (std::f64::consts::PI * wn / fs).tan();
    let mut poles = Vec::with_capacity(order);
    let mut m = -(n - 1.0);
    while m <= n - 1.0 + 1e-9 {
        let ang = std::f64::consts::PI * m / (2.0 * n);
        poles.push(-Complex64::new(ang.cos(), ang.sin()) * warped);
        m += 2.0;
    }
    let k_analog = warped.powi(order as i32);
    // Bilinear transform (scipy bilinear_zpk): zeros at -1, poles (2fs + p)/(2fs - p).
    let fs2 = Complex64::new(2.0 * fs, 0.0);
    let poles_d: Vec<Complex64> = poles.iter().map(|p| (fs2 + p) / (fs2 - p)).collect();
    let denom: Complex64 = poles.iter().map(|p| fs2 - p).product();
    let k = k_analog / denom.re;
    let zeros_d = vec![Complex64::new(-1.0, 0.0); order];
    let b: Vec<f64> = poly(&zeros_d).iter().map(|c| c.re * k).collect();
    let a: Vec<f64> = poly(&poles_d).iter().map(|c| c.re).collect();
    Some(TransferFunction { b, a })
}

/// Coefficients of `Π (x − r_i)`, highest power first (numpy `poly`).
fn poly(roots: &[Complex64]) -> Vec<Complex64> {
    let mut c = vec![Complex64::new(1.0, 0.0)];
    for r in roots {
        let mut next = vec![Complex64::new(0.0, 0.0); c.len() + 1];
        for (i, ci) in c.iter().enumerate() {
            next[i] += ci;
            next[i + 1] -= ci * r;
        }
        c = next;
    }
    c
}

/// Steady-state initial conditions of the transposed direct form II for a unit step
/// (`scipy.signal.lfilter_zi`).
pub fn lfilter_zi(tf: &TransferFunction) -> Vec<f64> {
    let (b, a) = normalised(tf);
    let n = a.len().max(b.len());
    if n < 2 {
        return Vec::new();
    }
    let (mut bb, mut aa) = (b.clone(), a.clone());
    bb.resize(n, 0.0);
    aa.resize(n, 0.0);
    // (I − Aᵀ) zi = B, A = companion(a).
    let m = n - 1;
    let mut i_minus_at = DMatrix::<f64>::identity(m, m);
    for j in 0..m {
        // companion first row: -a[1..]/a[0]; transposed → first column.
        i_minus_at[(j, 0)] += aa[j + 1];
    }
    for j in 0..m.saturating_sub(1) {
        // sub-diagonal ones of companion → super-diagonal of the transpose.
        i_minus_at[(j, j + 1)] -= 1.0;
    }
    let rhs = DVector::from_iterator(m, (1..n).map(|i| bb[i] - aa[i] * bb[0]));
    i_minus_at.lu().solve(&rhs).map(|v| v.iter().copied().collect()).unwrap_or_else(|| vec![0.0; m])
}

fn normalised(tf: &TransferFunction) -> (Vec<f64>, Vec<f64>) {
    let a0 = tf.a.first().copied().unwrap_or(1.0);
    let a0 = if a0 == 0.0 { 1.0 } else { a0 };
    (tf.b.iter().map(|v| v / a0).collect(), tf.a.iter().map(|v| v / a0).collect())
}

/// Filter `x` with transposed direct form II starting from state `zi` (`scipy.signal.lfilter`).
pub fn lfilter(tf: &TransferFunction, x: &[f64], zi: &[f64]) -> Vec<f64> {
    let (mut b, mut a) = normalised(tf);
    let n = a.len().max(b.len());
    b.resize(n, 0.0);
    a.resize(n, 0.0);
    let mut y = Vec::with_capacity(x.len());
    if n < 2 {
        y.extend(x.iter().map(|v| v * b.first().copied().unwrap_or(0.0)));
        return y;
    }
    let m = n - 1;
    let mut z: Vec<f64> = zi.to_vec();
    z.resize(m, 0.0);
    for &xi in x {
        let yi = b[0] * xi + z[0];
        for j in 0..m - 1 {
            z[j] = b[j + 1] * xi + z[j + 1] - a[j + 1] * yi;
        }
        z[m - 1] = b[m] * xi - a[m] * yi;
        y.push(yi);
    }
    y
}

/// The default pad length of [`filtfilt`]: `3·max(len(a), len(b))` (scipy).
pub fn default_padlen(tf: &TransferFunction) -> usize {
    3 * tf.a.len().max(tf.b.len())
}

/// Zero-phase forward–backward filtering with odd extension (`scipy.signal.filtfilt(b, a, x)`).
///
/// scipy refuses signals not longer than the pad length; here the pad length is shortened to
/// `len − 1` for such short runs, and a signal of fewer than 2 samples is returned unchanged.
pub fn filtfilt(tf: &TransferFunction, x: &[f64]) -> Vec<f64> {
    let n = x.len();
    if n < 2 {
        return x.to_vec();
    }
    let padlen = default_padlen(tf).min(n - 1);
    // Odd extension.
    let mut ext = Vec::with_capacity(n + 2 * padlen);
    for i in (1..=padlen).rev() {
        ext.push(2.0 * x[0] - x[i]);
    }
    ext.extend_from_slice(x);
    for i in 1..=padlen {
        ext.push(2.0 * x[n - 1] - x[n - 1 - i]);
    }
    let zi = lfilter_zi(tf);
    let x0 = ext[0];
    let zf: Vec<f64> = zi.iter().map(|z| z * x0).collect();
    let mut y = lfilter(tf, &ext, &zf);
    y.reverse();
    let y0 = y[0];
    let zb: Vec<f64> = zi.iter().map(|z| z * y0).collect();
    let mut y = lfilter(tf, &y, &zb);
    y.reverse();
    y[padlen..padlen + n].to_vec()
}

/// Fill runs of `None` of at most `max_fill` samples that have a value on both sides, linearly.
/// Leading and trailing gaps and longer gaps stay `None`.
pub fn fill_short_gaps(x: &[Option<f64>], max_fill: usize) -> Vec<Option<f64>> {
    let mut out = x.to_vec();
    if max_fill == 0 {
        return out;
    }
    let n = x.len();
    let mut i = 0;
    while i < n {
        if x[i].is_some() {
            i += 1;
            continue;
        }
        let start = i;
        while i < n && x[i].is_none() {
            i += 1;
        }
        let len = i - start;
        if start > 0 && i < n && len <= max_fill {
            let (Some(va), Some(vb)) = (x[start - 1], x[i]) else { continue };
            for (k, o) in out[start..i].iter_mut().enumerate() {
                let f = (k + 1) as f64 / (len + 1) as f64;
                *o = Some(va + (vb - va) * f);
            }
        }
    }
    out
}

/// Zero-phase filter each run of present samples separately; missing samples stay missing.
/// Gaps of at most `max_fill` samples are first filled linearly ([`fill_short_gaps`]) and then
/// filtered as part of their run (they are then present in the output).
pub fn filtfilt_gappy(tf: &TransferFunction, x: &[Option<f64>], max_fill: usize) -> Vec<Option<f64>> {
    let filled = fill_short_gaps(x, max_fill);
    let mut out = vec![None; x.len()];
    let mut i = 0;
    let n = filled.len();
    while i < n {
        if filled[i].is_none() {
            i += 1;
            continue;
        }
        let start = i;
        let mut run = Vec::new();
        while i < n {
            match filled[i] {
                Some(v) if v.is_finite() => run.push(v),
                _ => break,
            }
            i += 1;
        }
        for (k, v) in filtfilt(tf, &run).into_iter().enumerate() {
            out[start + k] = Some(v);
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: &[f64], b: &[f64], tol: f64) {
        assert_eq!(a.len(), b.len());
        for (i, (x, y)) in a.iter().zip(b).enumerate() {
            assert!((x - y).abs() <= tol, "index {i}: {x} vs {y}");
        }
    }

    fn test_signal(n: usize) -> Vec<f64> {
        (0..n)
            .map(|k| {
                let t = k as f64 / 100.0;
                (2.0 * std::f64::consts::PI * 3.0 * t).sin()
                    + 0.5 * (2.0 * std::f64::consts::PI * 20.0 * t).sin()
                    + 10.0 * t * t
            })
            .collect()
    }

    // Reference values: tools/scipy_filter_ref.py, scipy 1.17.1:
    // signal.butter(4, 7.0, btype="low", fs=100.0) and signal.lfilter_zi(b, a).
    #[test]
    fn butter_matches_scipy() {
        let tf = butter_lowpass(4, 7.0, 100.0).unwrap();
        close(
            &tf.b,
            &[
                0.0013974753593581635,
                0.005589901437432654,
                0.00838485215614898,
                0.005589901437432654,
                0.0013974753593581635,
            ],
            1e-14,
        );
        close(&tf.a, &[1.0, -2.8548662700170597, 3.176160357993334, -1.6123057300173769, 0.313371247790833], 1e-12);
        close(
            &lfilter_zi(&tf),
            &[0.9986025246406595, -1.8618536468138833, 1.3059218590233577, -0.31197377243148033],
            1e-11,
        );
        // signal.butter(2, 5.0, btype="low", fs=60.0)
        let tf2 = butter_lowpass(2, 5.0, 60.0).unwrap();
        close(&tf2.b, &[0.04948995626867706, 0.09897991253735412, 0.04948995626867706], 1e-14);
        close(&tf2.a, &[1.0, -1.2796324249978088, 0.47759225007251704], 1e-13);
        assert!(butter_lowpass(4, 60.0, 100.0).is_none());
        assert!(butter_lowpass(0, 7.0, 100.0).is_none());
    }

    // signal.filtfilt(b, a, x) with x from test_signal(40), scipy 1.17.1 (tools/scipy_filter_ref.py).
    #[test]
    fn filtfilt_matches_scipy() {
        let tf = butter_lowpass(4, 7.0, 100.0).unwrap();
        let y = filtfilt(&tf, &test_signal(40));
        let want = [
            -0.002999778196305887,
            0.191694012377299,
            0.3788042605327625,
            0.552328177342823,
            0.7069889826036662,
            0.8382393993621561,
            0.9423155608560796,
            1.0163863878285249,
            1.058695878551015,
            1.0685898846714075,
            1.0464557589608456,
            0.9936904070723901,
            0.9127301649077245,
            0.8070422671264378,
            0.6809834123978159,
            0.5395746185190972,
            0.3883295937905337,
            0.23318655874144575,
            0.08044958489385069,
            -0.06336195510235343,
            -0.19172696205908688,
            -0.29829270163851684,
            -0.37698633221407185,
            -0.4221918830793056,
            -0.42910904042110387,
            -0.3942547351249587,
            -0.31595855046601107,
            -0.1947600973891937,
            -0.033726909948093034,
            0.16131027486337526,
            0.3817536720975408,
            0.6166844265458068,
            0.8538459589477411,
            1.081039033862927,
            1.287705578631688,
            1.4665108623631182,
            1.6147263741474265,
            1.7350797531631694,
            1.8356266832761365,
            1.9283389565057891,
        ];
        close(&y, &want, 1e-10);
        // signal.filtfilt(*signal.butter(2, 5.0, fs=60.0), x[:20])
        let tf2 = butter_lowpass(2, 5.0, 60.0).unwrap();
        let y2 = filtfilt(&tf2, &test_signal(20));
        let want2 = [
            -0.00886088261721939,
            0.19038607724862275,
            0.3708940343144507,
            0.5314051426818281,
            0.6814626990423668,
            0.8211165276926699,
            0.9347858698206698,
            1.0079259940272278,
            1.0436383572656958,
            1.056363290568606,
            1.0513006298552479,
            1.0176860965339998,
            0.9446126877151663,
            0.8366490426100474,
            0.7066229994767474,
            0.554616827627708,
            0.36191581910437715,
            0.1094194737933924,
            -0.20131063480898234,
            -0.5462374851064448,
        ];
        close(&y2, &want2, 1e-10);
    }

    #[test]
    fn filtfilt_keeps_constants_and_lines() {
        let tf = butter_lowpass(4, 7.0, 100.0).unwrap();
        let c = vec![3.5; 50];
        close(&filtfilt(&tf, &c), &c, 1e-10);
        // odd extension keeps a straight line nearly unchanged (small start-up transient at the ends)
        let l: Vec<f64> = (0..80).map(|i| 0.01 * i as f64 - 0.3).collect();
        let fl = filtfilt(&tf, &l);
        close(&fl, &l, 2e-3); // scipy: max 1.17e-3
        close(&fl[20..60], &l[20..60], 1e-4); // scipy: 5.8e-5
                                              // short runs do not panic
        assert_eq!(filtfilt(&tf, &[1.0]), vec![1.0]);
        assert_eq!(filtfilt(&tf, &[1.0, 1.0, 1.0]).len(), 3);
    }

    #[test]
    fn gaps_stay_gaps_unless_short() {
        let tf = butter_lowpass(4, 7.0, 100.0).unwrap();
        let mut x: Vec<Option<f64>> = (0..100).map(|i| Some((i as f64 * 0.05).sin())).collect();
        for v in &mut x[40..50] {
            *v = None;
        }
        x[70] = None;
        let y = filtfilt_gappy(&tf, &x, 0);
        assert!(y[40..50].iter().all(|v| v.is_none()) && y[70].is_none());
        assert!(y[..40].iter().all(|v| v.is_some()) && y[50..70].iter().all(|v| v.is_some()));
        // filtering the first run equals filtering it alone
        let first: Vec<f64> = x[..40].iter().map(|v| v.unwrap()).collect();
        close(&y[..40].iter().map(|v| v.unwrap()).collect::<Vec<_>>(), &filtfilt(&tf, &first), 1e-12);
        // with a fill of 1 sample only the single-sample gap is bridged
        let y1 = filtfilt_gappy(&tf, &x, 1);
        assert!(y1[70].is_some() && y1[45].is_none());
        let f = fill_short_gaps(&[Some(1.0), None, None, Some(4.0), None], 2);
        assert_eq!(f, vec![Some(1.0), Some(2.0), Some(3.0), Some(4.0), None]);
    }
}
