//! `bench fidelity`: physics rate (and solver, collider) candidates against the reference
//! settings (5 ms x 4): what each costs on the stairs and every fidelity measure of
//! `stairdog_sim::fidelity`.

use std::error::Error;
use std::sync::Arc;
use std::time::Instant;

use clap::{Args, ValueEnum};
use stairdog_sim::fidelity::{self, Check, Fidelity, GaitScenario, Limit, Tolerances};
use stairdog_sim::{LinkGroup, NUM_JOINTS, PdMode, RobotModel, SimCfg, WorldBatch};

#[derive(Args)]
pub struct FidelityArgs {
    /// Candidates, comma-separated, each `D[m][:I[:P]]`: D physics steps per 20 ms control
    /// step (dt = 20 ms / D); m the PD law, none for explicit, `i` for implicit through Rapier
    /// joint motors (`SimCfg::pd_mode = implicit`), `s` for implicit through the multibody mass
    /// matrix (`implicit_spring`), `m` for the same with the spring at the step's midpoint
    /// (`implicit_midpoint`); I Rapier solver iterations (substeps, default 1); P PGS
    /// iterations per substep (default 1). E.g. `2i` is 10 ms x 2 with motor PD, `2s:1:4` 10 ms
    /// x 2 with mass-matrix PD and 4 PGS iterations. The reference (5 ms x 4, explicit, 1:1) is
    /// always measured first.
    #[arg(long, value_delimiter = ',', default_value = "2,3,5,8")]
    candidates: Vec<String>,
    /// The settings every candidate is compared with, a candidate spec as above. Default `4`,
    /// the project's reference (`fidelity::reference_cfg`); the bar was set for it, so another
    /// reference answers a different question (e.g. `4s` for: is 10 ms as faithful to 5 ms
    /// under the same PD law?).
    #[arg(long, default_value = "4")]
    reference: String,
    /// Robot colliders the candidates go without, comma-separated (the reference keeps the
    /// URDF's full set): `head`, `hip`, `thigh`, `calf` (the three shank cylinders, not the foot).
    #[arg(long, value_enum, value_delimiter = ',')]
    drop_colliders: Vec<Part>,
    /// Worlds in the timed batch (marching on the test stairs, one thread).
    #[arg(long, default_value_t = 32)]
    worlds: usize,
    /// Timed control steps per repetition (the defaults time about 0.5 s per candidate).
    #[arg(long, default_value_t = 50)]
    steps: usize,
    /// Timing repetitions, interleaved over the candidates; the median is reported.
    #[arg(long, default_value_t = 3)]
    repeats: usize,
    /// Time only: no fidelity runs, no measure table (for instruction counts under callgrind,
    /// `--toggle-collect='*timed_steps*'`).
    #[arg(long)]
    time_only: bool,
}

/// Robot parts whose colliders can be left out.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
enum Part {
    Head,
    Hip,
    Thigh,
    Calf,
}

impl Part {
    /// The contact group whose colliders this part names.
    fn group(self) -> LinkGroup {
        match self {
            Part::Head => LinkGroup::Head,
            Part::Hip => LinkGroup::Hip,
            Part::Thigh => LinkGroup::Thigh,
            Part::Calf => LinkGroup::Calf,
        }
    }
}

/// One set of settings under test.
struct Candidate {
    label: String,
    cfg: SimCfg,
    model: Arc<RobotModel>,
}

/// Cost of one candidate on the stairs, medians over the repetitions.
struct Cost {
    physics_steps_per_s: f64,
    cpu_us_per_physics_step: f64,
    cpu_us_per_control_step: f64,
}

pub fn run(args: &FidelityArgs) -> Result<(), Box<dyn Error>> {
    let full = RobotModel::go2()?;
    let mut reference = parse_candidate(&args.reference, &full, &[])?;
    if reference.cfg == fidelity::reference_cfg() {
        reference.label = "5 ms x 4".into();
    }
    reference.label += " (reference)";
    let drop = &args.drop_colliders;
    let model = if drop.is_empty() {
        full.clone()
    } else {
        let groups: Vec<LinkGroup> = drop.iter().map(|p| p.group()).collect();
        Arc::new(full.without_colliders(&groups))
    };
    let mut all = vec![reference];
    for spec in args.candidates.iter().filter(|s| !s.trim().is_empty()) {
        all.push(parse_candidate(spec, &model, drop)?);
    }

    let mut samples: Vec<Vec<(f64, f64)>> = vec![Vec::new(); all.len()];
    for _ in 0..args.repeats.max(1) {
        for (c, s) in all.iter().zip(&mut samples) {
            s.push(time_stairs(c, args.worlds, args.steps)?);
        }
    }
    let costs: Vec<Cost> = all
        .iter()
        .zip(&samples)
        .map(|(c, s)| cost(c, s, args.worlds, args.steps))
        .collect();

    let results: Vec<Fidelity> = if args.time_only {
        Vec::new()
    } else {
        all.iter()
            .map(|c| fidelity::measure(&c.model, &c.cfg))
            .collect::<Result<_, _>>()?
    };
    let tol = Tolerances::default();
    let checks: Vec<Vec<Check>> = results
        .iter()
        .map(|r| fidelity::compare(r, &results[0], &tol))
        .collect();
    let no_checks = Vec::new();

    println!(
        "bench fidelity: {} worlds marching on the test stairs, 1 thread, {} control steps x {} repetitions (medians)\n",
        args.worlds, args.steps, args.repeats
    );
    println!(
        "| settings | physics steps/s | CPU us / physics step | CPU ms / control step | speed-up | fidelity checks failed |"
    );
    println!("|---|---:|---:|---:|---:|---|");
    let ref_cost = costs[0].cpu_us_per_control_step;
    for (i, (c, k)) in all.iter().zip(&costs).enumerate() {
        let failed: Vec<&str> = checks
            .get(i)
            .unwrap_or(&no_checks)
            .iter()
            .filter(|x| !x.pass())
            .map(|x| x.name.as_str())
            .collect();
        println!(
            "| {} | {:.0} | {:.1} | {:.3} | {:.2} | {} |",
            c.label,
            k.physics_steps_per_s,
            k.cpu_us_per_physics_step,
            k.cpu_us_per_control_step / 1e3,
            ref_cost / k.cpu_us_per_control_step,
            if args.time_only {
                "(not run)".to_string()
            } else if failed.is_empty() {
                "none".to_string()
            } else {
                format!("{}: {}", failed.len(), failed.join("; "))
            }
        );
    }
    if args.time_only {
        return Ok(());
    }

    println!("\n| measure | unit | bar | {} |", labels(&all));
    println!("|---|---|---|{}", "---:|".repeat(all.len()));
    for (row, r) in checks[0].iter().enumerate() {
        let mut line = format!(
            "| {} | {} | {} | {}",
            r.name,
            r.unit,
            bar(&r.limit),
            num(r.reference)
        );
        for ch in &checks[1..] {
            let x = &ch[row];
            let noise = x.noise.map_or(String::new(), |n| format!(" ±{}", num(n)));
            let mark = match x.limit {
                Limit::Info => "",
                _ if x.pass() => "",
                _ => " **x**",
            };
            line += &format!(" | {}{noise}{mark}", num(x.candidate));
        }
        println!("{line} |");
    }
    println!(
        "\n±: standard error of the candidate's ensemble mean difference from world-by-world pairs; **x**: outside the bar."
    );
    Ok(())
}

fn labels(c: &[Candidate]) -> String {
    c.iter()
        .map(|c| c.label.as_str())
        .collect::<Vec<_>>()
        .join(" | ")
}

fn bar(l: &Limit) -> String {
    match l {
        Limit::Diff(t) => format!("diff <= {}", num(*t)),
        Limit::RelDiff(t) => format!("diff <= {:.0} %", t * 100.0),
        Limit::AtMost(t) => format!("<= {}", num(*t)),
        Limit::AtMostAbove(t) => format!("<= ref + {}", num(*t)),
        Limit::Info => "(info)".into(),
    }
}

/// Four significant digits, without exponent for the magnitudes seen here.
fn num(v: f32) -> String {
    if v == 0.0 || !v.is_finite() {
        return format!("{v}");
    }
    let digits = (3 - v.abs().log10().floor() as i32).clamp(0, 6) as usize;
    format!("{v:.digits$}")
}

fn parse_candidate(
    spec: &str,
    model: &Arc<RobotModel>,
    dropped: &[Part],
) -> Result<Candidate, Box<dyn Error>> {
    let bad = || {
        format!(
            "candidate `{spec}`: expected D[m][:I[:P]] (D, I, P positive integers, m `i`, `s` or `m`)"
        )
    };
    let mut fields = spec.split(':').map(str::trim);
    let d = fields.next().unwrap_or_default();
    let mut count = |default: &str| -> Result<usize, String> {
        match fields.next().unwrap_or(default).parse() {
            Ok(n) if n > 0 => Ok(n),
            _ => Err(bad()),
        }
    };
    let iterations = count("1")?;
    let pgs = count("1")?;
    if fields.next().is_some() {
        return Err(bad().into());
    }
    let (d, pd_mode) = if let Some(d) = d.strip_suffix('i') {
        (d, PdMode::Implicit)
    } else if let Some(d) = d.strip_suffix('s') {
        (d, PdMode::ImplicitSpring)
    } else if let Some(d) = d.strip_suffix('m') {
        (d, PdMode::ImplicitMidpoint)
    } else {
        (d, PdMode::Explicit)
    };
    let decimation: u32 = d.parse().map_err(|_| bad())?;
    if decimation == 0 {
        return Err(bad().into());
    }
    let dt_s = fidelity::CONTROL_DT_S / decimation as f32;
    let mut label = format!("{} ms x {decimation}", num(dt_s * 1e3));
    match pd_mode {
        PdMode::Explicit => {}
        PdMode::Implicit => label += ", implicit PD (motors)",
        PdMode::ImplicitSpring => label += ", implicit PD (mass matrix)",
        PdMode::ImplicitMidpoint => label += ", implicit PD (mass matrix, midpoint spring)",
    }
    if iterations > 1 {
        label += &format!(", {iterations} solver iterations");
    }
    if pgs > 1 {
        label += &format!(", {pgs} PGS iterations");
    }
    if !dropped.is_empty() {
        let parts: Vec<String> = dropped
            .iter()
            .map(|p| format!("{p:?}").to_lowercase())
            .collect();
        label += &format!(", no {} colliders", parts.join("/"));
    }
    Ok(Candidate {
        label,
        cfg: SimCfg {
            dt_s,
            decimation,
            solver_iterations: iterations,
            pgs_iterations: pgs,
            pd_mode,
            ..fidelity::reference_cfg()
        },
        model: model.clone(),
    })
}

/// `(wall seconds, thread CPU seconds)` of `steps` control steps of the stairs march after 25
/// untimed ones.
fn time_stairs(c: &Candidate, worlds: usize, steps: usize) -> Result<(f64, f64), Box<dyn Error>> {
    let sc = GaitScenario::MarchStairs;
    let mut batch = sc.batch(&c.model, &c.cfg, worlds, 1)?;
    let mut targets = vec![0.0; worlds * NUM_JOINTS];
    for k in 0..25 {
        sc.fill_targets(&c.model, k, &mut targets);
        batch.step(&targets);
    }
    let (wall, cpu) = (Instant::now(), thread_cpu_s());
    timed_steps(&mut batch, &c.model, 25..25 + steps, &mut targets);
    Ok((wall.elapsed().as_secs_f64(), thread_cpu_s() - cpu))
}

/// The timed loop, kept out of line so that callgrind can count it alone.
#[inline(never)]
fn timed_steps(
    batch: &mut WorldBatch,
    model: &RobotModel,
    steps: std::ops::Range<usize>,
    targets: &mut [f32],
) {
    for k in steps {
        GaitScenario::MarchStairs.fill_targets(model, k, targets);
        batch.step(targets);
    }
}

fn cost(c: &Candidate, samples: &[(f64, f64)], worlds: usize, steps: usize) -> Cost {
    let median = |f: fn(&(f64, f64)) -> f64| {
        let mut v: Vec<f64> = samples.iter().map(f).collect();
        v.sort_by(f64::total_cmp);
        v[v.len() / 2]
    };
    let (wall, cpu) = (median(|s| s.0), median(|s| s.1));
    let control_steps = (worlds * steps) as f64;
    let physics_steps = control_steps * c.cfg.decimation as f64;
    Cost {
        physics_steps_per_s: physics_steps / wall,
        cpu_us_per_physics_step: cpu * 1e6 / physics_steps,
        cpu_us_per_control_step: cpu * 1e6 / control_steps,
    }
}

/// CPU time of the calling thread, seconds (Linux /proc; NaN elsewhere). The batch runs on
/// one thread, the calling one, so this is its work whatever else the machine runs. The clock
/// may advance in scheduler ticks (4 ms seen): keep each timed run well over a second's tenth.
fn thread_cpu_s() -> f64 {
    std::fs::read_to_string("/proc/thread-self/schedstat")
        .ok()
        .and_then(|s| s.split_whitespace().next()?.parse::<f64>().ok())
        .map_or(f64::NAN, |ns| ns * 1e-9)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn candidate_specs() {
        let model = RobotModel::go2().unwrap();
        let c = parse_candidate("2", &model, &[]).unwrap();
        assert_eq!((c.cfg.decimation, c.cfg.pd_mode), (2, PdMode::Explicit));
        assert_eq!(c.label, "10.00 ms x 2");
        let c = parse_candidate("2i", &model, &[]).unwrap();
        assert_eq!((c.cfg.decimation, c.cfg.pd_mode), (2, PdMode::Implicit));
        assert!((c.cfg.dt_s - 0.01).abs() < 1e-9 && c.label.contains("implicit"));
        let c = parse_candidate(" 4i:2", &model, &[]).unwrap();
        assert_eq!(
            (c.cfg.decimation, c.cfg.solver_iterations, c.cfg.pd_mode),
            (4, 2, PdMode::Implicit)
        );
        let c = parse_candidate("2s:1:4", &model, &[]).unwrap();
        assert_eq!(
            (c.cfg.solver_iterations, c.cfg.pgs_iterations, c.cfg.pd_mode),
            (1, 4, PdMode::ImplicitSpring)
        );
        assert!(c.label.contains("mass matrix") && c.label.contains("4 PGS"));
        let c = parse_candidate("2m", &model, &[]).unwrap();
        assert_eq!(c.cfg.pd_mode, PdMode::ImplicitMidpoint);
        for bad in [
            "i", "0i", "2x", "2ii", "2is", "2:i", "2i:0", "2:1:0", "2:1:1:1",
        ] {
            assert!(parse_candidate(bad, &model, &[]).is_err(), "{bad}");
        }
    }
}
