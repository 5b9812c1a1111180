//! Triangle meshes of the terrain, for viewers and export (Wavefront OBJ).

use crate::geom::Prism;
use std::io::{self, Write};

/// A flat-shaded triangle mesh: one normal per vertex, triangles counter-clockwise seen from
/// outside. Metres, world frame, z up.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct TriMesh {
    /// Vertex positions, m.
    pub vertices: Vec<[f32; 3]>,
    /// Triangles as indices into `vertices`.
    pub indices: Vec<[u32; 3]>,
    /// Unit normal of each vertex (that of its face).
    pub normals: Vec<[f32; 3]>,
}

impl TriMesh {
    pub(crate) fn from_prisms(prisms: &[Prism]) -> TriMesh {
        let mut m = TriMesh::default();
        for p in prisms {
            let n = p.poly.len();
            let top: Vec<[f32; 3]> = p.poly.iter().map(|v| [v[0], v[1], p.z1]).collect();
            let bottom: Vec<[f32; 3]> = p.poly.iter().rev().map(|v| [v[0], v[1], p.z0]).collect();
            m.fan(&top, [0.0, 0.0, 1.0]);
            m.fan(&bottom, [0.0, 0.0, -1.0]);
            for i in 0..n {
                let (a, b) = (p.poly[i], p.poly[(i + 1) % n]);
                let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
                let len = dx.hypot(dy);
                let normal = [dy / len, -dx / len, 0.0];
                m.fan(
                    &[
                        [a[0], a[1], p.z0],
                        [b[0], b[1], p.z0],
                        [b[0], b[1], p.z1],
                        [a[0], a[1], p.z1],
                    ],
                    normal,
                );
            }
        }
        m
    }

    /// Add a convex planar polygon (counter-clockwise seen from outside) as a triangle fan.
    fn fan(&mut self, poly: &[[f32; 3]], normal: [f32; 3]) {
        let base = self.vertices.len() as u32;
        self.vertices.extend_from_slice(poly);
        self.normals.extend(std::iter::repeat_n(normal, poly.len()));
        self.indices
            .extend((1..poly.len() as u32 - 1).map(|i| [base, base + i, base + i + 1]));
    }

    /// Write as Wavefront OBJ (positions, normals, faces).
    pub fn write_obj(&self, mut w: impl Write) -> io::Result<()> {
        writeln!(
            w,
            "# stairdog terrain: {} vertices, {} triangles, metres, z up",
            self.vertices.len(),
            self.indices.len()
        )?;
        for v in &self.vertices {
            writeln!(w, "v {} {} {}", v[0], v[1], v[2])?;
        }
        for n in &self.normals {
            writeln!(w, "vn {} {} {}", n[0], n[1], n[2])?;
        }
        for t in &self.indices {
            let [a, b, c] = t.map(|i| i + 1);
            writeln!(w, "f {a}//{a} {b}//{b} {c}//{c}")?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::piece::Surface;

    #[test]
    fn a_box_gives_twelve_outward_triangles() {
        let m = TriMesh::from_prisms(&[Prism::aabb(
            [0.0, 1.0],
            [0.0, 2.0],
            [0.0, 0.5],
            Surface::Ground,
        )]);
        assert_eq!(m.indices.len(), 12);
        assert_eq!(m.vertices.len(), m.normals.len());
        for t in &m.indices {
            let [a, b, c] = t.map(|i| m.vertices[i as usize]);
            let (u, v) = (
                [b[0] - a[0], b[1] - a[1], b[2] - a[2]],
                [c[0] - a[0], c[1] - a[1], c[2] - a[2]],
            );
            let cross = [
                u[1] * v[2] - u[2] * v[1],
                u[2] * v[0] - u[0] * v[2],
                u[0] * v[1] - u[1] * v[0],
            ];
            let n = m.normals[t[0] as usize];
            assert!(
                cross[0] * n[0] + cross[1] * n[1] + cross[2] * n[2] > 0.0,
                "triangle {t:?} faces inwards"
            );
        }
    }
}
