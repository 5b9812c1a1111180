//! Pins the physical facts of standing: held in its default pose by the PD actuators, the robot
//! lands, settles at a plausible height and then stands still on flat ground and on stairs;
//! its feet, and only its feet, touch the ground and carry its weight.

use stairdog_sim::fixtures::{self, TestStairs};
use stairdog_sim::{
    Contacts, LinkGroup, ResetState, RobotModel, SimCfg, StepStatus, TerrainShapes, World,
};

/// Control steps per second at the default settings.
const HZ: usize = 50;

fn world_on(pieces: &[stairdog_terrain::ColliderPiece]) -> World {
    let mut w = World::new(RobotModel::go2().unwrap(), &SimCfg::default());
    w.set_terrain(&TerrainShapes::new(pieces).unwrap());
    w
}

fn run(w: &mut World, seconds: usize) {
    for _ in 0..seconds * HZ {
        assert_eq!(w.step(), StepStatus::Ok);
    }
}

fn only_feet_touch(c: &Contacts) -> bool {
    c.feet.iter().all(|&f| f)
        && [
            LinkGroup::Base,
            LinkGroup::Head,
            LinkGroup::Hip,
            LinkGroup::Thigh,
            LinkGroup::Calf,
        ]
        .iter()
        .all(|g| !c.any(*g))
}

#[test]
fn stands_still_on_flat_ground_for_10_s() {
    let mut w = world_on(&fixtures::flat_ground());
    let model = w.model().clone();
    let start = fixtures::place_feet(
        &mut w,
        ResetState::standing(&model, [0.0, 0.0, 0.4]),
        |_, _| 0.0,
        0.005,
    );
    w.reset(&start);
    // Land from 5 mm and let the soft (kp = 25) stance settle.
    run(&mut w, 5);
    let (base0, feet0) = (w.state().base_pos, w.state().foot_pos);
    for _ in 0..10 * HZ {
        assert_eq!(w.step(), StepStatus::Ok);
        let s = w.state();
        assert!(
            (0.25..0.33).contains(&s.base_pos[2]),
            "base height {}",
            s.base_pos[2]
        );
        assert!(only_feet_touch(&s.contact), "{:?}", s.contact);
    }
    let s = w.state();
    let drift = ((s.base_pos[0] - base0[0]).powi(2) + (s.base_pos[1] - base0[1]).powi(2)).sqrt();
    assert!(drift < 0.01, "base drifted {drift} m in 10 s");
    for (f, f0) in s.foot_pos.iter().zip(&feet0) {
        assert!(
            (f[0] - f0[0]).hypot(f[1] - f0[1]) < 0.002,
            "a foot slipped: {f0:?} -> {f:?}"
        );
    }
    let speed = s.lin_vel_w.iter().map(|v| v * v).sum::<f32>().sqrt();
    assert!(speed < 0.005, "still moving at {speed} m/s");
    // Level: gravity points straight down in the base frame.
    assert!(s.gravity_b[2] < -0.998, "{:?}", s.gravity_b);
}

#[test]
fn feet_carry_the_weight() {
    let mut w = world_on(&fixtures::flat_ground());
    let model = w.model().clone();
    let start = fixtures::place_feet(
        &mut w,
        ResetState::standing(&model, [0.0, 0.0, 0.4]),
        |_, _| 0.0,
        0.005,
    );
    w.reset(&start);
    run(&mut w, 6);
    let c = w.state().contact;
    let weight_n = model.total_mass_kg() as f32 * 9.81;
    let feet_n: f32 = c.foot_force_n.iter().sum();
    assert!(
        (feet_n - weight_n).abs() < 0.01 * weight_n,
        "feet carry {feet_n} N of {weight_n} N"
    );
    assert!((c.group_force_n[LinkGroup::Foot.index()] - feet_n).abs() < 1e-3);
    // On flat ground the terrain pushes every foot straight up, by the force above.
    for (v, f) in c.foot_force_w_n.iter().zip(c.foot_force_n) {
        assert!(
            (v[2] - f).abs() < 0.01 * f && v[0].hypot(v[1]) < 0.01 * f,
            "{v:?} against {f} N"
        );
    }
    for f in c.foot_force_n {
        assert!(
            f > 0.15 * weight_n,
            "every foot carries a share: {:?}",
            c.foot_force_n
        );
    }
    assert!(!c.wall);
}

#[test]
fn airborne_robot_reports_no_contact() {
    let mut w = world_on(&fixtures::flat_ground());
    let model = w.model().clone();
    w.reset(&ResetState::standing(&model, [0.0, 0.0, 1.5]));
    assert_eq!(w.step(), StepStatus::Ok);
    assert_eq!(w.state().contact, Contacts::default());
}

#[test]
fn stands_on_stairs() {
    let stairs = TestStairs::default();
    let mut w = world_on(&stairs.pieces());
    let model = w.model().clone();
    // Rear feet on the first tread, front feet on the second: the trunk pitched nose up
    // with the stairs (0.1 / 0.3), the thighs turned back by as much so the legs stay upright.
    let pitch: f32 = -0.32;
    let mut q = model.default_pose();
    for leg in 0..4 {
        q[3 * leg + 1] -= pitch;
    }
    let s = ResetState {
        base_quat: [0.0, (pitch / 2.0).sin(), 0.0, (pitch / 2.0).cos()],
        q,
        ..ResetState::standing(&model, [0.95, 0.0, 0.5])
    };
    let start = fixtures::place_feet(&mut w, s, |x, y| stairs.height_at(x, y), 0.005);
    w.reset(&start);
    for (leg, f) in w.state().foot_pos.iter().enumerate() {
        let step = if leg < 2 { 0.2 } else { 0.1 };
        assert_eq!(
            stairs.height_at(f[0], f[1]),
            step,
            "foot {leg} starts over the wrong tread: {f:?}"
        );
    }
    run(&mut w, 5);
    let base0 = w.state().base_pos;
    run(&mut w, 5);
    let s = w.state();
    assert!(only_feet_touch(&s.contact), "{:?}", s.contact);
    let moved = (0..3)
        .map(|i| (s.base_pos[i] - base0[i]).powi(2))
        .sum::<f32>()
        .sqrt();
    assert!(moved < 0.01, "moved {moved} m");
    // Height above the mean tread height under the feet (0.15 m).
    let under_feet = s
        .foot_pos
        .iter()
        .map(|f| stairs.height_at(f[0], f[1]))
        .sum::<f32>()
        / 4.0;
    let height = s.base_pos[2] - under_feet;
    assert!(
        (0.25..0.33).contains(&height),
        "base {height} m above the treads"
    );
}
