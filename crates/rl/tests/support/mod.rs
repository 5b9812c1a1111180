//! Shared helpers of the evaluation tests: small ONNX policies built in Rust (no Python), and
//! the policy card the exporter would write for them.
#![allow(dead_code)]

use prost::Message;
use stairdog_rl::EnvCfg;
use stairdog_rl::obs::ObsLayout;
use stairdog_sim::RobotModel;
use std::path::{Path, PathBuf};
use tract_onnx::pb;

/// A fresh, empty folder under the system temp dir.
pub fn tmpdir(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("stairdog-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn value_info(name: &str, dims: &[Option<i64>]) -> pb::ValueInfoProto {
    use pb::tensor_shape_proto::{Dimension, dimension::Value};
    let dim = dims
        .iter()
        .map(|d| Dimension {
            value: Some(match d {
                Some(v) => Value::DimValue(*v),
                None => Value::DimParam("batch".into()),
            }),
            ..Default::default()
        })
        .collect();
    pb::ValueInfoProto {
        name: name.into(),
        r#type: Some(pb::TypeProto {
            value: Some(pb::type_proto::Value::TensorType(pb::type_proto::Tensor {
                elem_type: pb::tensor_proto::DataType::Float as i32,
                shape: Some(pb::TensorShapeProto { dim }),
            })),
            ..Default::default()
        }),
        ..Default::default()
    }
}

fn tensor(name: &str, dims: &[i64], data: &[f32]) -> pb::TensorProto {
    pb::TensorProto {
        name: name.into(),
        dims: dims.to_vec(),
        data_type: pb::tensor_proto::DataType::Float as i32,
        float_data: data.to_vec(),
        ..Default::default()
    }
}

/// Deterministic weights of the test policy: `w[o][i]`, `b[o]`, small enough that actions stay
/// well inside the action clip.
pub fn weights(in_dim: usize, scale: f32) -> (Vec<f32>, Vec<f32>) {
    let w = (0..12 * in_dim)
        .map(|k| scale * ((k * 7919 % 1009) as f32 / 1009.0 - 0.5))
        .collect();
    let b = (0..12).map(|o| scale * 0.1 * (o as f32 - 5.5)).collect();
    (w, b)
}

/// `actions = tanh(obs W^T + b)` as an ONNX file: input `obs [batch, in_dim]`, output
/// `actions [batch, 12]`; `scale` scales the weights (0 = a policy that outputs zeros).
pub fn write_tanh_policy(path: &Path, in_dim: usize, scale: f32, metadata: Option<&str>) {
    let (w, b) = weights(in_dim, scale);
    let node = |op: &str, inputs: &[&str], output: &str, attribute: Vec<pb::AttributeProto>| {
        pb::NodeProto {
            input: inputs.iter().map(|s| s.to_string()).collect(),
            output: vec![output.into()],
            op_type: op.into(),
            name: output.into(),
            attribute,
            ..Default::default()
        }
    };
    let trans_b = pb::AttributeProto {
        name: "transB".into(),
        r#type: pb::attribute_proto::AttributeType::Int as i32,
        i: 1,
        ..Default::default()
    };
    let graph = pb::GraphProto {
        name: "test_policy".into(),
        node: vec![
            node("Gemm", &["obs", "W", "b"], "pre", vec![trans_b]),
            node("Tanh", &["pre"], "actions", vec![]),
        ],
        initializer: vec![
            tensor("W", &[12, in_dim as i64], &w),
            tensor("b", &[12], &b),
        ],
        input: vec![value_info("obs", &[None, Some(in_dim as i64)])],
        output: vec![value_info("actions", &[None, Some(12)])],
        ..Default::default()
    };
    let model = pb::ModelProto {
        ir_version: 8,
        opset_import: vec![pb::OperatorSetIdProto {
            domain: String::new(),
            version: 13,
        }],
        producer_name: "stairdog-tests".into(),
        graph: Some(graph),
        metadata_props: metadata
            .map(|m| {
                vec![pb::StringStringEntryProto {
                    key: "stairdog_policy".into(),
                    value: m.into(),
                }]
            })
            .unwrap_or_default(),
        ..Default::default()
    };
    std::fs::write(path, model.encode_to_vec()).unwrap();
}

/// The reference output of [`write_tanh_policy`] for one observation row.
pub fn tanh_policy_reference(obs: &[f32], scale: f32) -> Vec<f32> {
    let (w, b) = weights(obs.len(), scale);
    (0..12)
        .map(|o| {
            let s: f64 = (0..obs.len())
                .map(|i| w[o * obs.len() + i] as f64 * obs[i] as f64)
                .sum();
            (s + b[o] as f64).tanh() as f32
        })
        .collect()
}

/// The card `python -m stairdog.export` would write for a policy of the real env under `cfg`
/// (its resolved TOML recorded as the training config).
pub fn card_json(cfg: &EnvCfg) -> serde_json::Value {
    let layout = ObsLayout::default();
    let model = RobotModel::go2().unwrap();
    serde_json::json!({
        "format": "stairdog-policy/1",
        "onnx": "policy.onnx",
        "obs_layout": layout.segments().iter()
            .map(|s| serde_json::json!({"name": s.name, "offset": s.offset, "size": s.size}))
            .collect::<Vec<_>>(),
        "obs_dim": layout.dim(),
        "proprio_dim": layout.proprio_dim(),
        "height_map_shape": [1, 21, 21],
        "action_dim": 12,
        "action_scale": cfg.action.scale,
        "default_joint_pos": model.default_pose(),
        "joint_names": model.joint_names(),
        "step_dt": cfg.step_dt_s(),
        "obs_normalization_in_graph": false,
        "source_checkpoint": "tests",
        "iteration": 0,
        "env_steps": 0,
        "opset": 13,
        "config_toml": cfg.to_toml(),
    })
}

/// Write a test policy and its sidecar card `<stem>.json` into `dir`; returns the ONNX path.
pub fn write_policy_with_card(dir: &Path, stem: &str, scale: f32, cfg: &EnvCfg) -> PathBuf {
    let onnx = dir.join(format!("{stem}.onnx"));
    write_tanh_policy(&onnx, 521, scale, None);
    let card = card_json(cfg);
    std::fs::write(
        onnx.with_extension("json"),
        serde_json::to_string_pretty(&card).unwrap(),
    )
    .unwrap();
    onnx
}

/// A short-episode env config for tests (time-outs after `episode_s`).
pub fn short_cfg(episode_s: f32) -> EnvCfg {
    let mut cfg = EnvCfg::default();
    cfg.task.episode_length_s = episode_s;
    cfg
}
