//! Helpers shared by the behaviour tests: every terrain the default config can build, and a
//! reference top-surface height computed from the collider pieces alone (what the simulator
//! gets), independent of the crate's height sampler.
#![allow(dead_code)]

use stairdog_terrain::{
    ColliderPiece, LevelSpec, PieceShape, Surface, Terrain, TerrainCfg, TerrainKind, generate,
};

/// Seeds used for every level; together they give both turn sides and both pyramid senses.
pub const SEEDS: [u64; 3] = [0, 1, 2];

/// Every level spec of a kind under the default config: 10 training, 6 test.
pub fn specs() -> Vec<LevelSpec> {
    let cfg = TerrainCfg::default();
    (0..cfg.train_levels)
        .map(|level| LevelSpec::Train { level })
        .chain((0..6).map(|level| LevelSpec::Test { level }))
        .collect()
}

/// Every terrain of `kinds` at every level and seed.
pub fn terrains(kinds: &[TerrainKind]) -> Vec<Terrain> {
    let cfg = TerrainCfg::default();
    let mut out = Vec::new();
    for &k in kinds {
        for spec in specs() {
            for seed in SEEDS {
                out.push(
                    generate(k, spec, &cfg, seed)
                        .unwrap_or_else(|e| panic!("{k} {spec:?} seed {seed}: {e}")),
                );
            }
        }
    }
    out
}

/// The footprint of a piece as a counter-clockwise polygon in world xy, with its top z.
/// Pieces are vertical prisms turned only about z; this asserts it.
pub fn footprint(p: &ColliderPiece) -> (Vec<[f32; 2]>, f32) {
    let [qx, qy, qz, qw] = p.pose.rotation;
    assert!(
        qx == 0.0 && qy == 0.0,
        "piece tilted out of the horizontal: {:?}",
        p.pose
    );
    let yaw = 2.0 * qz.atan2(qw);
    let (s, c) = yaw.sin_cos();
    let t = p.pose.translation;
    let world = |l: [f32; 3]| {
        [
            t[0] + c * l[0] - s * l[1],
            t[1] + s * l[0] + c * l[1],
            t[2] + l[2],
        ]
    };
    match &p.shape {
        PieceShape::Cuboid { half_extents: h } => {
            let poly = [[-1.0, -1.0], [1.0, -1.0], [1.0, 1.0], [-1.0, 1.0]].map(|[a, b]| {
                let w = world([a * h[0], b * h[1], 0.0]);
                [w[0], w[1]]
            });
            (poly.to_vec(), t[2] + h[2])
        }
        PieceShape::ConvexHull { points } => {
            let pts: Vec<[f32; 3]> = points.iter().map(|&l| world(l)).collect();
            let top = pts.iter().map(|p| p[2]).fold(f32::NEG_INFINITY, f32::max);
            let bottom = pts.iter().map(|p| p[2]).fold(f32::INFINITY, f32::min);
            let upper: Vec<[f32; 2]> = pts
                .iter()
                .filter(|p| p[2] == top)
                .map(|p| [p[0], p[1]])
                .collect();
            let lower: Vec<[f32; 2]> = pts
                .iter()
                .filter(|p| p[2] == bottom)
                .map(|p| [p[0], p[1]])
                .collect();
            assert_eq!(
                upper.len() + lower.len(),
                pts.len(),
                "hull is not a flat-topped prism"
            );
            assert_eq!(upper, lower, "hull is not vertical");
            // Order counter-clockwise around the centroid.
            let n = upper.len() as f32;
            let cx = upper.iter().map(|p| p[0]).sum::<f32>() / n;
            let cy = upper.iter().map(|p| p[1]).sum::<f32>() / n;
            let mut poly = upper.clone();
            poly.sort_by(|a, b| {
                (a[1] - cy)
                    .atan2(a[0] - cx)
                    .total_cmp(&(b[1] - cy).atan2(b[0] - cx))
            });
            (poly, top)
        }
        PieceShape::TriMesh { .. } => panic!("generators build no trimesh pieces"),
    }
}

/// Signed distance from `(x, y)` to the boundary of a convex CCW polygon: positive inside.
pub fn inside_distance(poly: &[[f32; 2]], x: f32, y: f32) -> f32 {
    let n = poly.len();
    (0..n)
        .map(|i| {
            let (p, q) = (poly[i], poly[(i + 1) % n]);
            let (dx, dy) = (q[0] - p[0], q[1] - p[1]);
            let len = dx.hypot(dy);
            // Distance to the left of edge p -> q (the inside of a CCW polygon).
            ((x - p[0]) * -dy + (y - p[1]) * dx) / len
        })
        .fold(f32::INFINITY, f32::min)
}

/// The footprints of all pieces of a terrain.
pub struct Reference {
    pub pieces: Vec<(Vec<[f32; 2]>, f32, Surface)>,
}

impl Reference {
    pub fn new(t: &Terrain) -> Reference {
        Reference {
            pieces: t
                .pieces
                .iter()
                .map(|p| {
                    let (poly, top) = footprint(p);
                    (poly, top, p.surface)
                })
                .collect(),
        }
    }

    /// The top of the highest piece holding `(x, y)` at least `margin` inside its footprint,
    /// or `None` when `(x, y)` is within `margin` of some piece's edge (ambiguous).
    pub fn height(&self, x: f32, y: f32, margin: f32) -> Option<f32> {
        let mut best = f32::NEG_INFINITY;
        for (poly, top, _) in &self.pieces {
            let d = inside_distance(poly, x, y);
            if d.abs() < margin {
                return None;
            }
            if d > 0.0 {
                best = best.max(*top);
            }
        }
        Some(best)
    }

    /// The surface of the highest piece containing `(x, y)`.
    pub fn surface(&self, x: f32, y: f32) -> Option<Surface> {
        let mut best: Option<(f32, Surface)> = None;
        for (poly, top, s) in &self.pieces {
            if inside_distance(poly, x, y) >= 0.0 && best.is_none_or(|b| *top > b.0) {
                best = Some((*top, *s));
            }
        }
        best.map(|b| b.1)
    }
}

/// A seeded generator for test points.
pub fn rng(seed: u64) -> rand_chacha::ChaCha8Rng {
    <rand_chacha::ChaCha8Rng as rand::SeedableRng>::seed_from_u64(seed)
}
