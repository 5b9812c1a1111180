//! One MCAP file of recorded episodes: channels, and the messages of one episode laid out on the
//! file's simulated-time axis.

use super::frame::{Event, Frame};
use super::scalars::{self, StepScalars};
use super::scene::{self, stamp};
use super::tf_tree::{Iso, TfTree};
use super::{RecordMeta, ros2};
use crate::bank::TerrainSlot;
use crate::geom::{wrap_angle, yaw_of};
use foxglove::Encode;
use foxglove::messages::{
    FrameTransform, FrameTransforms, JointState, JointStates, Quaternion, SceneUpdate, Vector3,
};
use stairdog_terrain::Pose2;
use std::collections::BTreeMap;
use std::fs::File;
use std::io::BufWriter;
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// Topic of the robot's transforms.
pub const TF_TOPIC: &str = "/tf";
/// Topic of the staircase and robot primitives.
pub const SCENE_TOPIC: &str = "/scene";
/// Topic of the goal marker.
pub const GOAL_TOPIC: &str = "/goal";
/// Topic of the centerline marker.
pub const CENTERLINE_TOPIC: &str = "/centerline";
/// Topic of the observed waypoint's marker (shown while the policy observes a centerline
/// waypoint instead of the goal, `obs.goal_lookahead_m`).
pub const WAYPOINT_TOPIC: &str = "/waypoint";
/// Topic of the joint states.
pub const JOINTS_TOPIC: &str = "/joint_states";
/// Topic of the URDF (ROS 2 `std_msgs/msg/String`).
pub const ROBOT_DESCRIPTION_TOPIC: &str = "/robot_description";

/// Simulated time between two recorded episodes, ns.
const EPISODE_GAP_NS: u64 = 1_000_000_000;

type Res<T = ()> = Result<T, String>;

/// Channel ids in the file.
struct Channels {
    tf: u16,
    scene: u16,
    goal: u16,
    centerline: u16,
    waypoint: u16,
    joints: u16,
    step: u16,
    robot_description: u16,
}

/// An open recording.
pub struct McapFile {
    w: mcap::Writer<BufWriter<File>>,
    ch: Channels,
    seq: BTreeMap<u16, u32>,
    meta: Arc<RecordMeta>,
    tree: TfTree,
    /// Where the next episode starts on the file's time axis, ns.
    cursor_ns: u64,
    buf: Vec<u8>,
    /// The file being written; renamed to `meta.path` by `finish`, so a recording that was
    /// never finished (the process killed) is never mistaken for one.
    partial: PathBuf,
}

/// `dir/.name.partial` for `dir/name`.
fn partial_path(path: &Path) -> PathBuf {
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    path.with_file_name(format!(".{name}.partial"))
}

fn add_typed<T: Encode>(w: &mut mcap::Writer<BufWriter<File>>, topic: &str) -> Res<u16> {
    let s = T::get_schema().ok_or_else(|| format!("{topic}: message type has no schema"))?;
    let sid = w
        .add_schema(&s.name, &s.encoding, &s.data)
        .map_err(|e| e.to_string())?;
    w.add_channel(sid, topic, &T::get_message_encoding(), &BTreeMap::new())
        .map_err(|e| e.to_string())
}

impl McapFile {
    /// Start the file (as `.<name>.partial` beside it, renamed over any file of the same name
    /// when finished) and write its header, channels, run metadata and the robot description.
    pub fn create(meta: Arc<RecordMeta>) -> Res<McapFile> {
        let path = &meta.path;
        let io = |e: std::io::Error| format!("{}: {e}", path.display());
        if let Some(dir) = path.parent() {
            std::fs::create_dir_all(dir).map_err(io)?;
        }
        let partial = partial_path(path);
        let file = File::create(&partial).map_err(io)?;
        let mut w = mcap::WriteOptions::new()
            .compression(Some(mcap::Compression::Zstd))
            .library(format!("stairdog-eval/{}", env!("CARGO_PKG_VERSION")))
            .create(BufWriter::new(file))
            .map_err(|e| e.to_string())?;
        let tree = TfTree::new(&meta.model)?;
        let step_schema = w
            .add_schema(
                scalars::SCHEMA_NAME,
                "jsonschema",
                &scalars::schema(&meta.term_names),
            )
            .map_err(|e| e.to_string())?;
        let rd_schema = w
            .add_schema(
                ros2::STRING_SCHEMA_NAME,
                "ros2msg",
                ros2::STRING_SCHEMA.as_bytes(),
            )
            .map_err(|e| e.to_string())?;
        let no_meta = BTreeMap::new();
        let ch = Channels {
            tf: add_typed::<FrameTransforms>(&mut w, TF_TOPIC)?,
            scene: add_typed::<SceneUpdate>(&mut w, SCENE_TOPIC)?,
            goal: add_typed::<SceneUpdate>(&mut w, GOAL_TOPIC)?,
            centerline: add_typed::<SceneUpdate>(&mut w, CENTERLINE_TOPIC)?,
            waypoint: add_typed::<SceneUpdate>(&mut w, WAYPOINT_TOPIC)?,
            joints: add_typed::<JointStates>(&mut w, JOINTS_TOPIC)?,
            step: w
                .add_channel(step_schema, scalars::TOPIC, "json", &no_meta)
                .map_err(|e| e.to_string())?,
            robot_description: w
                .add_channel(rd_schema, ROBOT_DESCRIPTION_TOPIC, "cdr", &no_meta)
                .map_err(|e| e.to_string())?,
        };
        w.write_metadata(&mcap::records::Metadata {
            name: "stairdog_eval".into(),
            metadata: meta.metadata(),
        })
        .map_err(|e| e.to_string())?;
        let mut f = McapFile {
            w,
            ch,
            seq: BTreeMap::new(),
            meta,
            tree,
            cursor_ns: 0,
            buf: Vec::with_capacity(16 * 1024),
            partial,
        };
        let urdf = ros2::string_cdr(f.meta.model.urdf_text());
        f.put_raw(f.ch.robot_description, 0, urdf)?;
        Ok(f)
    }

    fn put_raw(&mut self, channel: u16, ns: u64, data: Vec<u8>) -> Res {
        let seq = self.seq.entry(channel).or_insert(0);
        *seq += 1;
        let header = mcap::records::MessageHeader {
            channel_id: channel,
            sequence: *seq,
            log_time: ns,
            publish_time: ns,
        };
        self.w
            .write_to_known_channel(&header, &data)
            .map_err(|e| e.to_string())
    }

    fn put<T: Encode>(&mut self, channel: u16, ns: u64, msg: &T) -> Res {
        let mut buf = std::mem::take(&mut self.buf);
        buf.clear();
        msg.encode(&mut buf).map_err(|e| e.to_string())?;
        let seq = self.seq.entry(channel).or_insert(0);
        *seq += 1;
        let header = mcap::records::MessageHeader {
            channel_id: channel,
            sequence: *seq,
            log_time: ns,
            publish_time: ns,
        };
        let out = self
            .w
            .write_to_known_channel(&header, &buf)
            .map_err(|e| e.to_string());
        self.buf = buf;
        out
    }

    /// Write one episode's events (a `Start`, its `Step`s, and an `End` unless it was cut short)
    /// from the current time cursor, then end the chunk so the episode is on disk.
    pub fn write_episode(&mut self, events: &[Event]) -> Res {
        let Some(Event::Start {
            episode,
            slot,
            goal,
            frame,
        }) = events.first()
        else {
            return Ok(());
        };
        let t0 = self.cursor_ns;
        let dt_ns = (self.meta.step_dt_s as f64 * 1e9).round() as u64;
        let terrain = &slot.terrain;
        let tol = self.meta.goal_pos_tolerance_m;
        self.put(
            self.ch.scene,
            t0,
            &scene::scene(t0, terrain, &self.meta.model),
        )?;
        self.put(self.ch.goal, t0, &scene::goal(t0, terrain, *goal, tol))?;
        self.put(self.ch.centerline, t0, &scene::centerline(t0, terrain))?;
        // The spawn clears a waypoint left by the episode before; later frames write it while
        // one is observed and clear it once the goal is.
        let mut shown = true;
        self.waypoint(terrain, *goal, frame.shown_goal, &mut shown, t0)?;
        self.frame(*episode, slot, *goal, frame, t0)?;
        let mut last_ns = t0;
        for e in &events[1..] {
            match e {
                Event::Step { frame, .. } => {
                    last_ns = t0 + frame.step as u64 * dt_ns;
                    self.waypoint(terrain, *goal, frame.shown_goal, &mut shown, last_ns)?;
                    self.frame(*episode, slot, *goal, frame, last_ns)?;
                }
                Event::End {
                    steps,
                    reward,
                    terms,
                    stats,
                    ..
                } => {
                    last_ns = t0 + *steps as u64 * dt_ns;
                    let reason = serde_json::to_value(stats.reason).map_err(|e| e.to_string())?;
                    let rec = StepScalars {
                        episode: *episode,
                        step: *steps,
                        t_s: *steps as f64 * self.meta.step_dt_s as f64,
                        reward: *reward,
                        reward_terms: self.terms(terms),
                        goal_distance_m: stats.pos_error_m,
                        heading_error_rad: stats.heading_error_rad,
                        in_goal: stats.success,
                        done: true,
                        success: stats.success,
                        end_reason: reason.as_str(),
                        ..self.scalars_base(*episode)
                    };
                    let json = serde_json::to_vec(&rec).map_err(|e| e.to_string())?;
                    self.put_raw(self.ch.step, last_ns, json)?;
                }
                Event::Start { .. } => return Err("two starts in one episode".into()),
            }
        }
        self.cursor_ns = last_ns + EPISODE_GAP_NS;
        self.w.flush().map_err(|e| e.to_string())
    }

    /// `/waypoint` for a frame whose observation shows `seen`: the marker there when it is not
    /// the goal, a deletion when it is and a marker is `shown`.
    fn waypoint(
        &mut self,
        terrain: &stairdog_terrain::Terrain,
        goal: Pose2,
        seen: Pose2,
        shown: &mut bool,
        ns: u64,
    ) -> Res {
        if seen != goal {
            *shown = true;
            self.put(self.ch.waypoint, ns, &scene::waypoint(ns, terrain, seen))
        } else if *shown {
            *shown = false;
            self.put(self.ch.waypoint, ns, &scene::no_waypoint(ns))
        } else {
            Ok(())
        }
    }

    fn terms<'a>(&'a self, values: &[f32]) -> BTreeMap<&'a str, f32> {
        self.meta
            .term_names
            .iter()
            .copied()
            .zip(values.iter().copied())
            .collect()
    }

    /// The fields that do not depend on the state.
    fn scalars_base(&self, episode: usize) -> StepScalars<'_> {
        StepScalars {
            episode,
            step: 0,
            t_s: 0.0,
            terrain: self.meta.terrain.name(),
            level: self.meta.level,
            riser_m: self.meta.riser_m,
            reward: 0.0,
            reward_terms: BTreeMap::new(),
            tau_nm: [0.0; 12],
            power_w: 0.0,
            signed_power_w: 0.0,
            goal_distance_m: 0.0,
            heading_error_rad: 0.0,
            centerline_distance_m: 0.0,
            base_height_m: 0.0,
            speed_mps: 0.0,
            in_goal: false,
            done: false,
            success: false,
            end_reason: None,
        }
    }

    fn frame(
        &mut self,
        episode: usize,
        slot: &Arc<TerrainSlot>,
        goal: Pose2,
        f: &Frame,
        ns: u64,
    ) -> Res {
        let ts = Some(stamp(ns));
        let bodies: Vec<Iso> = f.bodies.iter().map(Iso::from_pose).collect();
        let tf = FrameTransforms {
            transforms: self
                .tree
                .transforms(&bodies)
                .map(|(parent, child, iso)| FrameTransform {
                    timestamp: ts,
                    parent_frame_id: parent.into(),
                    child_frame_id: child.into(),
                    translation: Some(Vector3 {
                        x: iso.t[0],
                        y: iso.t[1],
                        z: iso.t[2],
                    }),
                    rotation: Some(Quaternion {
                        x: iso.q[0],
                        y: iso.q[1],
                        z: iso.q[2],
                        w: iso.q[3],
                    }),
                })
                .collect(),
        };
        self.put(self.ch.tf, ns, &tf)?;
        let joints = JointStates {
            timestamp: ts,
            joints: (0..12)
                .map(|j| JointState {
                    name: self.meta.model.joint_names()[j].clone(),
                    position: Some(f.q[j] as f64),
                    velocity: Some(f.qd[j] as f64),
                    acceleration: None,
                    effort: Some(f.tau[j] as f64),
                })
                .collect(),
        };
        self.put(self.ch.joints, ns, &joints)?;
        let base = &f.bodies[0];
        let [bx, by, bz] = base.translation;
        let yaw_err = wrap_angle(goal.yaw - yaw_of(base.rotation)).abs();
        let d_goal = (goal.x - bx).hypot(goal.y - by);
        let rec = StepScalars {
            step: f.step,
            t_s: f.step as f64 * self.meta.step_dt_s as f64,
            reward: f.reward,
            reward_terms: self.terms(&f.terms),
            tau_nm: f.tau,
            power_w: f.abs_power_w,
            signed_power_w: f.power_w,
            goal_distance_m: d_goal,
            heading_error_rad: yaw_err,
            centerline_distance_m: slot.terrain.centerline().project(bx, by).distance,
            base_height_m: bz,
            speed_mps: f.lin_vel_w[0].hypot(f.lin_vel_w[1]),
            in_goal: d_goal < self.meta.goal_pos_tolerance_m
                && yaw_err < self.meta.goal_yaw_tolerance_rad,
            ..self.scalars_base(episode)
        };
        let json = serde_json::to_vec(&rec).map_err(|e| e.to_string())?;
        self.put_raw(self.ch.step, ns, json)
    }

    /// Write the summary, close the file and move it to its name (atomically: a reader sees a
    /// complete recording or none).
    pub fn finish(mut self) -> Res {
        let io = |e: std::io::Error| format!("{}: {e}", self.meta.path.display());
        self.w.finish().map_err(|e| e.to_string())?;
        let inner = self.w.into_inner();
        let file = inner.into_inner().map_err(|e| io(e.into_error()))?;
        file.sync_all().map_err(io)?;
        drop(file);
        std::fs::rename(&self.partial, &self.meta.path).map_err(io)
    }
}
