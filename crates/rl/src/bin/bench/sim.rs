//! `bench sim`: physics steps per second of a `WorldBatch`.

use std::error::Error;
use std::time::Instant;

use clap::{Args, ValueEnum};
use stairdog_sim::fixtures::{self, Gait, TestStairs};
use stairdog_sim::{
    NUM_JOINTS, ResetState, RobotModel, SimCfg, StepStatus, TerrainShapes, WorldBatch,
};

#[derive(Args)]
pub struct SimArgs {
    /// Number of worlds.
    #[arg(long, default_value_t = 256)]
    worlds: usize,
    /// Threads of the batch's pool (default: all cores).
    #[arg(long)]
    threads: Option<usize>,
    /// Terrain: flat ground, or the 10-step test staircase (0.10 m x 0.30 m) with the robots
    /// starting on it.
    #[arg(long, value_enum, default_value_t = Terrain::Stairs)]
    terrain: Terrain,
    /// Gait (default: trot on flat ground, march on the stairs).
    #[arg(long, value_enum)]
    gait: Option<GaitArg>,
    /// Timed control steps.
    #[arg(long, default_value_t = 200)]
    steps: usize,
    /// Untimed control steps before timing (landing, warm caches).
    #[arg(long, default_value_t = 25)]
    warmup: usize,
    /// Print one JSON object instead of a table.
    #[arg(long)]
    json: bool,
}

#[derive(Clone, Copy, PartialEq, Eq, ValueEnum)]
enum Terrain {
    Flat,
    Stairs,
}

#[derive(Clone, Copy, ValueEnum)]
enum GaitArg {
    Stand,
    Trot,
    March,
}

pub fn run(args: &SimArgs) -> Result<(), Box<dyn Error>> {
    let threads = args
        .threads
        .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()));
    let gait = match (args.gait, args.terrain) {
        (Some(GaitArg::Stand), _) => Gait::Stand,
        (Some(GaitArg::Trot), _) | (None, Terrain::Flat) => Gait::Trot,
        (Some(GaitArg::March), _) | (None, Terrain::Stairs) => Gait::March,
    };
    let model = RobotModel::go2()?;
    let cfg = SimCfg::default();
    let stairs = TestStairs::default();
    let shapes = match args.terrain {
        Terrain::Flat => TerrainShapes::new(&fixtures::flat_ground())?,
        Terrain::Stairs => TerrainShapes::new(&stairs.pieces())?,
    };
    let height = |x: f32, y: f32| {
        if args.terrain == Terrain::Stairs {
            stairs.height_at(x, y)
        } else {
            0.0
        }
    };

    let rss_before = rss_bytes();
    let mut batch = WorldBatch::new(model.clone(), &cfg, args.worlds, threads)?;
    batch.set_terrain_all(&shapes);
    let reset_start = Instant::now();
    for i in 0..args.worlds {
        let s = start_state(&model, args.terrain, i);
        let s = fixtures::place_feet(&mut batch.worlds_mut()[i], s, height, 0.005);
        batch.reset(i, &s);
    }
    // Two resets per world above (placing, then the real one).
    let reset_us = reset_start.elapsed().as_secs_f64() * 1e6 / (2 * args.worlds.max(1)) as f64;

    let mut targets = vec![0.0f32; NUM_JOINTS * args.worlds];
    let mut control_step = |batch: &mut WorldBatch, k: usize| {
        for (i, q) in targets.chunks_exact_mut(NUM_JOINTS).enumerate() {
            // Each world on its own phase, so contacts change at different times.
            let t = k as f32 * cfg.control_dt_s() + 0.037 * i as f32;
            q.copy_from_slice(&gait.targets(&model, t));
        }
        batch
            .step(&targets)
            .iter()
            .filter(|s| **s == StepStatus::NonFinite)
            .count()
    };
    for k in 0..args.warmup {
        control_step(&mut batch, k);
    }
    let rss_per_world_kib =
        (rss_bytes().saturating_sub(rss_before)) as f64 / 1024.0 / args.worlds.max(1) as f64;
    let timer = Instant::now();
    let mut non_finite = 0;
    for k in args.warmup..args.warmup + args.steps {
        non_finite += control_step(&mut batch, k);
    }
    let secs = timer.elapsed().as_secs_f64();

    let control = (args.worlds * args.steps) as f64 / secs;
    let physics = control * cfg.decimation as f64;
    let fallen = batch
        .states()
        .filter(|s| {
            s.contact.base
                || s.contact.head
                || s.base_pos[2] - height(s.base_pos[0], s.base_pos[1]) < 0.15
        })
        .count();
    let terrain = match args.terrain {
        Terrain::Flat => "flat",
        Terrain::Stairs => "stairs",
    };
    let gait_name = format!("{gait:?}").to_lowercase();
    if args.json {
        let report = serde_json::json!({
            "worlds": args.worlds,
            "threads": threads,
            "terrain": terrain,
            "gait": gait_name,
            "control_steps": args.steps,
            "seconds": secs,
            "physics_steps_per_s": physics,
            "control_steps_per_s": control,
            "physics_steps_per_s_per_thread": physics / threads as f64,
            "us_per_physics_step": 1e6 * threads as f64 / physics,
            "reset_us": reset_us,
            "rss_per_world_kib": rss_per_world_kib,
            "non_finite_steps": non_finite,
            "fallen": fallen,
        });
        println!("{report}");
    } else {
        println!(
            "bench sim: {} worlds, {threads} threads, {terrain}, {gait_name}, {} control steps in {secs:.2} s",
            args.worlds, args.steps
        );
        println!("{:<34} {:>12} {:>12}", "", "total", "per thread");
        println!(
            "{:<34} {:>12.0} {:>12.0}",
            "physics steps/s",
            physics,
            physics / threads as f64
        );
        println!(
            "{:<34} {:>12.0} {:>12.0}",
            "control steps/s",
            control,
            control / threads as f64
        );
        println!(
            "{:<34} {:>12.1}",
            "us per physics step (one thread)",
            1e6 * threads as f64 / physics
        );
        println!("{:<34} {:>12.1}", "us per reset", reset_us);
        println!("{:<34} {:>12.0}", "KiB per world (RSS)", rss_per_world_kib);
        println!(
            "{:<34} {:>12}",
            "non-finite steps / fallen worlds",
            format!("{non_finite} / {fallen}")
        );
    }
    Ok(())
}

/// World `i`'s start: on the stairs, trunk pitched with them and legs upright, spread over the
/// first seven step pairs and across the width; on flat ground, a grid.
fn start_state(model: &RobotModel, terrain: Terrain, i: usize) -> ResetState {
    let y = -0.4 + 0.1 * (i % 9) as f32;
    match terrain {
        Terrain::Flat => ResetState::standing(model, [1.5 * (i / 9) as f32, 3.0 * y, 0.5]),
        Terrain::Stairs => {
            let pitch: f32 = -0.32;
            let mut q = model.default_pose();
            for leg in 0..4 {
                q[3 * leg + 1] -= pitch;
            }
            let x = 0.95 + 0.3 * (i % 7) as f32;
            ResetState {
                base_quat: [0.0, (pitch / 2.0).sin(), 0.0, (pitch / 2.0).cos()],
                q,
                ..ResetState::standing(model, [x, y, 0.5 + 0.1 * (i % 7) as f32])
            }
        }
    }
}

/// Resident set size of this process, bytes (0 where /proc is unavailable).
fn rss_bytes() -> usize {
    let statm = std::fs::read_to_string("/proc/self/statm").unwrap_or_default();
    statm
        .split_whitespace()
        .nth(1)
        .and_then(|p| p.parse::<usize>().ok())
        .unwrap_or(0)
        * 4096
}
