//! `cargo bench -p stairdog-terrain`: single-threaded `Terrain::height_at` throughput per
//! terrain type, printed as a Markdown table (the numbers in docs/perf.md).
//!
//! Two query patterns: `uniform` draws points uniformly over the terrain's bounds (cache
//! unfriendly); `scan` mimics the observation, 473 points per robot (a 21 x 21 grid of 0.2 m
//! turned to the robot's yaw plus 8 points around each of 4 feet) for robots spread along the
//! centerline.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use stairdog_terrain::{LevelSpec, Terrain, TerrainCfg, TerrainKind, generate};
use std::hint::black_box;
use std::time::Instant;

const N: usize = 1 << 20;

fn uniform_points(t: &Terrain, rng: &mut impl Rng) -> Vec<[f32; 2]> {
    let [lo, hi] = t.bounds;
    (0..N)
        .map(|_| {
            [
                rng.random_range(lo[0]..hi[0]),
                rng.random_range(lo[1]..hi[1]),
            ]
        })
        .collect()
}

fn scan_points(t: &Terrain, rng: &mut impl Rng) -> Vec<[f32; 2]> {
    let cl = t.centerline();
    let mut pts = Vec::with_capacity(N + 473);
    while pts.len() < N {
        let s = rng.random_range(0.0..cl.length());
        let c = cl.point_at(s);
        let yaw = cl.yaw_at(s) + rng.random_range(-0.5..0.5);
        let (sn, cs) = yaw.sin_cos();
        let local = |a: f32, b: f32| [c[0] + cs * a - sn * b, c[1] + sn * a + cs * b];
        for i in -10..=10 {
            for j in -10..=10 {
                pts.push(local(0.2 * i as f32, 0.2 * j as f32));
            }
        }
        for foot in [[0.19, 0.14], [0.19, -0.14], [-0.19, 0.14], [-0.19, -0.14]] {
            for k in 0..8 {
                let a = k as f32 * std::f32::consts::FRAC_PI_4;
                pts.push(local(foot[0] + 0.08 * a.cos(), foot[1] + 0.08 * a.sin()));
            }
        }
    }
    pts
}

/// Best of 5 passes, calls per second.
fn rate(t: &Terrain, pts: &[[f32; 2]]) -> f64 {
    let mut best = f64::INFINITY;
    for _ in 0..5 {
        let t0 = Instant::now();
        let mut acc = 0.0f32;
        for p in pts {
            acc += t.height_at(black_box(p[0]), black_box(p[1]));
        }
        black_box(acc);
        best = best.min(t0.elapsed().as_secs_f64());
    }
    pts.len() as f64 / best
}

fn main() {
    let cfg = TerrainCfg::default();
    println!("| terrain | level | pieces | grid KB | uniform (M calls/s) | scan (M calls/s) |");
    println!("|---|---|---:|---:|---:|---:|");
    for kind in TerrainKind::ALL {
        for (name, spec) in [
            ("train 10", LevelSpec::Train { level: 9 }),
            ("test 6", LevelSpec::Test { level: 5 }),
        ] {
            let t = generate(kind, spec, &cfg, 0).expect("default levels build");
            let mut rng = ChaCha8Rng::seed_from_u64(1);
            let u = rate(&t, &uniform_points(&t, &mut rng));
            let s = rate(&t, &scan_points(&t, &mut rng));
            println!(
                "| {kind} | {name} | {} | {:.0} | {:.1} | {:.1} |",
                t.pieces.len(),
                t.height_grid_bytes() as f64 / 1024.0,
                u / 1e6,
                s / 1e6
            );
        }
    }
}
