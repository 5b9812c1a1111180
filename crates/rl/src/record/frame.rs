//! What the recorder takes from an env each control step: a small copy of the state, so the
//! evaluation loop hands it over and moves on.

use crate::bank::TerrainSlot;
use crate::env::{Env, Shared};
use crate::episode::EpisodeStats;
use stairdog_sim::{NUM_BODIES, Pose};
use stairdog_terrain::Pose2;
use std::sync::Arc;

/// The state of one env after a control step (or at the spawn, step 0).
#[derive(Clone, Debug)]
pub struct Frame {
    /// Control steps since the episode started (0: the spawn state).
    pub step: u32,
    /// World pose of every simulated body, in `RobotModel::links()` order (base first).
    pub bodies: [Pose; NUM_BODIES],
    /// Base linear velocity, world frame, m/s.
    pub lin_vel_w: [f32; 3],
    /// Joint positions, rad.
    pub q: [f32; 12],
    /// Joint velocities, rad/s.
    pub qd: [f32; 12],
    /// Joint torques, N m.
    pub tau: [f32; 12],
    /// Mean over the control step of sum |tau * qd|, W.
    pub abs_power_w: f32,
    /// Mean over the control step of sum tau * qd, W.
    pub power_w: f32,
    /// Foot contacts FL, FR, RL, RR.
    pub feet_contact: [bool; 4],
    /// Reward of the step (0 at the spawn).
    pub reward: f32,
    /// Weighted reward of each active term for the step (zeros at the spawn).
    pub terms: Vec<f32>,
    /// The goal the policy observes in this state: the commanded goal, or with
    /// `obs.goal_lookahead_m` the centerline waypoint ahead.
    pub shown_goal: Pose2,
}

impl Frame {
    /// Copy the current state of `env`: `step` control steps into the episode, with the step's
    /// total `reward` (the per-term values come from the env).
    pub fn capture(env: &Env, sh: &Shared, step: u32, reward: f32) -> Frame {
        Frame::with_bodies(env, sh, env.world().body_poses(), step, reward)
    }

    /// As [`Frame::capture`], with the body poses given (another simulator's robot, whose state
    /// the env holds through [`Env::step_external`]) instead of read from the env's world.
    pub fn with_bodies(
        env: &Env,
        sh: &Shared,
        bodies: [Pose; NUM_BODIES],
        step: u32,
        reward: f32,
    ) -> Frame {
        let s = env.state();
        let terms = if step == 0 {
            vec![0.0; env.last_terms().len()]
        } else {
            env.last_terms().to_vec()
        };
        Frame {
            step,
            bodies,
            lin_vel_w: s.lin_vel_w,
            q: s.q,
            qd: s.qd,
            tau: s.tau,
            abs_power_w: s.abs_power_w,
            power_w: s.power_w,
            feet_contact: s.contact.feet,
            reward,
            terms,
            shown_goal: env.shown_goal(sh),
        }
    }
}

/// One recorder input, tagged with the episode's number in the (type, level).
pub enum Event {
    /// An episode began: its terrain, goal and spawn state.
    Start {
        /// Episode number.
        episode: usize,
        /// The terrain instance.
        slot: Arc<TerrainSlot>,
        /// The commanded goal.
        goal: Pose2,
        /// The spawn state (step 0).
        frame: Box<Frame>,
    },
    /// A control step that did not end the episode.
    Step {
        /// Episode number.
        episode: usize,
        /// The state after the step.
        frame: Box<Frame>,
    },
    /// The control step that ended the episode. The env has already reset, so only the
    /// step's reward terms and the episode's statistics are known, not its final pose.
    End {
        /// Episode number.
        episode: usize,
        /// Control steps of the episode.
        steps: u32,
        /// Reward of the last step.
        reward: f32,
        /// Weighted reward per term of the last step.
        terms: Vec<f32>,
        /// The episode's statistics.
        stats: Box<EpisodeStats>,
    },
}

impl std::fmt::Debug for Event {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let (kind, step) = match self {
            Event::Start { frame, .. } => ("Start", frame.step),
            Event::Step { frame, .. } => ("Step", frame.step),
            Event::End { steps, .. } => ("End", *steps),
        };
        write!(f, "{kind}(episode {}, step {step})", self.episode())
    }
}

impl Event {
    /// The start of episode `episode` on `env`, just reset to its spawn (its own world).
    pub fn start(env: &Env, sh: &Shared, episode: usize) -> Event {
        Event::Start {
            episode,
            slot: env.slot().clone(),
            goal: env.goal(),
            frame: Box::new(Frame::capture(env, sh, 0, 0.0)),
        }
    }

    /// The episode the event belongs to.
    pub fn episode(&self) -> usize {
        match self {
            Event::Start { episode, .. }
            | Event::Step { episode, .. }
            | Event::End { episode, .. } => *episode,
        }
    }
}
