//! Rigid frames in double precision, for building the model from URDF numbers, and the
//! conversions between the project's [`Pose`], Rapier's pose and plain arrays.
//!
//! Fixed links are merged in f64 so the combined mass properties carry no rounding beyond the
//! final cast to f32. The math is a few 3x3 helpers: the f64 types of glam are not enabled in
//! Rapier's build of it.

use rapier3d::math::{Pose as RPose, Rotation, Vector};
use stairdog_terrain::Pose;

/// A 3-vector.
pub(crate) type V3 = [f64; 3];
/// A 3x3 matrix, row-major (`m[row][col]`).
pub(crate) type M3 = [[f64; 3]; 3];

pub(crate) const IDENTITY3: M3 = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];

pub(crate) fn add(a: V3, b: V3) -> V3 {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}

pub(crate) fn sub(a: V3, b: V3) -> V3 {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

pub(crate) fn scale(a: V3, s: f64) -> V3 {
    [a[0] * s, a[1] * s, a[2] * s]
}

pub(crate) fn dot(a: V3, b: V3) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

pub(crate) fn mat_vec(m: &M3, v: V3) -> V3 {
    [dot(m[0], v), dot(m[1], v), dot(m[2], v)]
}

pub(crate) fn transpose(m: &M3) -> M3 {
    let mut t = [[0.0; 3]; 3];
    for (r, row) in m.iter().enumerate() {
        for (c, v) in row.iter().enumerate() {
            t[c][r] = *v;
        }
    }
    t
}

pub(crate) fn mat_mul(a: &M3, b: &M3) -> M3 {
    let mut p = [[0.0; 3]; 3];
    for (r, row) in p.iter_mut().enumerate() {
        for (c, v) in row.iter_mut().enumerate() {
            *v = (0..3).map(|k| a[r][k] * b[k][c]).sum();
        }
    }
    p
}

/// `R * M * R^T`: a tensor expressed in a frame rotated by `R`.
pub(crate) fn rotate_tensor(r: &M3, m: &M3) -> M3 {
    mat_mul(&mat_mul(r, m), &transpose(r))
}

/// The URDF rotation of `rpy`: roll about x, then pitch about y, then yaw about z, all about
/// the fixed axes, i.e. `Rz(yaw) * Ry(pitch) * Rx(roll)`.
pub(crate) fn rpy_matrix(rpy: V3) -> M3 {
    let (sr, cr) = rpy[0].sin_cos();
    let (sp, cp) = rpy[1].sin_cos();
    let (sy, cy) = rpy[2].sin_cos();
    let rx = [[1.0, 0.0, 0.0], [0.0, cr, -sr], [0.0, sr, cr]];
    let ry = [[cp, 0.0, sp], [0.0, 1.0, 0.0], [-sp, 0.0, cp]];
    let rz = [[cy, -sy, 0.0], [sy, cy, 0.0], [0.0, 0.0, 1.0]];
    mat_mul(&rz, &mat_mul(&ry, &rx))
}

/// The unit quaternion `[x, y, z, w]` (w >= 0) of a rotation matrix (Shepperd's method).
pub(crate) fn quat_from_matrix(m: &M3) -> [f64; 4] {
    let trace = m[0][0] + m[1][1] + m[2][2];
    let q = if trace > 0.0 {
        let s = 2.0 * (trace + 1.0).sqrt();
        [
            (m[2][1] - m[1][2]) / s,
            (m[0][2] - m[2][0]) / s,
            (m[1][0] - m[0][1]) / s,
            0.25 * s,
        ]
    } else if m[0][0] > m[1][1] && m[0][0] > m[2][2] {
        let s = 2.0 * (1.0 + m[0][0] - m[1][1] - m[2][2]).sqrt();
        [
            0.25 * s,
            (m[0][1] + m[1][0]) / s,
            (m[0][2] + m[2][0]) / s,
            (m[2][1] - m[1][2]) / s,
        ]
    } else if m[1][1] > m[2][2] {
        let s = 2.0 * (1.0 + m[1][1] - m[0][0] - m[2][2]).sqrt();
        [
            (m[0][1] + m[1][0]) / s,
            0.25 * s,
            (m[1][2] + m[2][1]) / s,
            (m[0][2] - m[2][0]) / s,
        ]
    } else {
        let s = 2.0 * (1.0 + m[2][2] - m[0][0] - m[1][1]).sqrt();
        [
            (m[0][2] + m[2][0]) / s,
            (m[1][2] + m[2][1]) / s,
            0.25 * s,
            (m[1][0] - m[0][1]) / s,
        ]
    };
    let n = q.iter().map(|v| v * v).sum::<f64>().sqrt();
    let sign = if q[3] < 0.0 { -1.0 } else { 1.0 };
    q.map(|v| sign * v / n)
}

/// A rigid placement: `x_parent = rot * x_child + pos`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Frame {
    pub rot: M3,
    pub pos: V3,
}

impl Frame {
    pub const IDENTITY: Frame = Frame {
        rot: IDENTITY3,
        pos: [0.0; 3],
    };

    /// The placement written by a URDF `<origin xyz rpy>`.
    pub fn from_urdf(p: &urdf_rs::Pose) -> Frame {
        Frame {
            rot: rpy_matrix(p.rpy.0),
            pos: p.xyz.0,
        }
    }

    /// `self * child`: the placement of `child`'s frame in `self`'s parent frame.
    pub fn then(&self, child: &Frame) -> Frame {
        Frame {
            rot: mat_mul(&self.rot, &child.rot),
            pos: self.point(child.pos),
        }
    }

    /// A point of the child frame, expressed in the parent frame.
    pub fn point(&self, p: V3) -> V3 {
        add(mat_vec(&self.rot, p), self.pos)
    }

    /// The same placement as the project's f32 pose.
    pub fn to_pose(self) -> Pose {
        let q = quat_from_matrix(&self.rot);
        Pose {
            translation: self.pos.map(|v| v as f32),
            rotation: q.map(|v| v as f32),
        }
    }
}

/// The project's pose as a Rapier pose.
pub(crate) fn to_rapier(p: &Pose) -> RPose {
    let [x, y, z, w] = p.rotation;
    RPose::from_parts(Vector::from(p.translation), Rotation::from_xyzw(x, y, z, w))
}

/// A Rapier pose as the project's pose.
pub(crate) fn from_rapier(p: &RPose) -> Pose {
    Pose {
        translation: p.translation.into(),
        rotation: p.rotation.to_array(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: V3, b: V3) -> bool {
        (0..3).all(|i| (a[i] - b[i]).abs() < 1e-12)
    }

    #[test]
    fn rpy_follows_the_urdf_convention() {
        let half_pi = std::f64::consts::FRAC_PI_2;
        // Pitch +90 deg about y turns the x axis onto -z (how the thigh box hangs down).
        assert!(close(
            mat_vec(&rpy_matrix([0.0, half_pi, 0.0]), [1.0, 0.0, 0.0]),
            [0.0, 0.0, -1.0]
        ));
        // Roll +90 deg about x turns z onto -y (how the hip cylinders lie along y).
        assert!(close(
            mat_vec(&rpy_matrix([half_pi, 0.0, 0.0]), [0.0, 0.0, 1.0]),
            [0.0, -1.0, 0.0]
        ));
        // Fixed axes: roll first, then yaw. x -> (roll) x -> (yaw 90) y.
        assert!(close(
            mat_vec(&rpy_matrix([half_pi, 0.0, half_pi]), [1.0, 0.0, 0.0]),
            [0.0, 1.0, 0.0]
        ));
    }

    #[test]
    fn quaternion_round_trips_through_rapier() {
        let m = rpy_matrix([0.3, -1.1, 2.5]);
        let pose = Frame {
            rot: m,
            pos: [1.0, 2.0, 3.0],
        }
        .to_pose();
        let r = to_rapier(&pose);
        let v = r.rotation * Vector::new(0.2, -0.7, 0.4);
        let expect = mat_vec(&m, [0.2, -0.7, 0.4]);
        for i in 0..3 {
            assert!((v[i] as f64 - expect[i]).abs() < 1e-6);
        }
        assert_eq!(from_rapier(&r), pose);
    }

    #[test]
    fn frames_compose_parent_first() {
        let a = Frame {
            rot: rpy_matrix([0.0, 0.0, std::f64::consts::FRAC_PI_2]),
            pos: [1.0, 0.0, 0.0],
        };
        let b = Frame {
            rot: IDENTITY3,
            pos: [1.0, 0.0, 0.0],
        };
        // b's origin, 1 m along a's x (which points along world y), from a's origin at x = 1.
        assert!(close(a.then(&b).pos, [1.0, 1.0, 0.0]));
    }
}
