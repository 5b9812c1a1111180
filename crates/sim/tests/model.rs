//! Pins the robot description: the Go2 URDF's physical facts as loaded (mass, bodies, joints,
//! limits, feet), and the clear errors a malformed or incomplete URDF gives.

// The URDF writes its limits as rounded decimals (1.0472, 1.5708...), not as fractions of pi.
#![allow(clippy::approx_constant)]

use stairdog_sim::{JOINT_NAMES, LinkGroup, ModelError, NUM_BODIES, RobotModel};

const GO2: &str = include_str!("../../../assets/go2/go2.urdf");

#[test]
fn total_mass_is_that_of_a_go2() {
    let m = RobotModel::go2().unwrap();
    // 6.921 trunk + 2 x 0.001 head + 4 x (0.678 hip + 1.152 thigh + 0.154 calf + 0.04 foot
    // + 3 x 0.089 rotors) = 16.087 kg.
    assert!(
        (m.total_mass_kg() - 16.087).abs() < 1e-9,
        "{}",
        m.total_mass_kg()
    );
    assert!((15.0..16.5).contains(&m.total_mass_kg()));
}

#[test]
fn thirteen_bodies_twelve_joints_in_leg_order() {
    let m = RobotModel::go2().unwrap();
    assert_eq!(m.links().len(), NUM_BODIES);
    assert_eq!(m.joint_names(), &JOINT_NAMES.map(String::from));
    for (j, joint) in m.joints().iter().enumerate() {
        assert_eq!(joint.child_body, j + 1);
        assert_eq!(m.links()[j + 1].joint, Some(j));
    }
    // Hips turn about x, thighs and calves about y.
    assert_eq!(m.joints()[0].axis, [1.0, 0.0, 0.0]);
    assert_eq!(m.joints()[1].axis, [0.0, 1.0, 0.0]);
    assert_eq!(m.joints()[11].axis, [0.0, 1.0, 0.0]);
}

#[test]
fn limits_come_from_the_urdf() {
    let m = RobotModel::go2().unwrap();
    assert_eq!(m.joint_limits()[0], [-1.0472, 1.0472]);
    assert_eq!(m.joint_limits()[1], [-1.5708, 3.4907]); // front thigh
    assert_eq!(m.joint_limits()[7], [-0.5236, 4.5379]); // rear thigh
    assert_eq!(m.joint_limits()[2], [-2.7227, -0.83776]);
    assert_eq!(m.effort_limits()[..3], [23.7, 23.7, 45.43]);
    assert_eq!(m.velocity_limits()[..3], [30.1, 30.1, 15.7]);
    let q = m.default_pose();
    for j in 0..12 {
        let [lo, hi] = m.joint_limits()[j];
        assert!(
            lo < q[j] && q[j] < hi,
            "default pose outside the limits of {}",
            JOINT_NAMES[j]
        );
    }
}

#[test]
fn collision_groups_cover_every_part() {
    let m = RobotModel::go2().unwrap();
    let count = |g: LinkGroup| {
        m.links()
            .iter()
            .flat_map(|l| &l.shapes)
            .filter(|s| s.group == g)
            .count()
    };
    assert_eq!(count(LinkGroup::Base), 1);
    assert_eq!(count(LinkGroup::Head), 2);
    assert_eq!(count(LinkGroup::Hip), 4);
    assert_eq!(count(LinkGroup::Thigh), 4);
    assert_eq!(count(LinkGroup::Calf), 12);
    assert_eq!(count(LinkGroup::Foot), 4);
    assert_eq!(m.urdf_text(), GO2);
}

fn error_of(text: &str) -> String {
    RobotModel::from_urdf_str(text)
        .expect_err("the URDF should be rejected")
        .to_string()
}

#[test]
fn malformed_xml_is_a_parse_error() {
    let text = GO2.replacen("</robot>", "", 1);
    let err = RobotModel::from_urdf_str(&text).err().unwrap();
    assert!(matches!(err, ModelError::Parse(_)), "{err}");
}

#[test]
fn a_missing_joint_is_named() {
    // Turn the knee of the rear right leg into a fixed joint: the model loses RR_calf_joint.
    let text = GO2.replace(
        r#"<joint name="RR_calf_joint" type="revolute">"#,
        r#"<joint name="RR_knee" type="fixed">"#,
    );
    assert_eq!(
        error_of(&text),
        "URDF has no joint named `RR_calf_joint` (the Go2 model needs all 12 leg joints)"
    );
}

#[test]
fn a_dangling_link_reference_is_named() {
    let text = GO2.replace(r#"<child link="FL_foot"/>"#, r#"<child link="FL_paw"/>"#);
    assert_eq!(
        error_of(&text),
        "joint `FL_foot_joint` refers to link `FL_paw`, which the URDF does not define"
    );
}

#[test]
fn a_mesh_collision_is_named() {
    let text = GO2.replacen(
        r#"<box size="0.3762 0.0935 0.114"/>"#,
        r#"<mesh filename="base.dae"/>"#,
        2,
    );
    assert!(error_of(&text).starts_with("link `base`: mesh collision `base.dae`"));
}

#[test]
fn an_unknown_moving_joint_is_named() {
    let text = GO2.replace(
        r#"<joint name="imu_joint" type="fixed">"#,
        r#"<joint name="imu_joint" type="continuous">"#,
    );
    assert!(
        error_of(&text).starts_with("joint `imu_joint`: has type Continuous"),
        "{}",
        error_of(&text)
    );
}

#[test]
fn a_missing_file_is_named() {
    let err = RobotModel::from_urdf_file(std::path::Path::new("/no/such/go2.urdf"))
        .err()
        .unwrap();
    assert!(err.to_string().contains("/no/such/go2.urdf"), "{err}");
}
