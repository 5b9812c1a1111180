//! `bench sim`: physics steps per second of a `WorldBatch`.

use std::error::Error;
use std::time::Instant;

use clap::{Args, ValueEnum};
use stairdog_sim::fixtures::{BenchScenario, BenchTerrain, Gait};
use stairdog_sim::{NUM_JOINTS, RobotModel, SimCfg, StepStatus, WorldBatch};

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
    let mut scenario = BenchScenario::new(match args.terrain {
        Terrain::Flat => BenchTerrain::Flat,
        Terrain::Stairs => BenchTerrain::Stairs,
    });
    scenario.gait = match args.gait {
        Some(GaitArg::Stand) => Gait::Stand,
        Some(GaitArg::Trot) => Gait::Trot,
        Some(GaitArg::March) => Gait::March,
        None => scenario.gait,
    };
    let model = RobotModel::go2()?;
    let cfg = SimCfg::default();

    let rss_before = rss_bytes();
    let mut batch = WorldBatch::new(model.clone(), &cfg, args.worlds, threads)?;
    batch.set_terrain_all(&scenario.terrain_shapes()?);
    let reset_start = Instant::now();
    scenario.reset_batch(&mut batch);
    // Two resets per world (placing the feet, then the real one).
    let reset_us = reset_start.elapsed().as_secs_f64() * 1e6 / (2 * args.worlds.max(1)) as f64;

    let mut targets = vec![0.0f32; NUM_JOINTS * args.worlds];
    let mut control_step = |batch: &mut WorldBatch, k: usize| {
        scenario.fill_targets(&model, k, cfg.control_dt_s(), &mut targets);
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
    let fallen = batch.states().filter(|s| scenario.fallen(s)).count();
    let terrain = scenario.terrain.name();
    let gait_name = format!("{:?}", scenario.gait).to_lowercase();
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
