//! The evaluation loop: exactly N episodes per (type, level) whatever the batching, the same
//! results and byte-identical MCAP files for any thread count, falls and time-outs counted, and
//! recordings that hold every channel and stay valid when the run is stopped early.

mod support;

use stairdog_rl::bank::{TerrainBank, TerrainSlot};
use stairdog_rl::episode::{EndReason, EpisodeStats};
use stairdog_rl::eval::{CellCtx, CellOutcome, CellResult, EvalCfg};
use stairdog_rl::policy::OnnxPolicy;
use stairdog_rl::record::{Event, Frame, RecordMeta, Recorder};
use stairdog_sim::{NUM_BODIES, Pose, RobotModel};
use stairdog_terrain::{LevelSpec, Pose2, TerrainKind};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::atomic::AtomicBool;
use support::*;

fn run_cell(
    policy: &OnnxPolicy,
    eval: &EvalCfg,
    episode_s: f32,
    record_to: Option<PathBuf>,
    stop: bool,
) -> CellOutcome {
    let cfg = short_cfg(episode_s);
    let model = RobotModel::go2().unwrap();
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(eval.threads)
        .build()
        .unwrap();
    let stop = AtomicBool::new(stop);
    let ctx = CellCtx {
        policy,
        policy_name: "test",
        env_cfg: &cfg,
        model: &model,
        eval,
        pool: &pool,
        stop: &stop,
    };
    let mut counted = 0usize;
    let out = ctx
        .run(eval.terrains[0], eval.levels[0], record_to, &mut || {
            counted += 1
        })
        .unwrap();
    if let CellOutcome::Done(r) = &out {
        assert_eq!(counted, r.metrics.episodes);
    }
    out
}

fn done(o: CellOutcome) -> CellResult {
    match o {
        CellOutcome::Done(r) => *r,
        CellOutcome::Interrupted => panic!("interrupted"),
    }
}

fn small_eval(threads: usize) -> EvalCfg {
    EvalCfg {
        terrains: vec![TerrainKind::LShaped],
        levels: vec![2],
        episodes: 5,
        seed: 3,
        threads,
        max_envs: 3,
        variants: 2,
        record: 2,
        episode_length_s: None, // the policies' short test configs decide
    }
}

fn policy(dir: &Path, scale: f32) -> OnnxPolicy {
    OnnxPolicy::load(write_policy_with_card(dir, "p", scale, &short_cfg(1.0))).unwrap()
}

#[test]
fn n_episodes_same_results_and_same_mcap_bytes_for_any_thread_count() {
    let dir = tmpdir("eval-threads");
    let p = policy(&dir, 0.3);
    let a = done(run_cell(
        &p,
        &small_eval(1),
        1.0,
        Some(dir.join("one.mcap")),
        false,
    ));
    let b = done(run_cell(
        &p,
        &small_eval(2),
        1.0,
        Some(dir.join("two.mcap")),
        false,
    ));
    assert_eq!(a.metrics.episodes, 5);
    assert_eq!(a.episodes.len(), 5);
    // (Debug text, since undefined metrics are NaN)
    assert_eq!(format!("{:?}", a.metrics), format!("{:?}", b.metrics));
    let ser = |r: &CellResult| serde_json::to_string(&r.episodes).unwrap();
    assert_eq!(ser(&a), ser(&b));
    assert_eq!(a.env_steps, b.env_steps);
    let (fa, fb) = (
        std::fs::read(dir.join("one.mcap")).unwrap(),
        std::fs::read(dir.join("two.mcap")).unwrap(),
    );
    assert!(
        !fa.is_empty() && fa == fb,
        "recordings differ between 1 and 2 threads"
    );
    // Riser of test level 2 comes from the terrain's test table.
    assert!((a.riser_m - 0.06).abs() < 1e-6, "{}", a.riser_m);
}

#[test]
fn standing_still_times_out_every_episode_and_counts_them() {
    let dir = tmpdir("eval-still");
    let p = policy(&dir, 0.0); // zero actions: the default pose under PD control
    let eval = EvalCfg {
        episodes: 4,
        max_envs: 4,
        record: 0,
        ..small_eval(2)
    };
    let r = done(run_cell(&p, &eval, 0.6, None, false));
    let m = &r.metrics;
    assert_eq!((m.episodes, m.timeouts, m.falls), (4, 4, 0));
    assert_eq!(m.success_rate, 0.0);
    assert!(
        m.mean_lin_vel_mps.is_nan() && m.climb_rate_mps.is_nan(),
        "no success: undefined"
    );
    assert!(
        m.pos_error_m > 0.3,
        "the goal is sampled away from the start: {}",
        m.pos_error_m
    );
    assert!(
        m.mean_power_w > 0.0 && m.mean_power_w < 200.0,
        "{}",
        m.mean_power_w
    );
    // 0.6 s at 20 ms per step, every episode to the time-out
    assert_eq!(r.env_steps, 4 * 30);
    assert!(r.episodes.iter().all(|e| (e.duration_s - 0.6).abs() < 1e-4));
}

#[test]
fn the_protocol_time_out_overrides_the_policy_config() {
    // The policy's env config says 0.6 s; the evaluation's time-out (the same for every policy)
    // wins.
    let dir = tmpdir("eval-timeout");
    let p = policy(&dir, 0.0);
    let eval = EvalCfg {
        episodes: 2,
        max_envs: 2,
        record: 0,
        episode_length_s: Some(0.3),
        ..small_eval(1)
    };
    let r = done(run_cell(&p, &eval, 0.6, None, false));
    assert_eq!(r.env_steps, 2 * 15);
    assert!(r.episodes.iter().all(|e| (e.duration_s - 0.3).abs() < 1e-4));
}

#[test]
fn a_fixed_share_per_env_gives_the_same_episodes_in_the_same_order() {
    // 5 episodes on 3 envs (shares 2, 2, 1) and on 5 envs differ in which env runs what, but
    // each run is complete and ordered by (env, episode).
    let dir = tmpdir("eval-shares");
    let p = policy(&dir, 0.3);
    let r3 = done(run_cell(
        &p,
        &EvalCfg {
            record: 0,
            ..small_eval(2)
        },
        0.4,
        None,
        false,
    ));
    let r3b = done(run_cell(
        &p,
        &EvalCfg {
            record: 0,
            ..small_eval(1)
        },
        0.4,
        None,
        false,
    ));
    assert_eq!(
        serde_json::to_string(&r3.episodes).unwrap(),
        serde_json::to_string(&r3b.episodes).unwrap()
    );
    let r5 = done(run_cell(
        &p,
        &EvalCfg {
            max_envs: 5,
            record: 0,
            ..small_eval(2)
        },
        0.4,
        None,
        false,
    ));
    assert_eq!(r5.episodes.len(), 5);
    // Episode 0 is env 0's first episode in both: same seed, same start and goal.
    assert_eq!(r3.episodes[0].pos_error_m, r5.episodes[0].pos_error_m);
}

/// topic -> (schema name, message encoding, message count).
type Topics = BTreeMap<String, (String, String, usize)>;
/// (topic, log time, payload).
type Message = (String, u64, Vec<u8>);

/// The channels of a recording and every message, in file order.
fn read_mcap(path: &Path) -> (Topics, Vec<Message>) {
    let bytes = std::fs::read(path).unwrap();
    let summary = mcap::Summary::read(&bytes)
        .unwrap()
        .expect("the file has a summary");
    let mut topics = BTreeMap::new();
    let mut messages = Vec::new();
    for m in mcap::MessageStream::new(&bytes).unwrap() {
        let m = m.unwrap();
        let schema = m
            .channel
            .schema
            .as_ref()
            .map(|s| s.name.clone())
            .unwrap_or_default();
        let e = topics.entry(m.channel.topic.clone()).or_insert((
            schema,
            m.channel.message_encoding.clone(),
            0,
        ));
        e.2 += 1;
        messages.push((m.channel.topic.clone(), m.log_time, m.data.to_vec()));
    }
    assert_eq!(
        summary.stats.as_ref().unwrap().message_count as usize,
        messages.len()
    );
    (topics, messages)
}

#[test]
fn a_recording_holds_every_channel_with_its_schema_in_time_order() {
    let dir = tmpdir("eval-mcap");
    let p = policy(&dir, 0.3);
    let path = dir.join("rec.mcap");
    let r = done(run_cell(&p, &small_eval(2), 0.5, Some(path.clone()), false));
    assert_eq!(r.recording.as_deref(), Some(path.as_path()));
    let (topics, messages) = read_mcap(&path);
    let expect = [
        ("/tf", "foxglove.FrameTransforms", "protobuf"),
        ("/scene", "foxglove.SceneUpdate", "protobuf"),
        ("/goal", "foxglove.SceneUpdate", "protobuf"),
        ("/centerline", "foxglove.SceneUpdate", "protobuf"),
        ("/waypoint", "foxglove.SceneUpdate", "protobuf"),
        ("/joint_states", "foxglove.JointStates", "protobuf"),
        ("/eval/step", "stairdog.EvalStep", "json"),
        ("/robot_description", "std_msgs/msg/String", "cdr"),
    ];
    assert_eq!(topics.len(), expect.len(), "{topics:?}");
    for (topic, schema, enc) in expect {
        let (s, e, _) = &topics[topic];
        assert_eq!((s.as_str(), e.as_str()), (schema, enc), "{topic}");
    }
    // 2 recorded episodes of at most 25 steps: one scene each, one step record per step plus the
    // spawn, one pose per step but the last (the env has reset by then).
    assert_eq!(topics["/scene"].2, 2);
    assert_eq!(topics["/robot_description"].2, 1);
    // No lookahead: the policy always observes the goal, so each spawn only clears the marker.
    assert_eq!(topics["/waypoint"].2, 2);
    let steps: usize = r.episodes[..2]
        .iter()
        .map(|e| (e.duration_s / 0.02).round() as usize)
        .sum();
    assert_eq!(topics["/eval/step"].2, steps + 2);
    assert_eq!(topics["/tf"].2, steps);
    assert!(
        messages.windows(2).all(|w| w[0].1 <= w[1].1),
        "log times go back"
    );
    let records: Vec<serde_json::Value> = messages
        .iter()
        .filter(|m| m.0 == "/eval/step")
        .map(|m| serde_json::from_slice(&m.2).unwrap())
        .collect();
    let last: Vec<&serde_json::Value> = records.iter().filter(|r| r["done"] == true).collect();
    assert_eq!(last.len(), 2);
    assert_eq!(last[0]["episode"], 0);
    assert_eq!(last[1]["episode"], 1);
    assert_eq!(records[0]["terrain"], "lshaped");
    assert_eq!(records[0]["level"], 2);
    assert!(records[1]["reward_terms"].as_object().unwrap().len() >= 10);
    assert_eq!(records[1]["tau_nm"].as_array().unwrap().len(), 12);
}

#[test]
fn stopping_early_still_closes_a_readable_recording() {
    let dir = tmpdir("eval-stop");
    let p = policy(&dir, 0.3);
    let path = dir.join("stopped.mcap");
    let out = run_cell(&p, &small_eval(2), 0.5, Some(path.clone()), true);
    assert!(matches!(out, CellOutcome::Interrupted));
    let (topics, _) = read_mcap(&path);
    // Stopped before the first step: the spawn of the one recorded episode that had started
    // (episode 1 is env 0's second episode) is there.
    assert_eq!(topics["/scene"].2, 1);
    assert_eq!(topics["/eval/step"].2, 1);
    assert_eq!(topics["/robot_description"].2, 1);
}

/// A recorder of `episodes` hand-made episodes on test level 1 of `kind` (4 cm), written to
/// `path`, and the terrain slot they run on.
fn synthetic_recorder(
    path: &Path,
    kind: TerrainKind,
    episodes: usize,
    term_names: Vec<&'static str>,
) -> (Recorder, Arc<TerrainSlot>) {
    let bank =
        TerrainBank::single(&short_cfg(1.0), kind, LevelSpec::Test { level: 0 }, 1, 1).unwrap();
    let rec = Recorder::start(RecordMeta {
        path: path.to_path_buf(),
        terrain: kind,
        level: 1,
        riser_m: 0.04,
        policy: "test".into(),
        seed: 0,
        episodes,
        step_dt_s: 0.02,
        goal_pos_tolerance_m: 0.25,
        goal_yaw_tolerance_rad: 0.35,
        term_names,
        model: RobotModel::go2().unwrap(),
    })
    .unwrap();
    (rec, bank.get(0, 0, 0).clone())
}

/// A hand-made frame `step` steps in, the base at `x` on the world x axis, with the per-term
/// rewards `terms` and the observed goal `shown_goal`.
fn synthetic_frame(step: u32, x: f32, terms: Vec<f32>, shown_goal: Pose2) -> Box<Frame> {
    let mut bodies = [Pose::IDENTITY; NUM_BODIES];
    bodies[0].translation = [x, 0.0, 0.3];
    Box::new(Frame {
        step,
        bodies,
        lin_vel_w: [0.0; 3],
        q: [0.0; 12],
        qd: [0.0; 12],
        tau: [0.0; 12],
        abs_power_w: 1.0,
        power_w: 0.5,
        feet_contact: [true; 4],
        reward: 0.1,
        terms,
        shown_goal,
    })
}

/// The statistics of a hand-made episode that timed out `pos_error_m` from its goal.
fn timed_out(duration_s: f32, pos_error_m: f32) -> Box<EpisodeStats> {
    Box::new(EpisodeStats {
        kind_index: 0,
        level: 0,
        reason: EndReason::TimeOut,
        fall: Default::default(),
        success: false,
        duration_s,
        mean_speed_mps: 0.0,
        climb_rate_mps: 0.0,
        pos_error_m,
        heading_error_rad: 0.0,
        mean_power_w: 1.0,
        gait: Default::default(),
        term_sums: vec![],
    })
}

#[test]
fn recorder_writes_episodes_in_episode_order_whatever_order_they_finish_in() {
    let dir = tmpdir("eval-order");
    let path = dir.join("order.mcap");
    let (rec, slot) = synthetic_recorder(&path, TerrainKind::Straight, 2, vec!["a", "b"]);
    let goal = Pose2 {
        x: 1.0,
        y: 0.0,
        yaw: 0.0,
    };
    let frame = |step: u32, x: f32| synthetic_frame(step, x, vec![0.0, 0.1], goal);
    let stats = |episode: usize| timed_out(0.06, episode as f32);
    // Episode 1 runs and ends before episode 0 does; an episode 2 is not recorded.
    for e in [1usize, 0] {
        rec.send(Event::Start {
            episode: e,
            slot: slot.clone(),
            goal,
            frame: frame(0, e as f32),
        });
    }
    for step in 1..3 {
        rec.send(Event::Step {
            episode: 1,
            frame: frame(step, 1.0),
        });
    }
    rec.send(Event::End {
        episode: 1,
        steps: 3,
        reward: 0.0,
        terms: vec![0.0, 0.0],
        stats: stats(1),
    });
    rec.send(Event::Start {
        episode: 2,
        slot: slot.clone(),
        goal,
        frame: frame(0, 2.0),
    });
    for step in 1..3 {
        rec.send(Event::Step {
            episode: 0,
            frame: frame(step, 0.0),
        });
    }
    rec.send(Event::End {
        episode: 0,
        steps: 3,
        reward: 0.0,
        terms: vec![0.0, 0.0],
        stats: stats(0),
    });
    rec.finish().unwrap();
    let (topics, messages) = read_mcap(&path);
    assert_eq!(topics["/scene"].2, 2);
    let order: Vec<(u64, u64)> = messages
        .iter()
        .filter(|m| m.0 == "/eval/step")
        .map(|m| {
            let v: serde_json::Value = serde_json::from_slice(&m.2).unwrap();
            (v["episode"].as_u64().unwrap(), m.1)
        })
        .collect();
    let episodes: Vec<u64> = order.iter().map(|o| o.0).collect();
    assert_eq!(episodes, vec![0, 0, 0, 0, 1, 1, 1, 1]);
    // Episode 0 from t = 0 at 20 ms per step; episode 1 one second after episode 0's end.
    assert_eq!(order[0].1, 0);
    assert_eq!(order[3].1, 60_000_000);
    assert_eq!(order[4].1, 1_060_000_000);
}

#[test]
fn the_waypoint_marker_follows_the_observed_waypoint_and_is_cleared_once_the_goal_is_observed() {
    use foxglove::messages::SceneUpdate;
    use prost::Message;
    use stairdog_rl::record::WAYPOINT_TOPIC;
    let dir = tmpdir("eval-waypoint");
    let path = dir.join("waypoint.mcap");
    let (rec, slot) = synthetic_recorder(&path, TerrainKind::Spiral, 1, vec!["a"]);
    let goal = Pose2 {
        x: 2.0,
        y: 1.0,
        yaw: 0.5,
    };
    let near = |x: f32| Pose2 {
        x,
        y: 0.2,
        yaw: 0.1,
    };
    let frame = |step: u32, shown_goal: Pose2| synthetic_frame(step, 0.0, vec![0.1], shown_goal);
    // Spawn and step 1 observe waypoints, steps 2 and 3 the goal, step 4 a waypoint again.
    let shown = [near(0.5), near(0.7), goal, goal, near(0.9)];
    rec.send(Event::Start {
        episode: 0,
        slot,
        goal,
        frame: frame(0, shown[0]),
    });
    for (step, &g) in shown.iter().enumerate().skip(1) {
        rec.send(Event::Step {
            episode: 0,
            frame: frame(step as u32, g),
        });
    }
    rec.send(Event::End {
        episode: 0,
        steps: 5,
        reward: 0.0,
        terms: vec![0.0],
        stats: timed_out(0.1, 1.0),
    });
    rec.finish().unwrap();
    let (_, messages) = read_mcap(&path);
    let updates: Vec<(u64, SceneUpdate)> = messages
        .iter()
        .filter(|m| m.0 == WAYPOINT_TOPIC)
        .map(|m| (m.1, SceneUpdate::decode(m.2.as_slice()).unwrap()))
        .collect();
    // Markers at steps 0 and 1, one deletion at step 2 (none at step 3), a marker at step 4.
    let times: Vec<u64> = updates.iter().map(|u| u.0 / 20_000_000).collect();
    assert_eq!(times, vec![0, 1, 2, 4]);
    for (i, x) in [(0usize, 0.5f64), (1, 0.7), (3, 0.9)] {
        let u = &updates[i].1;
        assert!(u.deletions.is_empty());
        let pos = u.entities[0].arrows[0]
            .pose
            .as_ref()
            .unwrap()
            .position
            .unwrap();
        assert!(
            (pos.x - x).abs() < 1e-6 && (pos.y - 0.2).abs() < 1e-6,
            "{i}: {pos:?}"
        );
    }
    let del = &updates[2].1;
    assert!(del.entities.is_empty());
    assert_eq!(del.deletions.len(), 1);
    assert_eq!(del.deletions[0].id, updates[0].1.entities[0].id);
}
