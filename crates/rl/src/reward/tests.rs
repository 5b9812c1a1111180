//! Reward terms against hand-computed values.

use super::*;

fn ctx() -> RewardCtx {
    RewardCtx {
        q_soft_limits: [[-1.0, 1.0]; 12],
        qd_soft_limits: [30.0; 12],
        feet_contact: [true; 4],
        ..Default::default()
    }
}

fn cfg() -> RewardCfg {
    RewardCfg::default()
}

fn close(a: f32, b: f32) {
    assert!((a - b).abs() < 1e-5, "{a} != {b}");
}

/// Each of `bads`, set by `set` on the default config, makes `RewardTable::new` fail with an
/// error naming `name`.
fn assert_refused(name: &str, bads: &[f32], set: impl Fn(&mut RewardCfg, f32)) {
    for &bad in bads {
        let mut p = cfg();
        set(&mut p, bad);
        let e = RewardTable::new(&p).unwrap_err().to_string();
        assert!(e.contains(name), "{bad}: {e}");
    }
}

#[test]
fn navigation_kernels_match_hand_values() {
    let mut c = ctx();
    c.d_goal_m = 2.0;
    // 1 - tanh(2/5) = 1 - 0.379949 = 0.620051; 1 - tanh(2/1) = 1 - 0.964028 = 0.035972
    close(goal_distance_coarse_tanh(&c, &cfg()), 0.620051);
    close(goal_distance_fine_tanh(&c, &cfg()), 0.035972);
    c.d_goal_m = 0.0;
    close(goal_distance_fine_tanh(&c, &cfg()), 1.0);
}

#[test]
fn precise_kernel_pulls_hardest_inside_the_last_half_metre() {
    let mut c = ctx();
    let at = |c: &mut RewardCtx, d: f32| {
        c.d_goal_m = d;
        (
            goal_distance_precise_tanh(c, &cfg()),
            goal_distance_fine_tanh(c, &cfg()),
        )
    };
    // 1 - tanh(0.3 / 0.25) = 1 - tanh(1.2) = 1 - 0.833655 = 0.166345
    close(at(&mut c, 0.3).0, 0.166345);
    close(at(&mut c, 0.0).0, 1.0);
    // From 0.35 m to 0.15 m the precise term gains 0.348 (0.115 -> 0.463), the fine term 0.187
    // (0.664 -> 0.851): the last tenths of a metre are where it adds its pull.
    let (p_far, f_far) = at(&mut c, 0.35);
    let (p_near, f_near) = at(&mut c, 0.15);
    assert!(
        p_near - p_far > 1.5 * (f_near - f_far),
        "{p_far} {p_near} {f_far} {f_near}"
    );
    // ... and far from the goal it is nearly silent, so it does not compete with the path terms.
    assert!(at(&mut c, 2.0).0 < 1e-3);
}

#[test]
fn heading_penalty_fades_with_distance() {
    let mut c = ctx();
    c.yaw_error_rad = -0.5;
    c.d_goal_m = 0.0;
    close(heading_error_abs(&c, &cfg()), 0.5);
    c.d_goal_m = 1.0; // 0.5 * (1 - tanh 1) = 0.5 * 0.238406
    close(heading_error_abs(&c, &cfg()), 0.119203);
}

#[test]
fn path_reward_is_gated_by_centerline_distance() {
    let mut c = ctx();
    c.d_path_m = 1.0;
    c.d_center_m = 0.0;
    // sigma_path 2: 1 - tanh(0.5) = 0.537883
    close(path_progress_tanh(&c, &cfg()), 0.537883);
    c.d_center_m = 0.5; // centering factor 1 - tanh(1) = 0.238406
    close(centerline_distance_tanh(&c, &cfg()), 0.238406);
    close(path_progress_tanh(&c, &cfg()), 0.537883 * 0.238406);
}

#[test]
fn approach_velocity_is_clipped_to_max() {
    let mut c = ctx();
    let p = cfg(); // approach_max_mps 1.0
    for (v, want) in [(0.4, 0.4), (3.0, 1.0), (-2.0, -1.0)] {
        c.goal_approach_mps = v;
        c.path_approach_mps = v;
        close(goal_approach_velocity(&c, &p), want);
        close(path_approach_velocity(&c, &p), want); // d_center 0: no gating
    }
}

#[test]
fn path_approach_is_gated_by_centerline_distance() {
    let mut c = ctx();
    c.path_approach_mps = 0.5;
    c.goal_approach_mps = 0.5;
    c.d_center_m = 0.5; // sigma_center 0.5: factor 1 - tanh(1) = 0.238406
    close(path_approach_velocity(&c, &cfg()), 0.5 * 0.238406);
    close(goal_approach_velocity(&c, &cfg()), 0.5); // the goal term is not gated
}

#[test]
fn negative_or_nan_approach_clip_is_an_error() {
    assert_refused("approach_max_mps", &[-0.5, f32::NAN], |p, v| {
        p.approach_max_mps = v
    });
}

#[test]
fn joint_terms_match_hand_values() {
    let mut c = ctx();
    c.action[0] = 1.0;
    c.last_action[0] = 0.5;
    c.action[3] = -1.0;
    close(action_rate_l2(&c, &cfg()), 0.25 + 1.0);
    c.q[0] = 1.2; // 0.2 above
    c.q[1] = -1.5; // 0.5 below
    close(joint_pos_limit_relu(&c, &cfg()), 0.7);
    c.qd[2] = -31.0;
    c.qd[4] = 2.0;
    close(joint_vel_limit_relu(&c, &cfg()), 1.0);
    close(joint_vel_l2(&c, &cfg()), 961.0 + 4.0);
    c.qdd[5] = 100.0;
    close(joint_acc_l2(&c, &cfg()), 1.0e4);
    c.abs_power_w = 42.0;
    c.tau_sq = 7.0;
    close(joint_power_abs(&c, &cfg()), 42.0);
    close(joint_torque_l2(&c, &cfg()), 7.0);
}

#[test]
fn gait_and_contact_terms_count_links() {
    let mut c = ctx();
    close(flying_all_feet(&c, &cfg()), 0.0);
    close(feet_air_count(&c, &cfg()), 0.0);
    c.feet_contact = [true, false, false, true];
    close(feet_air_count(&c, &cfg()), 2.0);
    close(flying_all_feet(&c, &cfg()), 0.0);
    c.feet_contact = [false; 4];
    close(flying_all_feet(&c, &cfg()), 1.0);
    close(feet_air_count(&c, &cfg()), 4.0);
    c.hard_contacts = 3;
    c.calf_contacts = 2;
    close(collision_hard_count(&c, &cfg()), 3.0);
    close(collision_calf_count(&c, &cfg()), 2.0);
}

#[test]
fn a_foot_pushing_on_a_riser_face_is_a_stumble_and_one_on_a_tread_is_not() {
    let mut c = ctx();
    close(feet_stumble_count(&c, &cfg()), 0.0); // all feet in the air: no force
    c.foot_force_w_n = [
        [0.0, 0.0, 40.0],  // standing on a tread
        [30.0, 0.0, 2.0],  // against a riser face: 15x more horizontal than vertical
        [-3.0, 4.0, 1.0],  // 5 N sideways against 1 N up: at the ratio, not past it
        [20.0, 0.0, 10.0], // on a step's nosing: a diagonal normal, not a stumble
    ];
    close(feet_stumble_count(&c, &cfg()), 1.0);
    c.foot_force_w_n[2] = [-3.0, 4.1, -1.0]; // just past it (the sign of the vertical part is ignored)
    close(feet_stumble_count(&c, &cfg()), 2.0);
    let lax = RewardCfg {
        stumble_force_ratio: 1.0,
        ..cfg()
    };
    close(feet_stumble_count(&c, &lax), 3.0);
    assert_refused(
        "stumble_force_ratio",
        &[0.0, -1.0, f32::NAN, f32::INFINITY],
        |p, v| p.stumble_force_ratio = v,
    );
}

#[test]
fn goal_action_rate_only_inside_goal_region() {
    let mut c = ctx();
    c.action[0] = 1.0;
    close(action_rate_at_goal_l2(&c, &cfg()), 0.0);
    c.in_goal_region = true;
    close(action_rate_at_goal_l2(&c, &cfg()), 1.0);
}

#[test]
fn table_weights_scale_by_dt_and_skip_zeros() {
    let mut cfg = RewardCfg::default();
    cfg.weights.clear();
    cfg.weights.insert("goal_distance_fine_tanh".into(), 2.0);
    cfg.weights.insert("termination".into(), 0.0);
    cfg.weights.insert("flying_all_feet".into(), -1.0);
    let t = RewardTable::new(&cfg).unwrap();
    assert_eq!(t.names(), &["flying_all_feet", "goal_distance_fine_tanh"]);
    let mut c = ctx();
    c.feet_contact = [false; 4];
    let mut per = [0.0; 2];
    let total = t.compute(&c, 0.02, &mut per);
    close(per[0], -0.02);
    close(per[1], 2.0 * 1.0 * 0.02);
    close(total, 0.02);
}

#[test]
fn clipped_total_is_never_negative_but_keeps_the_termination_penalty() {
    let mut cfg = RewardCfg::default();
    cfg.weights.clear();
    cfg.weights.insert("flying_all_feet".into(), -1.0);
    cfg.weights.insert("termination".into(), -50.0);
    cfg.clip_negative_total = false;
    let mut c = ctx();
    c.feet_contact = [false; 4];
    let mut per = [0.0; 2];
    // Unclipped: the flying penalty and no termination.
    let t = RewardTable::new(&cfg).unwrap();
    close(t.compute(&c, 0.02, &mut per), -0.02);
    cfg.clip_negative_total = true;
    let t = RewardTable::new(&cfg).unwrap();
    close(t.compute(&c, 0.02, &mut per), 0.0);
    close(per[0], -0.02); // the log keeps the raw contribution
    // A fall: the penalty is added after the clip.
    c.terminated = true;
    close(t.compute(&c, 0.02, &mut per), -50.0 * 0.02);
}

#[test]
fn unknown_term_is_an_error_naming_it() {
    let mut cfg = RewardCfg::default();
    cfg.weights.insert("no_such_term".into(), 1.0);
    let e = RewardTable::new(&cfg).unwrap_err().to_string();
    assert!(
        e.contains("no_such_term") && e.contains("joint_acc_l2"),
        "{e}"
    );
}

#[test]
fn unclipped_terms_count_through_the_clip() {
    let mut cfg = RewardCfg::default();
    cfg.weights.clear();
    cfg.weights.insert("goal_distance_fine_tanh".into(), 2.0); // +0.04 at the goal
    cfg.weights.insert("collision_hard_count".into(), -8.0); // -0.16 per link
    cfg.weights.insert("flying_all_feet".into(), -10.0); // -0.2
    cfg.clip_negative_total = true;
    let mut c = ctx();
    c.feet_contact = [false; 4];
    c.hard_contacts = 1;
    let mut per = [0.0; 3];
    // Default: only termination escapes the clip, so the collision is hidden.
    let t = RewardTable::new(&cfg).unwrap();
    close(t.compute(&c, 0.02, &mut per), 0.0);
    // Listed: the collision counts in full, the rest (0.04 - 0.2 < 0) is clipped to 0.
    cfg.unclipped_terms = vec!["termination".into(), "collision_hard_count".into()];
    let t = RewardTable::new(&cfg).unwrap();
    close(t.compute(&c, 0.02, &mut per), -0.16);
    // With a positive clipped part the two add.
    c.feet_contact = [true; 4];
    close(t.compute(&c, 0.02, &mut per), 0.04 - 0.16);
}

#[test]
fn unknown_unclipped_term_is_an_error_naming_it() {
    let cfg = RewardCfg {
        unclipped_terms: vec!["collision_head".into()],
        ..RewardCfg::default()
    };
    let e = RewardTable::new(&cfg).unwrap_err().to_string();
    assert!(
        e.contains("collision_head") && e.contains("unclipped_terms"),
        "{e}"
    );
}

#[test]
fn joint_velocity_excess_is_capped_per_joint() {
    let mut c = ctx(); // soft limits 30 rad/s
    c.qd[0] = 35.0; // 5 over
    c.qd[1] = -30.5; // 0.5 over
    let mut p = cfg();
    close(joint_vel_limit_relu(&c, &p), 5.5); // default: no cap
    p.joint_vel_excess_cap_rad_s = 1.0;
    close(joint_vel_limit_relu(&c, &p), 1.5);
    for bad in [0.0, -1.0, f32::NAN] {
        p.joint_vel_excess_cap_rad_s = bad;
        let e = RewardTable::new(&p).unwrap_err().to_string();
        assert!(e.contains("joint_vel_excess_cap_rad_s"), "{e}");
    }
}

#[test]
fn base_stabilisers_square_the_body_frame_rates() {
    let mut c = ctx();
    c.base_lin_vel_b = [1.0, 2.0, -0.5];
    c.base_ang_vel_b = [0.3, -0.4, 5.0];
    close(base_lin_vel_z_l2(&c, &cfg()), 0.25); // only z
    close(base_ang_vel_xy_l2(&c, &cfg()), 0.25); // 0.09 + 0.16, yaw rate free
}

#[test]
fn speed_excess_is_free_up_to_the_soft_limit_and_quadratic_past_it() {
    let mut c = ctx();
    let p = cfg(); // speed_soft_limit_mps 1.0
    c.base_lin_vel_b = [0.6, 0.8, 3.0]; // 1.0 m/s horizontal: at the limit; vertical ignored
    close(base_speed_excess_l2(&c, &p), 0.0);
    c.base_lin_vel_b = [-1.2, 1.6, 0.0]; // 2.0 m/s sideways-backwards: 1 m/s over
    close(base_speed_excess_l2(&c, &p), 1.0);
    c.base_lin_vel_b = [1.5, 0.0, 0.0];
    close(base_speed_excess_l2(&c, &p), 0.25);
    let slow = RewardCfg {
        speed_soft_limit_mps: 0.5,
        ..cfg()
    };
    close(base_speed_excess_l2(&c, &slow), 1.0);
    assert_refused(
        "speed_soft_limit_mps",
        &[-0.1, f32::NAN, f32::INFINITY],
        |p, v| p.speed_soft_limit_mps = v,
    );
}

#[test]
fn diagonal_mismatch_is_zero_for_trot_supports_and_two_for_pace_and_bound_supports() {
    let mut c = ctx();
    let p = cfg();
    let mismatch = |c: &mut RewardCtx, feet: [bool; 4]| {
        c.feet_contact = feet; // FL, FR, RL, RR
        gait_diagonal_mismatch_count(c, &p)
    };
    let (t, f) = (true, false);
    close(mismatch(&mut c, [t, f, f, t]), 0.0); // trot: FL + RR
    close(mismatch(&mut c, [f, t, t, f]), 0.0); // trot: FR + RL
    close(mismatch(&mut c, [t; 4]), 0.0); // standing
    close(mismatch(&mut c, [f; 4]), 0.0); // flight (flying_all_feet's business)
    close(mismatch(&mut c, [t, f, t, f]), 2.0); // pace: FL + RL
    close(mismatch(&mut c, [t, t, f, f]), 2.0); // bound: front pair
    close(mismatch(&mut c, [f, t, t, t]), 1.0); // one foot up
}

#[test]
fn trot_support_pays_only_for_one_diagonal_pair_down_away_from_the_goal() {
    let mut c = ctx();
    let p = cfg();
    let (t, f) = (true, false);
    let mut pays = |feet: [bool; 4], in_goal: bool| {
        c.feet_contact = feet; // FL, FR, RL, RR
        c.in_goal_region = in_goal;
        gait_trot_support(&c, &p)
    };
    close(pays([t, f, f, t], false), 1.0); // FL + RR
    close(pays([f, t, t, f], false), 1.0); // FR + RL
    close(pays([t, f, f, t], true), 0.0); // at the goal: nothing
    for other in [
        [t; 4],
        [f; 4],
        [t, f, t, f],
        [t, t, f, f],
        [t, t, f, t],
        [f, f, f, t],
    ] {
        close(pays(other, false), 0.0);
    }
}

#[test]
fn stall_counts_slow_progress_short_of_the_goal_and_not_at_it() {
    let mut c = ctx();
    let p = cfg(); // stall_speed_mps 0.1
    c.path_approach_mps = 0.0; // standing short of the goal
    close(stall_count(&c, &p), 1.0);
    c.path_approach_mps = -0.3; // backing away along the path
    close(stall_count(&c, &p), 1.0);
    c.path_approach_mps = 0.09;
    close(stall_count(&c, &p), 1.0);
    c.path_approach_mps = 0.1; // at the threshold: progress
    close(stall_count(&c, &p), 0.0);
    c.path_approach_mps = 0.6;
    close(stall_count(&c, &p), 0.0);
    c.path_approach_mps = 0.0;
    c.in_goal_region = true; // standing at the goal is what the task asks
    close(stall_count(&c, &p), 0.0);
    c.in_goal_region = false;
    let strict = RewardCfg {
        stall_speed_mps: 0.5,
        ..cfg()
    };
    c.path_approach_mps = 0.3;
    close(stall_count(&c, &strict), 1.0);
    close(stall_count(&c, &p), 0.0);
    assert_refused(
        "stall_speed_mps",
        &[-0.1, f32::NAN, f32::INFINITY],
        |p, v| p.stall_speed_mps = v,
    );
}
