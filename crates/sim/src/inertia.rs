//! Mass properties of rigid links, combined exactly (in f64) when fixed links are merged.

use crate::frames::{self, Frame, M3, V3};

/// Mass, centre of mass and inertia tensor about the centre of mass, all in one frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct MassProps {
    /// kg.
    pub mass: f64,
    /// Centre of mass, metres.
    pub com: V3,
    /// Inertia about `com`, kg m^2, axes of the frame.
    pub inertia: M3,
}

impl MassProps {
    pub const ZERO: MassProps = MassProps {
        mass: 0.0,
        com: [0.0; 3],
        inertia: [[0.0; 3]; 3],
    };

    /// A URDF `<inertial>`, expressed in its link's frame (the tensor is given in the
    /// frame of `<origin>`, so it is rotated into the link frame).
    pub fn from_urdf(inertial: &urdf_rs::Inertial) -> MassProps {
        let i = &inertial.inertia;
        let tensor = [
            [i.ixx, i.ixy, i.ixz],
            [i.ixy, i.iyy, i.iyz],
            [i.ixz, i.iyz, i.izz],
        ];
        let origin = Frame::from_urdf(&inertial.origin);
        MassProps {
            mass: inertial.mass.value,
            com: origin.pos,
            inertia: frames::rotate_tensor(&origin.rot, &tensor),
        }
    }

    /// The same body, described in the parent frame of `f`.
    pub fn transformed(&self, f: &Frame) -> MassProps {
        MassProps {
            mass: self.mass,
            com: f.point(self.com),
            inertia: frames::rotate_tensor(&f.rot, &self.inertia),
        }
    }

    /// Two bodies rigidly joined: masses add, the centre of mass is the mass-weighted mean and
    /// each tensor moves to the common centre by the parallel-axis theorem.
    pub fn combined(&self, other: &MassProps) -> MassProps {
        let mass = self.mass + other.mass;
        if mass <= 0.0 {
            return MassProps::ZERO;
        }
        let com = frames::scale(
            frames::add(
                frames::scale(self.com, self.mass),
                frames::scale(other.com, other.mass),
            ),
            1.0 / mass,
        );
        let mut inertia = [[0.0; 3]; 3];
        for part in [self, other] {
            let d = frames::sub(part.com, com);
            let d2 = frames::dot(d, d);
            for r in 0..3 {
                for c in 0..3 {
                    let shift = if r == c { d2 } else { 0.0 } - d[r] * d[c];
                    inertia[r][c] += part.inertia[r][c] + part.mass * shift;
                }
            }
        }
        MassProps { mass, com, inertia }
    }
}

/// Eigen-decomposition of a symmetric 3x3 matrix by cyclic Jacobi rotations: the eigenvalues
/// and a rotation matrix (det +1) whose columns are the matching unit eigenvectors, so that
/// `m = v * diag(values) * v^T`.
pub(crate) fn symmetric_eigen(m: &M3) -> (V3, M3) {
    let mut a = *m;
    let mut v = frames::IDENTITY3;
    for _sweep in 0..32 {
        let off = a[0][1].powi(2) + a[0][2].powi(2) + a[1][2].powi(2);
        let diag = a[0][0].powi(2) + a[1][1].powi(2) + a[2][2].powi(2);
        if off <= 1e-30 * diag.max(1e-300) {
            break;
        }
        for (p, q) in [(0, 1), (0, 2), (1, 2)] {
            if a[p][q] == 0.0 {
                continue;
            }
            // The rotation in the (p, q) plane that zeroes a[p][q].
            let theta = (a[q][q] - a[p][p]) / (2.0 * a[p][q]);
            let t = theta.signum() / (theta.abs() + (theta * theta + 1.0).sqrt());
            let t = if theta == 0.0 { 1.0 } else { t };
            let c = 1.0 / (t * t + 1.0).sqrt();
            let s = t * c;
            let mut rot = frames::IDENTITY3;
            rot[p][p] = c;
            rot[q][q] = c;
            rot[p][q] = s;
            rot[q][p] = -s;
            a = frames::mat_mul(&frames::transpose(&rot), &frames::mat_mul(&a, &rot));
            v = frames::mat_mul(&v, &rot);
        }
    }
    let det = v[0][0] * (v[1][1] * v[2][2] - v[1][2] * v[2][1])
        - v[0][1] * (v[1][0] * v[2][2] - v[1][2] * v[2][0])
        + v[0][2] * (v[1][0] * v[2][1] - v[1][1] * v[2][0]);
    if det < 0.0 {
        for row in v.iter_mut() {
            row[2] = -row[2];
        }
    }
    ([a[0][0], a[1][1], a[2][2]], v)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::frames::rpy_matrix;

    fn point(mass: f64, com: V3) -> MassProps {
        MassProps {
            mass,
            com,
            inertia: [[0.0; 3]; 3],
        }
    }

    #[test]
    fn two_point_masses_follow_the_parallel_axis_theorem() {
        let m = point(2.0, [0.5, 0.0, 0.0]).combined(&point(2.0, [-0.5, 0.0, 0.0]));
        assert_eq!(m.mass, 4.0);
        assert_eq!(m.com, [0.0; 3]);
        // I_yy = I_zz = sum m d^2 = 2 * 2 * 0.25; I_xx = 0.
        assert_eq!(
            m.inertia,
            [[0.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]
        );
    }

    #[test]
    fn off_centre_masses_give_products_of_inertia() {
        // A point mass at (1, 2, 0) and an equal one at the origin: com (0.5, 1, 0), each at
        // d = +-(0.5, 1, 0); I_xy = -sum m dx dy = -2 * 1 * 0.5 * 1.
        let m = point(1.0, [1.0, 2.0, 0.0]).combined(&point(1.0, [0.0; 3]));
        assert_eq!(m.com, [0.5, 1.0, 0.0]);
        assert!((m.inertia[0][1] + 1.0).abs() < 1e-15 && (m.inertia[1][0] + 1.0).abs() < 1e-15);
        assert!((m.inertia[2][2] - 2.5).abs() < 1e-15);
    }

    #[test]
    fn rotating_a_rod_swaps_its_axes() {
        let rod = MassProps {
            mass: 1.0,
            com: [0.0; 3],
            inertia: [[0.1, 0.0, 0.0], [0.0, 2.0, 0.0], [0.0, 0.0, 2.0]],
        };
        let yawed = rod.transformed(&Frame {
            rot: rpy_matrix([0.0, 0.0, std::f64::consts::FRAC_PI_2]),
            pos: [0.0, 0.0, 1.0],
        });
        assert!(
            (yawed.inertia[1][1] - 0.1).abs() < 1e-12 && (yawed.inertia[0][0] - 2.0).abs() < 1e-12
        );
        assert_eq!(yawed.com, [0.0, 0.0, 1.0]);
    }

    #[test]
    fn eigen_reconstructs_the_tensor() {
        // The Go2 base tensor, with its products of inertia.
        let m = [
            [0.02448, 0.00012166, 0.0014849],
            [0.00012166, 0.098077, -3.12e-05],
            [0.0014849, -3.12e-05, 0.107],
        ];
        let (values, v) = symmetric_eigen(&m);
        let mut diag = [[0.0; 3]; 3];
        for i in 0..3 {
            diag[i][i] = values[i];
        }
        let back = frames::rotate_tensor(&v, &diag);
        for r in 0..3 {
            for c in 0..3 {
                assert!((back[r][c] - m[r][c]).abs() < 1e-15, "{r} {c}");
            }
        }
        let vt_v = frames::mat_mul(&frames::transpose(&v), &v);
        for (r, row) in vt_v.iter().enumerate() {
            for (c, value) in row.iter().enumerate() {
                assert!((value - if r == c { 1.0 } else { 0.0 }).abs() < 1e-14);
            }
        }
    }
}
