//! What "the stream equals the batch" means for a stride, shared by the stream tests.

/// Same strides, one for one: samples, flags and PDP sample equal; heading within 1e-9°, length within
/// 1e-12 m, both FPAs within 1e-9° (or both absent).
pub fn assert_same_strides(what: &str, stream: &[fpalab::estimate::Stride], batch: &[fpalab::estimate::Stride]) {
    assert_eq!(stream.len(), batch.len(), "{what}");
    for (x, y) in stream.iter().zip(batch) {
        assert_eq!((x.start, x.end, &x.flags, x.pdp_sample), (y.start, y.end, &y.flags, y.pdp_sample), "{what}");
        assert!((x.heading_l_deg - y.heading_l_deg).abs() <= 1e-9, "{what} stride {}: heading", y.index);
        assert!((x.stride_length_m - y.stride_length_m).abs() <= 1e-12, "{what} stride {}: length", y.index);
        for (u, v) in [(x.fpa_pdp_deg, y.fpa_pdp_deg), (x.fpa_traj_deg, y.fpa_traj_deg)] {
            match (u, v) {
                (Some(u), Some(v)) => assert!((u - v).abs() <= 1e-9, "{what} stride {}: {u} vs {v}", y.index),
                (u, v) => assert_eq!(u, v, "{what} stride {}", y.index),
            }
        }
    }
}
