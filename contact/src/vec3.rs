//! The few 3-vector operations the contact geometry needs, on plain arrays, written in the
//! operation order of the rigid-body engine's vectors (glam), so results agree bit for bit.

pub(crate) fn add(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}

pub(crate) fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

pub(crate) fn scale(a: [f64; 3], s: f64) -> [f64; 3] {
    [a[0] * s, a[1] * s, a[2] * s]
}

pub(crate) fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    (a[0] * b[0]) + (a[1] * b[1]) + (a[2] * b[2])
}

pub(crate) fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - b[1] * a[2],
        a[2] * b[0] - b[2] * a[0],
        a[0] * b[1] - b[0] * a[1],
    ]
}

pub(crate) fn length(a: [f64; 3]) -> f64 {
    dot(a, a).sqrt()
}

pub(crate) fn normalize(a: [f64; 3]) -> [f64; 3] {
    scale(a, 1.0 / length(a))
}

/// A unit vector orthogonal to the unit vector `a` (Duff et al. 2017, "Building an orthonormal
/// basis, revisited").
pub(crate) fn orthonormal(a: [f64; 3]) -> [f64; 3] {
    let sign = a[2].signum();
    let k = -1.0 / (sign + a[2]);
    let b = a[0] * a[1] * k;
    [b, sign + a[1] * a[1] * k, -a[1]]
}
