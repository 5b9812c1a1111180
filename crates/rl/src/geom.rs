//! Small planar geometry helpers shared by observations, rewards and metrics.

use std::f32::consts::{PI, TAU};

/// Yaw (rotation about +z) of a unit quaternion `[x, y, z, w]`, rad in (-pi, pi].
#[inline]
pub fn yaw_of(q: [f32; 4]) -> f32 {
    let [x, y, z, w] = q;
    (2.0 * (w * z + x * y)).atan2(1.0 - 2.0 * (y * y + z * z))
}

/// Wrap an angle to [-pi, pi), rad.
#[inline]
pub fn wrap_angle(a: f32) -> f32 {
    (a + PI).rem_euclid(TAU) - PI
}

/// The quaternion `[x, y, z, w]` of a pure yaw.
#[inline]
pub fn quat_from_yaw(yaw: f32) -> [f32; 4] {
    let (s, c) = (0.5 * yaw).sin_cos();
    [0.0, 0.0, s, c]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn yaw_round_trips_through_the_quaternion() {
        for &y in &[-3.0f32, -1.0, 0.0, 0.5, 2.9] {
            assert!((yaw_of(quat_from_yaw(y)) - y).abs() < 1e-5);
        }
    }

    #[test]
    fn wrap_angle_folds_into_minus_pi_pi() {
        assert!((wrap_angle(3.0 * PI / 2.0) + PI / 2.0).abs() < 1e-5);
        assert!((wrap_angle(-3.0 * PI / 2.0) - PI / 2.0).abs() < 1e-5);
        assert!((wrap_angle(0.3) - 0.3).abs() < 1e-6);
    }
}
