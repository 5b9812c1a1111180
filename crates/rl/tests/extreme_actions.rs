//! Random and extreme actions over 10^6 env steps on the four stair types: no panic; a
//! non-finite action is an error naming the env and joint and leaves the batch usable; finite
//! ones, however large, give finite observations and rewards (worlds whose physics breaks are
//! reset and counted, never passed on).

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use stairdog_rl::{EnvCfg, EnvError, VecEnv};
use stairdog_terrain::TerrainKind;

const ENVS: usize = 64;
const STEPS_PER_TYPE: usize = 3960; // 4 types x 64 envs x 3960 steps, less the refused ones, > 10^6

#[test]
fn a_million_random_and_extreme_env_steps_never_panic_and_stay_finite() {
    let mut total = 0usize;
    let mut refused = 0usize;
    for (t, kind) in [
        TerrainKind::Pyramid,
        TerrainKind::Straight,
        TerrainKind::LShaped,
        TerrainKind::Spiral,
    ]
    .into_iter()
    .enumerate()
    {
        let mut cfg = EnvCfg::default();
        cfg.task.terrains = vec![kind];
        cfg.task.variants_per_level = 1;
        cfg.task.episode_length_s = 4.0;
        let mut env = VecEnv::new(cfg, ENVS, t as u64, 2).unwrap();
        let d = env.obs_dim();
        let (mut obs, mut rew) = (vec![0.0; ENVS * d], vec![0.0; ENVS]);
        let (mut te, mut tr) = (vec![false; ENVS], vec![false; ENVS]);
        env.reset(&mut obs).unwrap();
        let mut rng = ChaCha8Rng::seed_from_u64(t as u64);
        let mut actions = vec![0.0f32; ENVS * 12];
        for step in 0..STEPS_PER_TYPE {
            // Mostly wild finite actions: uniform, huge, saturated, or held at the extremes.
            let scale = [1.0f32, 30.0, 1.0e6, f32::MAX][step % 4];
            for a in actions.iter_mut() {
                *a = rng.random_range(-1.0f32..=1.0) * scale;
            }
            let bad = step % 97 == 13;
            if bad {
                let i = rng.random_range(0..actions.len());
                actions[i] = [f32::NAN, f32::INFINITY, f32::NEG_INFINITY][step % 3];
            }
            match env.step(&actions, &mut obs, &mut rew, &mut te, &mut tr) {
                Err(EnvError::NonFiniteAction { env: e, joint, .. }) => {
                    assert!(bad && e < ENVS && joint < 12);
                    refused += 1;
                }
                Err(other) => panic!("step {step} on {kind:?}: unexpected error {other}"),
                Ok(_) => {
                    assert!(!bad, "a non-finite action was accepted");
                    total += ENVS;
                    assert!(
                        obs.iter().all(|v| v.is_finite()),
                        "{kind:?} step {step}: non-finite observation"
                    );
                    assert!(
                        rew.iter().all(|v| v.is_finite()),
                        "{kind:?} step {step}: non-finite reward"
                    );
                }
            }
        }
    }
    assert!(total >= 1_000_000, "{total} env steps");
    assert!(refused > 100, "{refused} non-finite actions refused");
}
