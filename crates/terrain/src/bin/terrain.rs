//! `terrain`: previews of the generated staircases.
//!
//! `terrain preview --type spiral --level 6 [--test] [--seed 0] --out spiral6.png [--obj spiral6.obj]`
//!
//! `terrain levels [--type lshaped]`: the resolved training and test levels as Markdown tables.
//!
//! Levels on the command line count from 1, as in the paper (training 1..=10, test 1..=6);
//! `LevelSpec` counts from 0.

use clap::{Parser, Subcommand};
use stairdog_terrain::{LevelSpec, ShapeParams, TerrainCfg, TerrainKind, generate, preview};
use std::fs::File;
use std::io::BufWriter;
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(Parser)]
#[command(about = "Stairdog terrain tools")]
struct Cli {
    #[command(subcommand)]
    cmd: Cmd,
}

#[derive(Subcommand)]
enum Cmd {
    /// Write a top-down height-map PNG and/or an OBJ mesh of one terrain.
    Preview {
        /// Terrain type: pyramid, straight, lshaped, spiral.
        #[arg(long = "type")]
        kind: TerrainKind,
        /// Level, from 1 (training 1..=10, test 1..=6).
        #[arg(long)]
        level: usize,
        /// Use the test table instead of the training levels.
        #[arg(long)]
        test: bool,
        /// Generation seed (turn side, handedness, pyramid sense).
        #[arg(long, default_value_t = 0)]
        seed: u64,
        /// PNG output path.
        #[arg(long)]
        out: Option<PathBuf>,
        /// OBJ mesh output path.
        #[arg(long)]
        obj: Option<PathBuf>,
        /// Image resolution, pixels per metre.
        #[arg(long, default_value_t = 40.0)]
        px_per_m: f32,
    },
    /// Print the resolved levels (seed 0) of one or all kinds as Markdown tables.
    Levels {
        /// Terrain type; all four when left out.
        #[arg(long = "type")]
        kind: Option<TerrainKind>,
    },
}

fn main() -> ExitCode {
    match run(Cli::parse()) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::FAILURE
        }
    }
}

fn run(cli: Cli) -> Result<(), Box<dyn std::error::Error>> {
    let (kind, level, test, seed, out, obj, px_per_m) = match cli.cmd {
        Cmd::Levels { kind } => return levels(kind.map_or(TerrainKind::ALL.to_vec(), |k| vec![k])),
        Cmd::Preview {
            kind,
            level,
            test,
            seed,
            out,
            obj,
            px_per_m,
        } => (kind, level, test, seed, out, obj, px_per_m),
    };
    let index = level.checked_sub(1).ok_or("--level counts from 1")?;
    let spec = if test {
        LevelSpec::Test { level: index }
    } else {
        LevelSpec::Train { level: index }
    };
    let t = generate(kind, spec, &TerrainCfg::default(), seed)?;
    let p = &t.params;
    println!(
        "{kind} {} level {level}: riser {:.3} m, tread {:.3} m, width {:.2} m, {} steps, rise {:.2} m, centerline {:.2} m, {} pieces",
        if test { "test" } else { "train" },
        p.riser_m,
        p.tread_m,
        p.width_m,
        p.steps,
        p.total_rise_m,
        t.centerline().length(),
        t.pieces.len()
    );
    println!("  {:?}", p.shape);
    if out.is_none() && obj.is_none() {
        return Err("give --out FILE.png and/or --obj FILE.obj".into());
    }
    if let Some(path) = out {
        preview::render(&t, px_per_m).write_png(BufWriter::new(File::create(&path)?))?;
        println!("  wrote {}", path.display());
    }
    if let Some(path) = obj {
        t.mesh().write_obj(BufWriter::new(File::create(&path)?))?;
        println!("  wrote {}", path.display());
    }
    Ok(())
}

/// The level tables as Markdown, one table per kind, levels counted from 1.
fn levels(kinds: Vec<TerrainKind>) -> Result<(), Box<dyn std::error::Error>> {
    let cfg = TerrainCfg::default();
    for kind in kinds {
        println!("### {kind}\n");
        println!("| level | riser m | tread m | width m | steps | rise m | centerline m | shape |");
        println!("|---|---:|---:|---:|---:|---:|---:|---|");
        let specs = (0..cfg.train_levels)
            .map(|level| ("train", LevelSpec::Train { level }, level))
            .chain((0..6).map(|level| ("test", LevelSpec::Test { level }, level)));
        for (table, spec, i) in specs {
            let t = generate(kind, spec, &cfg, 0)?;
            let p = &t.params;
            println!(
                "| {table} {} | {:.3} | {:.3} | {:.2} | {} | {:.2} | {:.2} | {} |",
                i + 1,
                p.riser_m,
                p.tread_m,
                p.width_m,
                p.steps,
                p.total_rise_m,
                t.centerline().length(),
                shape(&p.shape)
            );
        }
        println!();
    }
    Ok(())
}

/// The kind-specific parameters in a few words.
fn shape(s: &ShapeParams) -> String {
    match *s {
        ShapeParams::Pyramid {
            tile_m,
            platform_m,
            rings,
            inverted,
        } => {
            format!(
                "tile {tile_m:.2} m, platform {platform_m:.2} m, {rings} rings, {}",
                if inverted { "pit" } else { "platform" }
            )
        }
        ShapeParams::Straight { top_landing_m } => format!("landing {top_landing_m:.2} m"),
        ShapeParams::LShaped {
            first_steps,
            second_steps,
            top_landing_m,
            turn,
        } => {
            format!(
                "{first_steps} + {second_steps} steps, landing {top_landing_m:.2} m, turn {turn:?}"
            )
        }
        ShapeParams::Spiral {
            column_radius_m,
            revolutions,
            step_angle_rad,
            top_landing_m,
            turn,
            ..
        } => format!(
            "column {column_radius_m:.2} m, {revolutions:.3} rev, {:.1} deg/step, landing {top_landing_m:.2} m, {turn:?}",
            step_angle_rad.to_degrees()
        ),
    }
}
