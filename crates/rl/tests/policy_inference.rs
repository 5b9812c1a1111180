//! The ONNX policy runner: tract's output equals a hand computation for any batch size and
//! thread count, and every way a policy file can be unusable is an error that names the file
//! and what is wrong.

mod support;

use stairdog_rl::EnvCfg;
use stairdog_rl::obs::ObsLayout;
use stairdog_rl::policy::{OnnxPolicy, PolicyError};
use stairdog_sim::RobotModel;
use support::*;

fn obs_batch(n: usize, d: usize) -> Vec<f32> {
    (0..n * d)
        .map(|k| ((k * 2654435761usize) % 2000) as f32 / 1000.0 - 1.0)
        .collect()
}

#[test]
fn tract_matches_a_hand_computed_layer_for_any_batch() {
    let dir = tmpdir("policy-ref");
    let path = write_policy_with_card(&dir, "p", 0.05, &EnvCfg::default());
    let p = OnnxPolicy::load(&path).unwrap();
    assert_eq!((p.obs_dim(), p.action_dim()), (521, 12));
    for n in [1, 3, 64, 130] {
        let obs = obs_batch(n, 521);
        let mut got = vec![0.0; n * 12];
        p.act(&obs, &mut got).unwrap();
        let mut worst = 0.0f32;
        for r in 0..n {
            let want = tanh_policy_reference(&obs[r * 521..(r + 1) * 521], 0.05);
            for (a, b) in got[r * 12..(r + 1) * 12].iter().zip(&want) {
                worst = worst.max((a - b).abs());
            }
        }
        assert!(worst < 1e-5, "batch {n}: max |tract - reference| = {worst}");
        assert!(
            got.iter().any(|a| a.abs() > 0.05),
            "a trivially small output proves nothing"
        );
    }
}

#[test]
fn chunked_parallel_inference_is_bitwise_independent_of_threads() {
    let dir = tmpdir("policy-par");
    let synthetic = write_policy_with_card(&dir, "p", 0.05, &EnvCfg::default());
    // The shipped policy: a real CNN + MLP with the fused `Elu`; 45 rows end in a padded leftover.
    let shipped =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../policies/stage1_pyramid.onnx");
    for (path, n) in [(synthetic, 300), (shipped, 45)] {
        let p = OnnxPolicy::load(&path).unwrap();
        let obs = obs_batch(n, 521);
        let run = |threads: usize| {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap();
            let mut a = vec![0.0; n * 12];
            pool.install(|| p.act_par(&obs, &mut a)).unwrap();
            a
        };
        let one = run(1);
        assert_eq!(one, run(2));
        assert_eq!(one, run(3));
        let mut seq = vec![0.0; n * 12];
        p.act(&obs, &mut seq).unwrap();
        assert_eq!(one, seq, "act_par's chunks are act's pieces");
    }
}

#[test]
fn the_card_is_read_from_the_graph_metadata_when_there_is_no_sidecar() {
    let dir = tmpdir("policy-meta");
    let card = card_json(&EnvCfg::default()).to_string();
    let path = dir.join("embedded.onnx");
    write_tanh_policy(&path, 521, 0.05, Some(&card));
    let p = OnnxPolicy::load(&path).unwrap();
    assert_eq!(p.card().obs_dim, 521);
}

fn load_err(path: &std::path::Path) -> String {
    OnnxPolicy::load(path).unwrap_err().to_string()
}

#[test]
fn missing_corrupt_and_misshapen_policies_are_named_errors() {
    let dir = tmpdir("policy-bad");
    let missing = dir.join("nope.onnx");
    let e = load_err(&missing);
    assert!(e.contains("nope.onnx") && e.contains("cannot read"), "{e}");

    let corrupt = dir.join("corrupt.onnx");
    std::fs::write(
        &corrupt,
        b"\x08\x07this is not a protobuf model\xff\xff\xff",
    )
    .unwrap();
    let e = load_err(&corrupt);
    assert!(
        e.contains("corrupt.onnx") && e.contains("not a usable ONNX graph"),
        "{e}"
    );

    let good = write_policy_with_card(&dir, "good", 0.05, &EnvCfg::default());
    let bytes = std::fs::read(&good).unwrap();
    let truncated = dir.join("truncated.onnx");
    std::fs::write(&truncated, &bytes[..bytes.len() / 2]).unwrap();
    std::fs::copy(
        good.with_extension("json"),
        truncated.with_extension("json"),
    )
    .unwrap();
    assert!(load_err(&truncated).contains("truncated.onnx"));

    let narrow = dir.join("narrow.onnx");
    write_tanh_policy(&narrow, 520, 0.05, None);
    std::fs::copy(good.with_extension("json"), narrow.with_extension("json")).unwrap();
    let e = load_err(&narrow);
    assert!(
        e.contains("[batch, 520]") && e.contains("[batch, 521]"),
        "{e}"
    );

    let cardless = dir.join("cardless.onnx");
    write_tanh_policy(&cardless, 521, 0.05, None);
    let e = load_err(&cardless);
    assert!(
        e.contains("no card") && e.contains("python -m stairdog.export"),
        "{e}"
    );

    let badcard = dir.join("badcard.onnx");
    write_tanh_policy(&badcard, 521, 0.05, None);
    std::fs::write(
        badcard.with_extension("json"),
        "{\"format\": \"stairdog-policy/1\"}",
    )
    .unwrap();
    let e = load_err(&badcard);
    assert!(
        e.contains("badcard.json") && e.contains("missing field"),
        "{e}"
    );
}

#[test]
fn a_policy_trained_with_another_layout_scale_or_pose_is_refused_naming_each_difference() {
    let dir = tmpdir("policy-mismatch");
    let cfg = EnvCfg::default();
    let path = write_policy_with_card(&dir, "other", 0.05, &cfg);
    let mut card = card_json(&cfg);
    card["obs_layout"][7]["name"] = "foot_height_rings".into();
    card["action_scale"] = 0.5.into();
    card["default_joint_pos"][1] = 0.9.into();
    std::fs::write(path.with_extension("json"), card.to_string()).unwrap();
    let p = OnnxPolicy::load(&path).unwrap();
    let model = RobotModel::go2().unwrap();
    let err = p
        .card()
        .check(&path, &ObsLayout::default(), &cfg, &model)
        .unwrap_err();
    let PolicyError::Mismatch { differences, .. } = &err else {
        panic!("{err}");
    };
    assert_eq!(differences.len(), 3, "{differences:?}");
    let text = err.to_string();
    for needle in [
        "other.onnx",
        "foot_height_rings",
        "action scale: policy 0.5 vs env action.scale 0.25",
        "default joint pose",
    ] {
        assert!(text.contains(needle), "{needle} not in: {text}");
    }
    // The matching card passes.
    std::fs::write(path.with_extension("json"), card_json(&cfg).to_string()).unwrap();
    let p = OnnxPolicy::load(&path).unwrap();
    assert!(
        p.card()
            .check(&path, &ObsLayout::default(), &cfg, &model)
            .is_ok()
    );
}

#[test]
fn wrong_buffer_sizes_are_errors_not_panics() {
    let dir = tmpdir("policy-sizes");
    let p = OnnxPolicy::load(write_policy_with_card(&dir, "p", 0.05, &EnvCfg::default())).unwrap();
    let mut a = vec![0.0; 12];
    assert!(matches!(
        p.act(&[0.0; 520], &mut a),
        Err(PolicyError::BadBatch { .. })
    ));
    let mut short = vec![0.0; 11];
    assert!(matches!(
        p.act(&[0.0; 521], &mut short),
        Err(PolicyError::BadBatch { .. })
    ));
}
