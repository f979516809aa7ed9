//! Small maths shared by every layer.

/// 3-vector of f64 used for all geometry and velocities.
pub type Vec3 = nalgebra::Vector3<f64>;

/// Distance of `p` from the line through `a` and `b` (`a != b`).
pub fn line_distance(p: &Vec3, a: &Vec3, b: &Vec3) -> f64 {
    let (r, t) = (p - a, b - a);
    (r - t * (r.dot(&t) / t.norm_squared())).norm()
}

/// Bilinear interpolation in a panel: `s` chordwise (0 front, 1 back), `t` spanwise
/// (0 side a, 1 side b), corners `[front_a, front_b, back_b, back_a]`.
pub fn bilinear(c: &[Vec3; 4], s: f64, t: f64) -> Vec3 {
    c[0] * ((1.0 - s) * (1.0 - t))
        + c[1] * ((1.0 - s) * t)
        + c[2] * (s * t)
        + c[3] * (s * (1.0 - t))
}
