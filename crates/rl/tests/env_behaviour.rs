//! Pins the environment's contract: every terrain type resets and steps with finite values of
//! the declared shapes; the observation's height samples are the terrain's exact heights; a fall
//! is a termination, filed under what caused it, and the episode limit a time-out; bad actions are refused with an error that
//! names them; results do not depend on the thread count; the goal-approach reward telescopes
//! to the distance covered; the curriculum's progress bar sees how far an episode got.

use stairdog_rl::geom::yaw_of;
use stairdog_rl::obs::layout::GRID_SIDE;
use stairdog_rl::{EnvCfg, EnvError, VecEnv};
use stairdog_terrain::TerrainKind;

fn cfg_for(kind: TerrainKind) -> EnvCfg {
    let mut c = EnvCfg::default();
    c.task.terrains = vec![kind];
    c.task.variants_per_level = 2;
    c
}

struct Bufs {
    obs: Vec<f32>,
    rew: Vec<f32>,
    term: Vec<bool>,
    trunc: Vec<bool>,
}

fn bufs(v: &VecEnv) -> Bufs {
    let n = v.num_envs();
    Bufs {
        obs: vec![f32::NAN; n * v.obs_dim()],
        rew: vec![f32::NAN; n],
        term: vec![false; n],
        trunc: vec![false; n],
    }
}

#[test]
fn every_terrain_type_resets_and_steps_with_finite_values() {
    for kind in [
        TerrainKind::Pyramid,
        TerrainKind::Straight,
        TerrainKind::LShaped,
        TerrainKind::Spiral,
    ] {
        let mut v = VecEnv::new(cfg_for(kind), 4, 7, 2).unwrap();
        assert_eq!(v.obs_dim(), 521);
        let mut b = bufs(&v);
        v.reset(&mut b.obs).unwrap();
        assert!(
            b.obs.iter().all(|x| x.is_finite()),
            "{kind}: reset obs not finite"
        );
        let actions = vec![0.0f32; 4 * 12];
        for _ in 0..25 {
            b.obs.fill(f32::NAN);
            v.step(&actions, &mut b.obs, &mut b.rew, &mut b.term, &mut b.trunc)
                .unwrap();
            assert!(
                b.obs.iter().all(|x| x.is_finite()),
                "{kind}: obs not finite"
            );
            assert!(
                b.rew.iter().all(|x| x.is_finite()),
                "{kind}: reward not finite"
            );
        }
        // Standing still in the default pose on the floor must not end the episode.
        assert!(
            b.term.iter().all(|t| !t),
            "{kind}: standing robot terminated"
        );
    }
}

#[test]
fn height_samples_are_the_terrains_exact_heights() {
    let mut cfg = cfg_for(TerrainKind::Straight);
    cfg.obs.noise = false;
    let mut v = VecEnv::new(cfg.clone(), 2, 3, 1).unwrap();
    let mut b = bufs(&v);
    v.reset(&mut b.obs).unwrap();
    let layout = v.layout().clone();
    let grid = layout.get("height_grid").unwrap();
    let feet = layout.get("foot_heights").unwrap();
    for (i, env) in v.envs().iter().enumerate() {
        let o = &b.obs[i * 521..(i + 1) * 521];
        let s = env.state();
        let t = &env.slot().terrain;
        let yaw = yaw_of(s.base_quat);
        let (sn, cs) = yaw.sin_cos();
        let half = (GRID_SIDE / 2) as f32;
        for r in 0..GRID_SIDE {
            for c in 0..GRID_SIDE {
                let (lx, ly) = ((r as f32 - half) * 0.2, (c as f32 - half) * 0.2);
                let (x, y) = (
                    s.base_pos[0] + cs * lx - sn * ly,
                    s.base_pos[1] + sn * lx + cs * ly,
                );
                let want = (s.base_pos[2] - t.height_at(x, y) - cfg.obs.grid_height_offset_m)
                    .clamp(-1.0, 1.0);
                let got = o[grid.offset + r * GRID_SIDE + c];
                assert!(
                    (got - want).abs() < 1e-6,
                    "env {i} grid ({r},{c}): {got} vs {want}"
                );
            }
        }
        // The robot starts on flat floor: every foot ring sample is the foot's height above it.
        for (f, p) in s.foot_pos.iter().enumerate() {
            for k in 0..8 {
                let got = o[feet.offset + f * 8 + k];
                let want = p[2] - t.height_at(p[0], p[1]);
                assert!(
                    (got - want).abs() < 1e-5,
                    "env {i} foot {f} sample {k}: {got} vs {want}"
                );
            }
        }
    }
}

#[test]
fn a_fall_terminates_and_the_episode_limit_times_out() {
    // Time-out: 10 control steps.
    let mut cfg = cfg_for(TerrainKind::Pyramid);
    cfg.task.episode_length_s = 0.2;
    cfg.task.random_first_episode_length = false;
    let mut v = VecEnv::new(cfg, 3, 1, 1).unwrap();
    let mut b = bufs(&v);
    v.reset(&mut b.obs).unwrap();
    let a = vec![0.0f32; 36];
    for step in 1..=10 {
        let levels_played: Vec<usize> = v.envs().iter().map(|e| e.level()).collect();
        let info = v
            .step(&a, &mut b.obs, &mut b.rew, &mut b.term, &mut b.trunc)
            .unwrap();
        assert!(b.term.iter().all(|t| !t));
        assert_eq!(b.trunc.iter().all(|&t| t), step == 10, "step {step}");
        if step == 10 {
            assert_eq!(info.count, 3);
            assert!((info.timeout - 1.0).abs() < 1e-6 && info.fall == 0.0);
            let causes = [
                info.fall_base,
                info.fall_head,
                info.fall_tilt,
                info.fall_wall,
            ];
            assert_eq!(causes, [0.0; 4], "a time-out has no fall cause");
            assert!(v.finished().all(|e| e.fall == Default::default()));
            assert!((info.length_s - 0.2).abs() < 1e-5);
            // The per-level counts file each ended episode under the level it was played on.
            let mut expected = vec![0u64; info.ended_by_level.len()];
            levels_played.iter().for_each(|&l| expected[l] += 1);
            assert_eq!(info.ended_by_level, expected);
            assert!(
                info.success_by_level
                    .iter()
                    .chain(&info.fall_by_level)
                    .all(|&c| c == 0)
            );
        } else {
            assert!(info.ended_by_level.iter().all(|&c| c == 0));
        }
    }
    // Fall: any tilt beyond a (tiny) limit ends the episode as a termination, not a time-out.
    let mut cfg = cfg_for(TerrainKind::Pyramid);
    cfg.task.max_tilt_rad = 1e-6;
    let mut v = VecEnv::new(cfg, 3, 1, 1).unwrap();
    let mut b = bufs(&v);
    v.reset(&mut b.obs).unwrap();
    let a: Vec<f32> = (0..36)
        .map(|i| if i % 3 == 1 { 2.0 } else { 0.0 })
        .collect();
    let mut fell = false;
    for _ in 0..20 {
        let info = v
            .step(&a, &mut b.obs, &mut b.rew, &mut b.term, &mut b.trunc)
            .unwrap();
        assert!(b.term.iter().zip(&b.trunc).all(|(a, b)| !(a & b)));
        if b.term.iter().any(|&t| t) {
            assert!(info.fall > 0.0);
            let falls = b.term.iter().filter(|&&t| t).count() as u64;
            assert_eq!(info.fall_by_level.iter().sum::<u64>(), falls);
            assert_eq!(info.ended_by_level.iter().sum::<u64>(), info.count as u64);
            // Every one of them is filed as a tilt fall, which is what ended it.
            assert!((info.fall_tilt - info.fall).abs() < 1e-6, "{info:?}");
            assert!(v.finished().all(|e| e.fall.tilt && e.fall.is_fall()));
            fell = true;
            break;
        }
    }
    assert!(fell, "a tilt limit of 1e-6 rad must terminate");
}

#[test]
fn a_time_out_short_of_the_progress_bar_demotes_and_without_a_bar_keeps_its_level() {
    // Standing still for 0.2 s closes almost none of the 1.5-3.5 m to the goal (progress ~0).
    let level_after_one_episode = |bar: f32| {
        let mut cfg = cfg_for(TerrainKind::Pyramid);
        cfg.task.episode_length_s = 0.2;
        cfg.task.random_first_episode_length = false;
        cfg.curriculum.demote_on_failure = false;
        cfg.curriculum.demote_below_progress = bar;
        let mut v = VecEnv::new(cfg, 3, 1, 1).unwrap();
        let mut b = bufs(&v);
        v.reset(&mut b.obs).unwrap();
        v.set_levels(&[5, 5, 5]).unwrap();
        let a = vec![0.0f32; 36];
        for _ in 0..10 {
            v.step(&a, &mut b.obs, &mut b.rew, &mut b.term, &mut b.trunc)
                .unwrap();
        }
        assert!(b.trunc.iter().all(|&t| t) && b.term.iter().all(|&t| !t));
        v.envs().iter().map(|e| e.level()).collect::<Vec<_>>()
    };
    assert_eq!(level_after_one_episode(0.5), vec![4, 4, 4]);
    assert_eq!(level_after_one_episode(0.0), vec![5, 5, 5]);
}

#[test]
fn first_episodes_end_at_random_steps_then_every_episode_has_the_full_length() {
    // 10-step episodes; standing still reaches no goal and does not fall.
    let mut cfg = cfg_for(TerrainKind::Pyramid);
    cfg.task.episode_length_s = 0.2;
    let n = 32;
    let mut v = VecEnv::new(cfg, n, 5, 1).unwrap();
    let mut b = bufs(&v);
    v.reset(&mut b.obs).unwrap();
    let levels_of = |v: &VecEnv| v.envs().iter().map(|e| e.level()).collect::<Vec<_>>();
    let start_levels = levels_of(&v);
    let a = vec![0.0f32; 12 * n];
    let mut first_end = vec![0usize; n];
    let mut levels_after_first = start_levels.clone();
    let mut second_end = vec![0usize; n];
    for step in 1..=20 {
        v.step(&a, &mut b.obs, &mut b.rew, &mut b.term, &mut b.trunc)
            .unwrap();
        let levels = levels_of(&v);
        for i in 0..n {
            if b.trunc[i] || b.term[i] {
                assert!(b.trunc[i], "env {i} fell standing still");
                if first_end[i] == 0 {
                    first_end[i] = step;
                    levels_after_first[i] = levels[i];
                } else if second_end[i] == 0 {
                    second_end[i] = step;
                }
            }
        }
    }
    assert!(
        first_end.iter().all(|&s| (1..=10).contains(&s)),
        "{first_end:?}"
    );
    let distinct: std::collections::BTreeSet<_> = first_end.iter().collect();
    assert!(
        distinct.len() >= 5,
        "first episodes should end at spread steps: {first_end:?}"
    );
    for i in 0..n {
        if first_end[i] + 10 <= 20 {
            assert_eq!(
                second_end[i],
                first_end[i] + 10,
                "env {i}: second episode is full length"
            );
        }
        if first_end[i] < 10 {
            // A cut first episode without success leaves the curriculum alone ...
            assert_eq!(levels_after_first[i], start_levels[i], "env {i}");
        } else if start_levels[i] > 0 {
            // ... a full-length failure demotes.
            assert_eq!(levels_after_first[i], start_levels[i] - 1, "env {i}");
        }
    }
}

#[test]
fn goal_approach_reward_telescopes_to_the_distance_covered() {
    // Only the approach term, unclipped total, no early time-out: the step rewards are
    // (d_prev - d) / dt * dt, so their sum over N steps is d_goal at reset - d_goal after N.
    let mut cfg = cfg_for(TerrainKind::Pyramid);
    cfg.task.random_first_episode_length = false;
    cfg.reward.clip_negative_total = false;
    cfg.reward.weights.clear();
    cfg.reward
        .weights
        .insert("goal_approach_velocity".into(), 1.0);
    let dt = cfg.step_dt_s();
    let n = 4;
    let mut v = VecEnv::new(cfg, n, 13, 1).unwrap();
    assert_eq!(v.shared().rewards.names(), &["goal_approach_velocity"]);
    let mut b = bufs(&v);
    v.reset(&mut b.obs).unwrap();
    let d_goal = |v: &VecEnv| -> Vec<f32> {
        v.envs()
            .iter()
            .map(|e| {
                let (g, p) = (e.goal(), e.state().base_pos);
                (g.x - p[0]).hypot(g.y - p[1])
            })
            .collect()
    };
    let d0 = d_goal(&v);
    let mut sum = vec![0.0f64; n];
    // Zero actions: the robot settles and stands, far below the 1 m/s clip.
    let a = vec![0.0f32; 12 * n];
    for _ in 0..50 {
        v.step(&a, &mut b.obs, &mut b.rew, &mut b.term, &mut b.trunc)
            .unwrap();
        assert!(b.term.iter().chain(&b.trunc).all(|&t| !t), "episode ended");
        for (i, (s, &r)) in sum.iter_mut().zip(&b.rew).enumerate() {
            assert!(r.abs() < 0.5 * dt, "env {i}: clipped {r}");
            *s += r as f64;
        }
    }
    let d1 = d_goal(&v);
    // The check means something only if some robot moved (settling drifts them by centimetres).
    assert!(
        (0..n).any(|i| (d0[i] - d1[i]).abs() > 5e-3),
        "no robot moved: {d0:?} -> {d1:?}"
    );
    for i in 0..n {
        let covered = (d0[i] - d1[i]) as f64;
        assert!(
            (sum[i] - covered).abs() < 1e-3,
            "env {i}: reward sum {} vs distance covered {covered}",
            sum[i]
        );
    }
}

#[test]
fn bad_actions_are_refused_with_their_location() {
    let mut v = VecEnv::new(cfg_for(TerrainKind::Pyramid), 2, 0, 1).unwrap();
    let mut b = bufs(&v);
    v.reset(&mut b.obs).unwrap();
    let mut a = vec![0.0f32; 24];
    a[12 + 5] = f32::NAN;
    let e = v
        .step(&a, &mut b.obs, &mut b.rew, &mut b.term, &mut b.trunc)
        .unwrap_err();
    assert!(
        matches!(
            e,
            EnvError::NonFiniteAction {
                env: 1,
                joint: 5,
                ..
            }
        ),
        "{e}"
    );
    let e = v
        .step(&a[..23], &mut b.obs, &mut b.rew, &mut b.term, &mut b.trunc)
        .unwrap_err();
    assert!(
        e.to_string().contains("actions") && e.to_string().contains("24"),
        "{e}"
    );
}

#[test]
fn same_seed_gives_bit_identical_rollouts_for_any_thread_count() {
    let run = |threads: usize| {
        let mut v = VecEnv::new(cfg_for(TerrainKind::Spiral), 6, 11, threads).unwrap();
        let mut b = bufs(&v);
        v.reset(&mut b.obs).unwrap();
        let mut trace = Vec::new();
        for k in 0..30 {
            let a: Vec<f32> = (0..72)
                .map(|i| ((i * 7 + k * 13) % 17) as f32 / 17.0 - 0.5)
                .collect();
            v.step(&a, &mut b.obs, &mut b.rew, &mut b.term, &mut b.trunc)
                .unwrap();
            trace.extend(b.obs.iter().map(|x| x.to_bits()));
            trace.extend(b.rew.iter().map(|x| x.to_bits()));
        }
        trace
    };
    assert!(run(1) == run(2), "1 and 2 threads differ");
}

#[test]
fn the_rust_defaults_are_the_shipped_stage1_config() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../configs");
    let shipped = stairdog_rl::load_config(dir.join("stage1_pyramid.toml")).unwrap();
    let mut defaults = EnvCfg::default();
    // The shipped file lists the stage-2 terms at weight 0 to document them; zero weights are
    // inactive, so only those may differ.
    for (k, w) in &shipped.reward.weights {
        if *w == 0.0 {
            defaults.reward.weights.entry(k.clone()).or_insert(0.0);
        }
    }
    assert_eq!(defaults, shipped);
}

#[test]
fn an_off_path_limit_ends_training_episodes_as_falls_and_never_applies_in_evaluation() {
    // Training spawns are up to 0.3 m off the centerline: a 0.1 mm limit ends (almost) every
    // episode on its first step, filed as an off-path fall; with the limit off none ends.
    let n = 6;
    let a = vec![0.0f32; n * 12];
    for limit in [0.0, 1e-4] {
        let mut cfg = cfg_for(TerrainKind::Straight);
        cfg.task.off_path_fall_m = limit;
        let mut v = VecEnv::new(cfg, n, 11, 1).unwrap();
        let mut b = bufs(&v);
        v.reset(&mut b.obs).unwrap();
        let info = v
            .step(&a, &mut b.obs, &mut b.rew, &mut b.term, &mut b.trunc)
            .unwrap();
        if limit == 0.0 {
            assert!(b.term.iter().all(|t| !t) && info.count == 0, "{info:?}");
        } else {
            assert!(b.term.iter().all(|&t| t), "{:?}", b.term);
            assert!((info.fall - 1.0).abs() < 1e-6 && (info.fall_off_path - 1.0).abs() < 1e-6);
            assert!(
                v.finished()
                    .all(|e| e.fall.off_path && e.fall.label() == "off_path")
            );
        }
    }
    // The same limit in evaluation (the paper's spawn, also up to 0.3 m off the line): no end.
    let mut cfg = cfg_for(TerrainKind::Straight);
    cfg.task.off_path_fall_m = 1e-4;
    let dim = VecEnv::new(cfg.clone(), 1, 0, 1).unwrap().obs_dim();
    let model = stairdog_sim::RobotModel::go2().unwrap();
    let spec = stairdog_terrain::LevelSpec::Test { level: 0 };
    let bank =
        stairdog_rl::bank::TerrainBank::single(&cfg, TerrainKind::Straight, spec, 1, 3).unwrap();
    let sh = stairdog_rl::env::Shared::new(cfg, model, bank, stairdog_rl::Mode::Eval).unwrap();
    let mut obs = vec![0.0f32; dim];
    for seed in 0..4 {
        let mut env = stairdog_rl::Env::new(&sh, 0, seed);
        let out = env.step(&sh, &[0.0; 12], &mut obs);
        assert!(!out.terminated && !out.truncated, "seed {seed}: {out:?}");
        let off = sh
            .bank
            .get(0, 0, 0)
            .terrain
            .centerline()
            .project(env.state().base_pos[0], env.state().base_pos[1]);
        assert!(off.distance > 1e-4, "seed {seed} spawned on the line");
    }
}

#[test]
fn a_goal_lookahead_changes_only_the_observed_goal_and_never_shows_it_farther_than_itself() {
    // Same seed, zero actions, with and without the lookahead: rewards and every observation
    // value outside the goal segment are bit-identical (the rewards and the noise draws use the
    // goal, not what the policy is shown); the shown goal is never farther than the lookahead plus
    // the base's and the goal's offsets from the centerline (spawns up to 0.3 m, goals 0.1 m, a
    // little walked since: 2 m), and on the spiral some spawns see a waypoint instead of their goal.
    let n = 8;
    let a = vec![0.0f32; n * 12];
    let run = |look: f32| {
        let mut cfg = cfg_for(TerrainKind::Spiral);
        cfg.obs.goal_lookahead_m = look;
        let mut v = VecEnv::new(cfg, n, 21, 1).unwrap();
        let mut b = bufs(&v);
        v.reset(&mut b.obs).unwrap();
        // Each env's base distance from the centerline with each observation: a waypoint
        // (on the line, 1.5 m along it) is never farther than 1.5 m plus that.
        let off = |v: &VecEnv| -> Vec<f32> {
            v.envs()
                .iter()
                .map(|e| {
                    let p = e.state().base_pos;
                    e.slot().terrain.centerline().project(p[0], p[1]).distance
                })
                .collect()
        };
        let mut obs = vec![b.obs.clone()];
        let mut offs = vec![off(&v)];
        let mut rew = vec![];
        for _ in 0..10 {
            v.step(&a, &mut b.obs, &mut b.rew, &mut b.term, &mut b.trunc)
                .unwrap();
            obs.push(b.obs.clone());
            offs.push(off(&v));
            rew.push(b.rew.clone());
        }
        (obs, rew, offs, v.obs_dim())
    };
    let (obs0, rew0, _, dim) = run(0.0);
    let (obs1, rew1, offs, _) = run(1.5);
    assert_eq!(rew0, rew1, "the lookahead changed a reward");
    let goal = 45..48;
    let mut waypoints = 0;
    for ((o0, o1), off) in obs0.iter().zip(&obs1).zip(&offs) {
        for e in 0..n {
            let (r0, r1) = (&o0[e * dim..(e + 1) * dim], &o1[e * dim..(e + 1) * dim]);
            for k in (0..dim).filter(|k| !goal.contains(k)) {
                assert_eq!(r0[k].to_bits(), r1[k].to_bits(), "env {e}, obs value {k}");
            }
            let shown = r1[45].hypot(r1[46]);
            assert!(shown <= 2.0, "env {e}: goal shown {shown} m away");
            if r0[45..48] != r1[45..48] {
                waypoints += 1;
                assert!(
                    shown <= 1.5 + off[e] + 1e-3,
                    "env {e}: waypoint shown {shown} m away, base {} m off the line",
                    off[e]
                );
            }
        }
    }
    assert!(waypoints > 0, "no spawn saw a waypoint");
}
