//! Which pose the observation's goal segment shows: the goal, or a waypoint on the centerline
//! ahead of the robot while the goal is farther along it (`ObsCfg::goal_lookahead_m`, ours).

use stairdog_terrain::{Centerline, Pose2};

/// The pose the policy observes as its goal from a base whose projection on `line` is at arc
/// length `base_s` (the env has it from its reward's projection, so none is made twice).
///
/// `goal_s` is the goal's arc length on `line`. With `lookahead_m > 0` and the goal more than
/// `lookahead_m` along the line from the base's own projection, this is the centerline point
/// `lookahead_m` from that projection towards the goal, facing the way the line is walked
/// there; otherwise (and always with `lookahead_m = 0`) the goal itself.
pub fn observed_goal(
    line: &Centerline,
    goal: Pose2,
    goal_s: f32,
    base_s: f32,
    lookahead_m: f32,
) -> Pose2 {
    let s = base_s;
    let ahead = goal_s - s;
    if lookahead_m <= 0.0 || ahead.abs() <= lookahead_m {
        return goal;
    }
    let target = s + lookahead_m.copysign(ahead);
    let [px, py, _] = line.point_at(target);
    let yaw = line.yaw_at(target);
    // Walking the line backwards (a goal below the base) faces the other way.
    let yaw = if ahead > 0.0 {
        yaw
    } else {
        crate::geom::wrap_angle(yaw + std::f32::consts::PI)
    };
    Pose2 { x: px, y: py, yaw }
}

#[cfg(test)]
mod tests {
    use super::*;
    use stairdog_terrain::{LevelSpec, Terrain, TerrainCfg, TerrainKind, generate};

    fn terrain(kind: TerrainKind) -> Terrain {
        generate(
            kind,
            LevelSpec::Test { level: 4 },
            &TerrainCfg::default(),
            5,
        )
        .unwrap()
    }

    fn top_goal(t: &Terrain) -> (Pose2, f32) {
        let line = t.centerline();
        let s = line.length() - 0.3;
        let [x, y, _] = line.point_at(s);
        let goal = Pose2 {
            x: x + 0.05,
            y,
            yaw: line.yaw_at(s),
        };
        (goal, line.project(goal.x, goal.y).s)
    }

    #[test]
    fn without_lookahead_the_goal_is_observed_from_anywhere() {
        let t = terrain(TerrainKind::Spiral);
        let (goal, gs) = top_goal(&t);
        let p = t.centerline().point_at(0.5);
        assert_eq!(
            observed_goal(
                t.centerline(),
                goal,
                gs,
                t.centerline().project(p[0], p[1]).s,
                0.0
            ),
            goal
        );
    }

    #[test]
    fn a_far_goal_is_observed_as_the_centerline_point_the_lookahead_ahead() {
        for kind in [
            TerrainKind::Straight,
            TerrainKind::LShaped,
            TerrainKind::Spiral,
        ] {
            let t = terrain(kind);
            let line = t.centerline();
            let (goal, gs) = top_goal(&t);
            let [x, y, _] = line.point_at(0.4);
            let w = observed_goal(line, goal, gs, line.project(x, y).s, 1.5);
            let on = line.project(w.x, w.y);
            assert!(
                on.distance < 1e-3,
                "{kind}: waypoint off the line by {}",
                on.distance
            );
            assert!(
                (on.s - 1.9).abs() < 1e-3,
                "{kind}: waypoint at s = {}",
                on.s
            );
            let dyaw = crate::geom::wrap_angle(w.yaw - line.yaw_at(1.9));
            assert!(dyaw.abs() < 1e-5, "{kind}: waypoint heading off by {dyaw}");
            // The goal is near the top: the waypoint is nearer and elsewhere.
            let d = |p: Pose2| (p.x - x).hypot(p.y - y);
            assert!(d(w) <= 1.5 + 1e-4, "{kind}: waypoint {} m away", d(w));
            assert!(
                d(goal) > d(w) + 0.5,
                "{kind}: goal {} m, waypoint {} m",
                d(goal),
                d(w)
            );
        }
    }

    #[test]
    fn within_the_lookahead_of_the_goal_the_goal_itself_is_observed() {
        let t = terrain(TerrainKind::Spiral);
        let line = t.centerline();
        let (goal, gs) = top_goal(&t);
        let [x, y, _] = line.point_at(gs - 1.0);
        assert_eq!(
            observed_goal(line, goal, gs, line.project(x, y).s, 1.5),
            goal
        );
    }

    #[test]
    fn a_goal_behind_the_base_gives_a_waypoint_behind_facing_back_down() {
        let t = terrain(TerrainKind::Straight);
        let line = t.centerline();
        let gs = 0.2;
        let [gx, gy, _] = line.point_at(gs);
        let goal = Pose2 {
            x: gx,
            y: gy,
            yaw: 0.0,
        };
        let [x, y, _] = line.point_at(3.0);
        let w = observed_goal(line, goal, gs, line.project(x, y).s, 1.0);
        assert!((line.project(w.x, w.y).s - 2.0).abs() < 1e-3);
        let back = crate::geom::wrap_angle(line.yaw_at(2.0) + std::f32::consts::PI);
        assert!(crate::geom::wrap_angle(w.yaw - back).abs() < 1e-5);
    }
}
