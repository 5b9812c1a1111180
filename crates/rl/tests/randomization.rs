//! Pins domain randomization: off, or on with identity ranges, changes nothing; on, every env
//! draws its physics within the ranges, deterministically per seed and for any thread count;
//! evaluation envs are left alone unless asked; pushes move the base; bad ranges are errors
//! naming the key.

use stairdog_rl::bank::TerrainBank;
use stairdog_rl::{EnvCfg, Mode, VecEnv};

fn cfg() -> EnvCfg {
    let mut c = EnvCfg::default();
    c.task.variants_per_level = 1;
    c.task.episode_length_s = 0.2; // episodes of 10 steps: several draws per run
    c
}

fn wide(mut c: EnvCfg) -> EnvCfg {
    let r = &mut c.randomization;
    r.enabled = true;
    r.friction = [0.4, 1.2];
    r.base_added_mass_kg = [-1.0, 3.0];
    r.base_com_offset_m = [0.05, 0.03, 0.01];
    r.motor_strength = [0.8, 1.2];
    r.kp_scale = [0.9, 1.1];
    r.kd_scale = [0.8, 1.2];
    r.action_delay_physics_steps = [0, 4];
    c
}

/// Observations of every step of a run with a fixed action sequence.
fn run(c: EnvCfg, seed: u64, threads: usize, steps: usize) -> (Vec<Vec<f32>>, VecEnv) {
    let mut env = VecEnv::new(c, 4, seed, threads).unwrap();
    let n = env.num_envs();
    let d = env.obs_dim();
    let (mut obs, mut rew) = (vec![0.0; n * d], vec![0.0; n]);
    let (mut te, mut tr) = (vec![false; n], vec![false; n]);
    env.reset(&mut obs).unwrap();
    let mut out = vec![obs.clone()];
    for k in 0..steps {
        let a: Vec<f32> = (0..n * 12)
            .map(|i| ((i * 7 + k * 3) % 11) as f32 / 11.0 - 0.5)
            .collect();
        env.step(&a, &mut obs, &mut rew, &mut te, &mut tr).unwrap();
        out.push(obs.clone());
    }
    (out, env)
}

#[test]
fn off_or_identity_ranges_change_nothing() {
    let (plain, _) = run(cfg(), 3, 1, 25);
    let mut identity = cfg();
    identity.randomization.enabled = true; // every range is its default single value
    let (same, _) = run(identity, 3, 1, 25);
    assert_eq!(plain, same);
}

#[test]
fn every_env_draws_within_the_ranges_and_the_draws_differ() {
    let (_, env) = run(wide(cfg()), 0, 1, 0);
    let mut frictions = vec![];
    for e in env.envs() {
        let (v, delay) = e.physics_variation();
        let f = v.friction.unwrap();
        assert!((0.4..=1.2).contains(&f));
        assert!((-1.0..=3.0).contains(&v.base_added_mass_kg));
        assert!(
            v.base_com_offset_m
                .iter()
                .zip([0.05, 0.03, 0.01])
                .all(|(o, h)| o.abs() <= h)
        );
        assert!((0.8..=1.2).contains(&v.motor_strength) && (0.9..=1.1).contains(&v.kp_scale));
        assert!((0.8..=1.2).contains(&v.kd_scale) && delay <= 4);
        // The world runs on the drawn values.
        assert_eq!(e.world().cfg().friction, f);
        frictions.push(f);
    }
    frictions.dedup();
    assert!(
        frictions.len() > 1,
        "four envs drew one friction: {frictions:?}"
    );
}

#[test]
fn randomized_runs_are_deterministic_for_any_thread_count_and_differ_from_plain() {
    let (a, _) = run(wide(cfg()), 9, 1, 30);
    let (b, _) = run(wide(cfg()), 9, 2, 30);
    assert_eq!(a, b);
    let (plain, _) = run(cfg(), 9, 1, 30);
    assert_eq!(a[0].len(), plain[0].len());
    assert_ne!(a[30], plain[30]);
}

#[test]
fn evaluation_envs_randomize_only_when_asked() {
    for in_eval in [false, true] {
        let mut c = wide(cfg());
        c.randomization.in_eval = in_eval;
        let bank = TerrainBank::training(&c, 0).unwrap();
        let env = VecEnv::with_bank(c, bank, Mode::Eval, 3, 0, 1).unwrap();
        let varied = env
            .envs()
            .iter()
            .any(|e| e.physics_variation().0.friction.is_some());
        assert_eq!(varied, in_eval);
    }
}

#[test]
fn pushes_move_the_base_and_no_push_changes_nothing() {
    let mut pushed = cfg();
    pushed.randomization.enabled = true;
    pushed.randomization.push_interval_s = 0.04; // every second control step
    pushed.randomization.push_max_mps = 1.0;
    let (p, _) = run(pushed.clone(), 5, 1, 6);
    let (plain, _) = run(cfg(), 5, 1, 6);
    assert_ne!(p[6], plain[6]);
    pushed.randomization.push_max_mps = 0.0; // an interval without a size: no pushes
    let (none, _) = run(pushed, 5, 1, 6);
    assert_eq!(none, plain);
}

#[test]
fn bad_ranges_are_errors_naming_the_key() {
    type Mutation = fn(&mut EnvCfg);
    let cases: [(Mutation, &str); 6] = [
        (|c| c.randomization.friction = [1.0, 0.5], "friction"),
        (
            |c| c.randomization.motor_strength = [0.0, 1.0],
            "motor_strength",
        ),
        (|c| c.randomization.kd_scale = [f32::NAN, 1.0], "kd_scale"),
        (
            |c| c.randomization.base_com_offset_m = [0.0, -0.1, 0.0],
            "base_com_offset_m",
        ),
        (
            |c| c.randomization.action_delay_physics_steps = [0, 5],
            "action_delay_physics_steps",
        ),
        (
            |c| c.randomization.base_added_mass_kg = [-50.0, 0.0],
            "base_added_mass_kg",
        ),
    ];
    for (mutate, key) in cases {
        let mut c = cfg();
        mutate(&mut c);
        let e = match VecEnv::new(c, 1, 0, 1) {
            Err(e) => e.to_string(),
            Ok(_) => panic!("{key}: accepted"),
        };
        assert!(e.contains(key), "{e}");
    }
}
