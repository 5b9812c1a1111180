//! Terrain colliders, built once from the terrain crate's pieces and shared by every world.

use std::sync::Arc;

use rapier3d::math::{Pose as RPose, Vector};
use rapier3d::prelude::{SharedShape, TriMeshFlags};
use stairdog_terrain::{ColliderPiece, PieceShape, Surface};

use crate::error::SimError;
use crate::frames::to_rapier;

/// The static colliders of one terrain. The parry shapes are reference counted: every world
/// that uses this terrain points at the same shapes instead of copying them.
#[derive(Clone)]
pub struct TerrainShapes {
    pieces: Vec<TerrainShape>,
}

/// One static collider: a shared shape, its world placement and its surface kind.
#[derive(Clone)]
pub(crate) struct TerrainShape {
    pub shape: SharedShape,
    pub pose: RPose,
    pub surface: Surface,
}

impl TerrainShapes {
    /// Builds the shapes. Fails, naming the piece, on a non-finite or degenerate piece (a box
    /// with a zero extent, a hull of coplanar points, a mesh index out of range...).
    pub fn new(pieces: &[ColliderPiece]) -> Result<Arc<Self>, SimError> {
        let pieces = pieces
            .iter()
            .enumerate()
            .map(|(index, p)| shape_of(p).map_err(|what| SimError::TerrainPiece { index, what }))
            .collect::<Result<_, _>>()?;
        Ok(Arc::new(TerrainShapes { pieces }))
    }

    /// Number of colliders.
    pub fn len(&self) -> usize {
        self.pieces.len()
    }

    /// Whether there is no collider at all (the robot would fall forever).
    pub fn is_empty(&self) -> bool {
        self.pieces.is_empty()
    }

    pub(crate) fn shapes(&self) -> &[TerrainShape] {
        &self.pieces
    }
}

fn shape_of(p: &ColliderPiece) -> Result<TerrainShape, String> {
    let finite = |v: &[f32]| v.iter().all(|x| x.is_finite());
    if !finite(&p.pose.translation) || !finite(&p.pose.rotation) {
        return Err("pose is not finite".into());
    }
    let norm = p.pose.rotation.iter().map(|v| v * v).sum::<f32>().sqrt();
    if (norm - 1.0).abs() > 1e-3 {
        return Err(format!("rotation is not a unit quaternion (norm {norm})"));
    }
    let mut pose = to_rapier(&p.pose);
    pose.rotation = pose.rotation.normalize();
    let shape = match &p.shape {
        PieceShape::Cuboid { half_extents } => {
            if !half_extents.iter().all(|h| h.is_finite() && *h > 0.0) {
                return Err(format!(
                    "cuboid half extents must be positive, got {half_extents:?}"
                ));
            }
            SharedShape::cuboid(half_extents[0], half_extents[1], half_extents[2])
        }
        PieceShape::ConvexHull { points } => {
            if points.len() < 4 || !points.iter().all(|q| finite(q)) {
                return Err("a convex hull needs at least 4 finite points".into());
            }
            let pts: Vec<Vector> = points.iter().map(|q| Vector::from(*q)).collect();
            let hull = SharedShape::convex_hull(&pts).ok_or("the hull points are degenerate")?;
            // Parry builds a flat hull from coplanar points; a collider needs a volume.
            if hull.mass_properties(1.0).mass() < 1e-9 {
                return Err("the hull points are coplanar (no volume)".into());
            }
            hull
        }
        PieceShape::TriMesh { vertices, indices } => {
            if indices.is_empty() || !vertices.iter().all(|q| finite(q)) {
                return Err(
                    "a triangle mesh needs finite vertices and at least one triangle".into(),
                );
            }
            if let Some(bad) = indices
                .iter()
                .flatten()
                .find(|i| **i as usize >= vertices.len())
            {
                return Err(format!(
                    "triangle index {bad} is out of range ({} vertices)",
                    vertices.len()
                ));
            }
            let verts = vertices.iter().map(|q| Vector::from(*q)).collect();
            // Internal-edge fixing stops feet from catching on the seams between triangles.
            SharedShape::trimesh_with_flags(
                verts,
                indices.clone(),
                TriMeshFlags::FIX_INTERNAL_EDGES,
            )
            .map_err(|e| format!("bad triangle mesh: {e}"))?
        }
    };
    Ok(TerrainShape {
        shape,
        pose,
        surface: p.surface,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use stairdog_terrain::Pose;

    fn cuboid(half_extents: [f32; 3]) -> ColliderPiece {
        ColliderPiece {
            shape: PieceShape::Cuboid { half_extents },
            pose: Pose::IDENTITY,
            surface: Surface::Ground,
        }
    }

    #[test]
    fn clones_share_the_shapes() {
        let t = TerrainShapes::new(&[cuboid([1.0, 1.0, 0.5])]).unwrap();
        let copy = (*t).clone();
        assert!(Arc::ptr_eq(
            &t.shapes()[0].shape.0,
            &copy.shapes()[0].shape.0
        ));
    }

    #[test]
    fn bad_pieces_are_named() {
        let err = TerrainShapes::new(&[cuboid([1.0, 1.0, 0.5]), cuboid([1.0, 0.0, 0.5])])
            .err()
            .unwrap();
        assert!(err.to_string().starts_with("terrain piece 1:"), "{err}");
        let flat = ColliderPiece {
            shape: PieceShape::ConvexHull {
                points: vec![
                    [0.0, 0.0, 0.0],
                    [1.0, 0.0, 0.0],
                    [0.0, 1.0, 0.0],
                    [1.0, 1.0, 0.0],
                ],
            },
            pose: Pose::IDENTITY,
            surface: Surface::Wall,
        };
        assert!(TerrainShapes::new(&[flat]).is_err());
        let mesh = ColliderPiece {
            shape: PieceShape::TriMesh {
                vertices: vec![[0.0; 3], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]],
                indices: vec![[0, 1, 3]],
            },
            pose: Pose::IDENTITY,
            surface: Surface::Ground,
        };
        assert!(
            TerrainShapes::new(&[mesh])
                .err()
                .unwrap()
                .to_string()
                .contains("out of range")
        );
    }
}
