//! MCAP recording of evaluation episodes, for replay in Foxglove and Rerun.
//!
//! The evaluation loop hands a [`Frame`] (a ~1 KB copy of the state) of each recorded env to a
//! [`Recorder`] after every control step; a writer thread encodes and writes them, so the loop
//! never waits on encoding or the disk (only on a full queue). Episodes run in parallel but are
//! written one after another on the file's time axis (simulated time, 1 s apart), in episode
//! order, so files are identical from run to run. Each episode ends its own zstd chunk: a
//! run killed mid-file leaves every finished episode readable; a run stopped by Ctrl-C or
//! SIGTERM closes its files properly.
//!
//! Channels (protobuf Foxglove schemas unless noted): `/tf` (`foxglove.FrameTransforms`:
//! `world -> base`, then every URDF joint), `/scene` (`foxglove.SceneUpdate`: staircase mesh and
//! the robot's collision primitives locked to their frames), `/goal`, `/centerline`, `/waypoint`
//! (`foxglove.SceneUpdate` markers; the waypoint while the policy observes one instead of the goal), `/joint_states` (`foxglove.JointStates`), `/eval/step`
//! (JSON with a JSON Schema: reward terms, torques, power, distances, level, success) and
//! `/robot_description` (the URDF as a ROS 2 `std_msgs/msg/String`, CDR).

mod file;
mod frame;
mod ros2;
pub mod scalars;
mod scene;
pub mod tf_tree;

pub use file::{
    CENTERLINE_TOPIC, GOAL_TOPIC, JOINTS_TOPIC, ROBOT_DESCRIPTION_TOPIC, SCENE_TOPIC, TF_TOPIC,
    WAYPOINT_TOPIC,
};
pub use frame::{Event, Frame};

use file::McapFile;
use stairdog_sim::RobotModel;
use stairdog_terrain::TerrainKind;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::mpsc::{Receiver, SyncSender, sync_channel};
use std::thread::JoinHandle;

/// Events queued between the evaluation loop and the writer before the loop waits.
const QUEUE_EVENTS: usize = 8192;

/// What a recording is of.
#[derive(Clone, Debug)]
pub struct RecordMeta {
    /// The file to write.
    pub path: PathBuf,
    /// Stair type.
    pub terrain: TerrainKind,
    /// Test level, 1-based.
    pub level: usize,
    /// Riser height, m.
    pub riser_m: f32,
    /// Policy file.
    pub policy: String,
    /// Evaluation seed.
    pub seed: u64,
    /// Episodes to record.
    pub episodes: usize,
    /// Control period, s.
    pub step_dt_s: f32,
    /// Goal position tolerance, m.
    pub goal_pos_tolerance_m: f32,
    /// Goal yaw tolerance, rad.
    pub goal_yaw_tolerance_rad: f32,
    /// Active reward terms, in the env's order.
    pub term_names: Vec<&'static str>,
    /// The robot.
    pub model: Arc<RobotModel>,
}

impl RecordMeta {
    /// The file's MCAP metadata record (`stairdog_eval`).
    fn metadata(&self) -> BTreeMap<String, String> {
        [
            ("terrain", self.terrain.name().to_string()),
            ("level", self.level.to_string()),
            ("riser_m", self.riser_m.to_string()),
            ("policy", self.policy.clone()),
            ("seed", self.seed.to_string()),
            ("episodes", self.episodes.to_string()),
            ("step_dt_s", self.step_dt_s.to_string()),
            (
                "goal_pos_tolerance_m",
                self.goal_pos_tolerance_m.to_string(),
            ),
            (
                "goal_yaw_tolerance_rad",
                self.goal_yaw_tolerance_rad.to_string(),
            ),
        ]
        .into_iter()
        .map(|(k, v)| (k.to_string(), v))
        .collect()
    }
}

/// A recording in progress: the sending side of the writer thread.
pub struct Recorder {
    tx: Option<SyncSender<Event>>,
    thread: Option<JoinHandle<Result<(), String>>>,
    episodes: usize,
    path: PathBuf,
}

impl Recorder {
    /// Open `meta.path` and start the writer thread.
    pub fn start(meta: RecordMeta) -> Result<Recorder, String> {
        let episodes = meta.episodes;
        let path = meta.path.clone();
        let file = McapFile::create(Arc::new(meta))?;
        let (tx, rx) = sync_channel(QUEUE_EVENTS);
        let thread = std::thread::Builder::new()
            .name("stairdog-mcap".into())
            .spawn(move || write_loop(file, rx, episodes))
            .map_err(|e| format!("cannot start the MCAP writer thread: {e}"))?;
        Ok(Recorder {
            tx: Some(tx),
            thread: Some(thread),
            episodes,
            path,
        })
    }

    /// Whether episode number `episode` is recorded.
    pub fn wants(&self, episode: usize) -> bool {
        episode < self.episodes
    }

    /// The file being written.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Queue an event (dropped if the writer has already failed: `finish` reports why).
    pub fn send(&self, event: Event) {
        if let Some(tx) = &self.tx {
            let _ = tx.send(event);
        }
    }

    /// Write what is still queued (episodes cut short included), close the file and report any
    /// write error.
    pub fn finish(mut self) -> Result<PathBuf, String> {
        self.close()?;
        Ok(self.path.clone())
    }

    fn close(&mut self) -> Result<(), String> {
        drop(self.tx.take());
        match self.thread.take() {
            Some(t) => t
                .join()
                .map_err(|_| "the MCAP writer thread panicked".to_string())?
                .map_err(|e| format!("{}: {e}", self.path.display())),
            None => Ok(()),
        }
    }
}

impl Drop for Recorder {
    fn drop(&mut self) {
        // Dropped on an error path: still leave a well-formed file.
        let _ = self.close();
    }
}

/// Buffer events per episode; write episode k once it and every episode before it are complete.
/// When the queue closes, write what remains in order and finish the file.
fn write_loop(mut file: McapFile, rx: Receiver<Event>, episodes: usize) -> Result<(), String> {
    let mut pending: BTreeMap<usize, Vec<Event>> = BTreeMap::new();
    let mut next = 0usize;
    let mut complete = vec![false; episodes];
    for event in rx {
        let k = event.episode();
        if k >= episodes || complete[k] {
            // not recorded, or a retry of an episode that ended with non-finite physics
            continue;
        }
        let ends = matches!(event, Event::End { .. });
        pending.entry(k).or_default().push(event);
        if ends {
            complete[k] = true;
        }
        while next < episodes && complete[next] {
            if let Some(events) = pending.remove(&next) {
                file.write_episode(&events)?;
            }
            next += 1;
        }
    }
    for events in pending.into_values() {
        file.write_episode(&events)?;
    }
    file.finish()
}
