//! Vertical prisms: the one solid every generator builds (a convex polygon in xy extruded from
//! `z0` to `z1`). Boxes become `Cuboid` pieces, everything else `ConvexHull` pieces; the height
//! sampler and the mesh are built from the same polygons, so all three agree.

use crate::piece::{ColliderPiece, PieceShape, Pose, Surface};

/// A convex polygon (counter-clockwise, world xy, metres) extruded vertically.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Prism {
    /// Vertices, counter-clockwise seen from above.
    pub poly: Vec<[f32; 2]>,
    /// Bottom, m.
    pub z0: f32,
    /// Top, m.
    pub z1: f32,
    /// Ground or wall.
    pub surface: Surface,
    /// Set when the prism is a box: centre, half extents and yaw, for a `Cuboid` piece.
    pub rect: Option<Rect>,
}

/// A box footprint: centre, half extents along its own axes, and yaw about +z.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Rect {
    pub center: [f32; 2],
    pub half: [f32; 2],
    pub yaw: f32,
}

impl Prism {
    /// An axis-aligned box `[x0, x1] x [y0, y1] x [z0, z1]`; its corners are exactly the given
    /// coordinates, so boxes that share a coordinate share a face bit for bit.
    pub fn aabb(x: [f32; 2], y: [f32; 2], z: [f32; 2], surface: Surface) -> Prism {
        debug_assert!(
            x[0] < x[1] && y[0] < y[1] && z[0] < z[1],
            "empty box {x:?} {y:?} {z:?}"
        );
        let rect = Rect {
            center: [0.5 * (x[0] + x[1]), 0.5 * (y[0] + y[1])],
            half: [0.5 * (x[1] - x[0]), 0.5 * (y[1] - y[0])],
            yaw: 0.0,
        };
        Prism {
            poly: vec![[x[0], y[0]], [x[1], y[0]], [x[1], y[1]], [x[0], y[1]]],
            z0: z[0],
            z1: z[1],
            surface,
            rect: Some(rect),
        }
    }

    /// A box of half extents `half` centred at `center`, turned by `yaw` about +z.
    pub fn rotated_box(
        center: [f32; 2],
        half: [f32; 2],
        yaw: f32,
        z: [f32; 2],
        surface: Surface,
    ) -> Prism {
        let (s, c) = yaw.sin_cos();
        let corner = |a: f32, b: f32| {
            [
                center[0] + c * a * half[0] - s * b * half[1],
                center[1] + s * a * half[0] + c * b * half[1],
            ]
        };
        let poly = vec![
            corner(-1.0, -1.0),
            corner(1.0, -1.0),
            corner(1.0, 1.0),
            corner(-1.0, 1.0),
        ];
        Prism {
            poly,
            z0: z[0],
            z1: z[1],
            surface,
            rect: Some(Rect { center, half, yaw }),
        }
    }

    /// The convex polygon `poly` (counter-clockwise) extruded from `z[0]` to `z[1]`.
    pub fn polygon(poly: Vec<[f32; 2]>, z: [f32; 2], surface: Surface) -> Prism {
        debug_assert!(
            signed_area(&poly) > 0.0,
            "polygon is not counter-clockwise: {poly:?}"
        );
        Prism {
            poly,
            z0: z[0],
            z1: z[1],
            surface,
            rect: None,
        }
    }

    /// The mirror image across the x axis (`y -> -y`), still counter-clockwise.
    pub fn mirror_y(&self) -> Prism {
        let mut poly: Vec<[f32; 2]> = self.poly.iter().map(|p| [p[0], -p[1]]).collect();
        // Reversing keeps the order counter-clockwise, and an `aabb` box still starts at its
        // (min x, min y) corner.
        poly.reverse();
        let rect = self.rect.map(|r| Rect {
            center: [r.center[0], -r.center[1]],
            half: r.half,
            yaw: -r.yaw,
        });
        Prism {
            poly,
            z0: self.z0,
            z1: self.z1,
            surface: self.surface,
            rect,
        }
    }

    /// The xy bounding box `[[xmin, ymin], [xmax, ymax]]`.
    pub fn bbox(&self) -> [[f32; 2]; 2] {
        let mut b = [[f32::INFINITY; 2], [f32::NEG_INFINITY; 2]];
        for p in &self.poly {
            for k in 0..2 {
                b[0][k] = b[0][k].min(p[k]);
                b[1][k] = b[1][k].max(p[k]);
            }
        }
        b
    }

    /// Edge half-planes `[a, b, c]`: a point is inside (or on the boundary) iff
    /// `a x + b y <= c` for all of them. `(a, b)` is the unit outward normal and `c` is taken at
    /// the edge midpoint, so the two prisms sharing an edge get exactly opposite half-planes and
    /// no point falls between them; axis-aligned edges get `(±1, 0)` / `(0, ±1)` and `c` equal to
    /// the edge coordinate, exactly.
    pub fn half_planes(&self) -> Vec<[f32; 3]> {
        let n = self.poly.len();
        (0..n)
            .map(|i| {
                let (p, q) = (self.poly[i], self.poly[(i + 1) % n]);
                let (dx, dy) = (q[0] - p[0], q[1] - p[1]);
                let len = dx.hypot(dy);
                let (a, b) = (dy / len, -dx / len);
                let m = [(p[0] + q[0]) * 0.5, (p[1] + q[1]) * 0.5];
                [a, b, a * m[0] + b * m[1]]
            })
            .collect()
    }

    /// Whether `(x, y)` is inside the footprint or on its boundary.
    pub fn contains(&self, x: f32, y: f32) -> bool {
        self.half_planes()
            .iter()
            .all(|h| h[0] * x + h[1] * y <= h[2])
    }

    /// The collider piece for the simulator.
    pub fn to_piece(&self) -> ColliderPiece {
        let zc = 0.5 * (self.z0 + self.z1);
        let hz = 0.5 * (self.z1 - self.z0);
        let (shape, pose) = match self.rect {
            Some(r) => (
                PieceShape::Cuboid {
                    half_extents: [r.half[0], r.half[1], hz],
                },
                Pose::from_translation_yaw([r.center[0], r.center[1], zc], r.yaw),
            ),
            None => {
                // World xy as is (no recentring), so neighbouring hulls keep their shared
                // corners bit for bit in the simulator too.
                let mut points = Vec::with_capacity(2 * self.poly.len());
                for z in [self.z0, self.z1] {
                    points.extend(self.poly.iter().map(|p| [p[0], p[1], z - zc]));
                }
                (
                    PieceShape::ConvexHull { points },
                    Pose::from_translation([0.0, 0.0, zc]),
                )
            }
        };
        ColliderPiece {
            shape,
            pose,
            surface: self.surface,
        }
    }
}

/// The signed area of a polygon (positive when counter-clockwise), m^2.
pub(crate) fn signed_area(poly: &[[f32; 2]]) -> f32 {
    let n = poly.len();
    0.5 * (0..n)
        .map(|i| poly[i][0] * poly[(i + 1) % n][1] - poly[(i + 1) % n][0] * poly[i][1])
        .sum::<f32>()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn boxes_sharing_a_face_leave_no_point_outside_both() {
        let a = Prism::aabb([0.0, 0.3], [-0.7, 0.7], [0.0, 0.1], Surface::Ground);
        let b = Prism::aabb([0.3, 0.6], [-0.7, 0.7], [0.0, 0.2], Surface::Ground);
        for x in [0.3f32, 0.3 + f32::EPSILON, 0.3 - f32::EPSILON / 2.0] {
            assert!(a.contains(x, 0.1) || b.contains(x, 0.1), "{x}");
        }
        assert!(a.contains(0.3, 0.0) && b.contains(0.3, 0.0));
    }

    #[test]
    fn shared_slanted_edges_get_opposite_half_planes() {
        let (p, q) = ([0.1f32, 0.2], [0.9f32, 1.37]);
        let a = Prism::polygon(vec![[0.0, 1.0], [0.1, 0.2], q], [0.0, 1.0], Surface::Ground);
        let b = Prism::polygon(vec![p, [1.0, 0.0], q], [0.0, 1.0], Surface::Ground);
        let ha = a.half_planes()[1];
        let hb = b.half_planes()[2];
        assert_eq!([ha[0], ha[1], ha[2]], [-hb[0], -hb[1], -hb[2]]);
    }

    #[test]
    fn mirror_keeps_boxes_counter_clockwise_and_in_place() {
        let a = Prism::aabb([0.0, 1.0], [0.5, 2.0], [0.0, 1.0], Surface::Wall);
        let m = a.mirror_y();
        assert_eq!(
            m,
            Prism::aabb([0.0, 1.0], [-2.0, -0.5], [0.0, 1.0], Surface::Wall)
        );
        let r =
            Prism::rotated_box([1.0, 1.0], [0.5, 0.1], 0.3, [0.0, 1.0], Surface::Wall).mirror_y();
        assert!(signed_area(&r.poly) > 0.0);
        assert!(r.contains(1.0, -1.0));
    }
}
