//! `Terrain`: one generated terrain and its queries; `generate` builds it.

use crate::centerline::Centerline;
use crate::cfg::TerrainCfg;
use crate::error::TerrainError;
use crate::geom::Prism;
use crate::height::HeightGrid;
use crate::kind::TerrainKind;
use crate::mesh::TriMesh;
use crate::params::{Check, LevelSpec, ShapeParams, StairParams, resolve};
use crate::piece::{ColliderPiece, Surface};
use crate::sampling::{Goals, Sampling, Starts};
use crate::{lshaped, pyramid, spiral, straight};

/// The ground cuboid extends this far beyond `bounds` on every side, m.
pub const FLOOR_MARGIN_M: f32 = 10.0;

/// Thickness of the ground cuboid below the floor, m.
const FLOOR_THICKNESS_M: f32 = 1.0;

/// What a generator builds, before the floor, the bounds and the height grid are added.
pub(crate) struct Layout {
    pub prisms: Vec<Prism>,
    pub centerline: Centerline,
    pub starts: Starts,
    pub goals: Goals,
    /// More points `bounds` must hold (the pyramid's tile corners: a flat tile has no pieces).
    pub extent: Vec<[f32; 2]>,
}

/// One generated terrain: colliders, exact heights, centerline, start and goal sampling.
///
/// The public fields describe what was built; treat them as read-only (the height sampler is
/// built from the same geometry at generation and does not follow later edits).
#[derive(Clone, Debug)]
pub struct Terrain {
    /// The terrain type.
    pub kind: TerrainKind,
    /// The resolved parameters.
    pub params: StairParams,
    /// Static colliders: the ground cuboid first, then steps, landings and walls.
    pub pieces: Vec<ColliderPiece>,
    /// Height of the floor (top of the ground cuboid), returned outside `bounds`, m. Always 0.
    pub floor_height_m: f32,
    /// xy bounding box `[[xmin, ymin], [xmax, ymax]]` of everything above the floor, the
    /// centerline and the start region, m.
    pub bounds: [[f32; 2]; 2],
    prisms: Vec<Prism>,
    grid: HeightGrid,
    centerline: Centerline,
    pub(crate) sampling: Sampling,
    /// The highest walkable (ground) surface, m.
    pub(crate) walkable_top_m: f32,
}

/// Build one terrain. Deterministic in `(kind, spec, cfg, seed)`: the same arguments give the
/// same terrain, bit for bit. Fails with a [`TerrainError`] naming the parameter when a level
/// is out of range or a parameter invalid.
pub fn generate(
    kind: TerrainKind,
    spec: LevelSpec,
    cfg: &TerrainCfg,
    seed: u64,
) -> Result<Terrain, TerrainError> {
    check_shared(cfg)?;
    let params = resolve(kind, spec, cfg, seed)?;
    let top_landing_m = match params.shape {
        ShapeParams::Pyramid { .. } => None,
        ShapeParams::Straight { top_landing_m }
        | ShapeParams::LShaped { top_landing_m, .. }
        | ShapeParams::Spiral { top_landing_m, .. } => Some(top_landing_m),
    };
    if let Some(len) = top_landing_m
        && cfg.goal.end_margin_m >= len
    {
        return Err(TerrainError::invalid(
            "goal.end_margin_m",
            cfg.goal.end_margin_m,
            format!("must be shorter than the {kind} top landing ({len} m)"),
        ));
    }
    let layout = match kind {
        TerrainKind::Pyramid => pyramid::build(&params, cfg),
        TerrainKind::Straight => straight::build(&params, cfg),
        TerrainKind::LShaped => lshaped::build(&params, cfg),
        TerrainKind::Spiral => spiral::build(&params, cfg),
    };
    Ok(Terrain::assemble(kind, params, layout, cfg))
}

/// Checks of the parts of the config every kind uses.
fn check_shared(cfg: &TerrainCfg) -> Result<(), TerrainError> {
    let w = Check { path: "walls" };
    w.positive("thickness_m", cfg.walls.thickness_m)?;
    w.non_negative("height_m", cfg.walls.height_m)?;
    let s = Check { path: "spawn" };
    s.positive("approach_m", cfg.spawn.approach_m)?;
    s.range("train_distance_m", cfg.spawn.train_distance_m)?;
    s.non_negative("train_lateral_m", cfg.spawn.train_lateral_m)?;
    s.non_negative("train_heading_deg", cfg.spawn.train_heading_deg)?;
    s.non_negative("eval_distance_m", cfg.spawn.eval_distance_m)?;
    s.non_negative("eval_lateral_m", cfg.spawn.eval_lateral_m)?;
    s.non_negative("eval_heading_deg", cfg.spawn.eval_heading_deg)?;
    let g = Check { path: "goal" };
    g.range("s_frac", cfg.goal.s_frac)?;
    g.unit("s_frac", cfg.goal.s_frac[1])?;
    g.non_negative("lateral_m", cfg.goal.lateral_m)?;
    g.non_negative("end_margin_m", cfg.goal.end_margin_m)?;
    g.non_negative("edge_margin_m", cfg.goal.edge_margin_m)?;
    let p = Check { path: "pyramid" };
    p.non_negative("spawn_jitter_m", cfg.pyramid.spawn_jitter_m)?;
    p.range("goal_radius_m", cfg.pyramid.goal_radius_m)
}

impl Terrain {
    fn assemble(
        kind: TerrainKind,
        params: StairParams,
        layout: Layout,
        cfg: &TerrainCfg,
    ) -> Terrain {
        let floor = 0.0f32;
        let mut b = [[f32::INFINITY; 2], [f32::NEG_INFINITY; 2]];
        let mut grow = |p: [f32; 2]| {
            for k in 0..2 {
                b[0][k] = b[0][k].min(p[k]);
                b[1][k] = b[1][k].max(p[k]);
            }
        };
        for pr in &layout.prisms {
            let bb = pr.bbox();
            grow(bb[0]);
            grow(bb[1]);
        }
        for p in layout.centerline.points() {
            grow([p[0], p[1]]);
        }
        for &p in &layout.extent {
            grow(p);
        }
        if layout.starts == Starts::Entry {
            let s = &cfg.spawn;
            let back = s.train_distance_m[1].max(s.eval_distance_m);
            let side = s.train_lateral_m.max(s.eval_lateral_m);
            grow([-back, -side]);
            grow([-back, side]);
        }
        let bounds = b;
        let grid = HeightGrid::new(&layout.prisms, bounds, floor);
        let walkable_top_m = layout
            .prisms
            .iter()
            .filter(|p| p.surface == Surface::Ground)
            .map(|p| p.z1)
            .fold(floor, f32::max);
        let ground = Prism::aabb(
            [bounds[0][0] - FLOOR_MARGIN_M, bounds[1][0] + FLOOR_MARGIN_M],
            [bounds[0][1] - FLOOR_MARGIN_M, bounds[1][1] + FLOOR_MARGIN_M],
            [floor - FLOOR_THICKNESS_M, floor],
            Surface::Ground,
        );
        let mut prisms = Vec::with_capacity(layout.prisms.len() + 1);
        prisms.push(ground);
        prisms.extend(layout.prisms);
        Terrain {
            kind,
            params,
            pieces: prisms.iter().map(Prism::to_piece).collect(),
            floor_height_m: floor,
            bounds,
            prisms,
            grid,
            centerline: layout.centerline,
            sampling: Sampling {
                starts: layout.starts,
                goals: layout.goals,
                spawn: cfg.spawn.clone(),
                goal: cfg.goal.clone(),
            },
            walkable_top_m,
        }
    }

    /// Height of the top surface at `(x, y)`, m: the top of the highest piece there (walls
    /// included), exact at step edges, where the higher side wins; the floor outside `bounds`.
    /// A grid lookup and a few comparisons; no allocation.
    #[inline]
    pub fn height_at(&self, x: f32, y: f32) -> f32 {
        self.grid.height_at(x, y)
    }

    /// The stair centerline.
    pub fn centerline(&self) -> &Centerline {
        &self.centerline
    }

    /// A triangle mesh of all pieces (flat-shaded: every face has its own vertices).
    pub fn mesh(&self) -> TriMesh {
        TriMesh::from_prisms(&self.prisms)
    }

    /// Index into `pieces` of the highest piece whose footprint holds `(x, y)` (the floor
    /// piece, 0, inside its extent). A linear scan, for tools and tests; use `height_at` in
    /// loops.
    pub fn top_piece_at(&self, x: f32, y: f32) -> Option<usize> {
        let mut best: Option<usize> = None;
        for (i, p) in self.prisms.iter().enumerate() {
            if p.contains(x, y) && best.is_none_or(|b| p.z1 > self.prisms[b].z1) {
                best = Some(i);
            }
        }
        best
    }

    /// The highest walkable (ground, not wall) surface, m.
    pub fn walkable_top_m(&self) -> f32 {
        self.walkable_top_m
    }

    /// Bytes held by the height sampler.
    pub fn height_grid_bytes(&self) -> usize {
        self.grid.memory_bytes()
    }
}
