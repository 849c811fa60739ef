//! Every message of a recording validates against its JSON schema: the official Foxglove
//! schemas in `shared/data/foxglove-schemas/` (the reference copy, read here, not the crate's
//! embedded one) and gasnav's own schemas.

#![allow(
    clippy::unwrap_used,
    clippy::expect_used,
    reason = "test helpers abort on failure"
)]

mod common;

use std::collections::BTreeMap;
use std::io::Cursor;
use std::path::PathBuf;

use gasnav_record::schemas::{self, topics};
use gasnav_record::{RecordConfig, RecordWriter};
use serde_json::Value;

fn reference_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../../shared/data/foxglove-schemas")
}

fn reference_schema(name: &str) -> Option<String> {
    let file = name.strip_prefix("foxglove.")?;
    let path = reference_dir().join(format!("{file}.json"));
    Some(std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display())))
}

fn recording() -> Vec<u8> {
    let mut w = RecordWriter::new(Cursor::new(Vec::new()), RecordConfig::default()).unwrap();
    for i in 0..3 {
        w.write_episode(&common::rich_episode(i, 8)).unwrap();
    }
    w.finish_into_inner().unwrap().0.into_inner()
}

#[test]
fn embedded_foxglove_schemas_are_faithful_copies() {
    for s in schemas::ALL_SCHEMAS {
        if let Some(reference) = reference_schema(s.name) {
            assert_eq!(s.json, reference, "{} differs from the reference", s.name);
        }
    }
    let licence = std::fs::read_to_string(reference_dir().join("LICENSE.MIT")).unwrap();
    assert_eq!(schemas::FOXGLOVE_SCHEMA_LICENSE, licence);
}

#[test]
fn every_written_message_validates_against_its_schema() {
    let bytes = recording();
    let mut validators: BTreeMap<String, jsonschema::Validator> = BTreeMap::new();
    let mut counts: BTreeMap<String, usize> = BTreeMap::new();
    for message in mcap::MessageStream::new(&bytes).unwrap() {
        let message = message.unwrap();
        let channel = &message.channel;
        assert_eq!(channel.message_encoding, "json");
        let schema = channel.schema.as_ref().expect("every channel has a schema");
        assert_eq!(schema.encoding, "jsonschema");
        let expected = topics::ALL
            .iter()
            .find(|(t, _)| *t == channel.topic)
            .map(|(_, s)| s.name)
            .expect("a gasnav topic");
        assert_eq!(schema.name, expected);
        let validator = validators.entry(schema.name.clone()).or_insert_with(|| {
            let text = reference_schema(&schema.name)
                .unwrap_or_else(|| String::from_utf8(schema.data.to_vec()).unwrap());
            jsonschema::validator_for(&serde_json::from_str(&text).unwrap()).unwrap()
        });
        let value: Value = serde_json::from_slice(&message.data).unwrap();
        let errors: Vec<String> = validator
            .iter_errors(&value)
            .map(|e| e.to_string())
            .collect();
        assert!(
            errors.is_empty(),
            "{} message invalid: {errors:?}",
            channel.topic
        );
        *counts.entry(channel.topic.clone()).or_default() += 1;
    }
    for (topic, _) in topics::ALL {
        assert!(
            counts.get(topic).copied().unwrap_or(0) > 0,
            "no message on {topic}"
        );
    }
    // 3 episodes x 8 steps: two transforms per step, one cloud, scene, gas and reward.
    assert_eq!(counts[topics::EPISODE], 3);
    assert_eq!(counts[topics::TF], 48);
    assert_eq!(counts[topics::CLOUD], 24);
    assert_eq!(counts[topics::GAS], 24);
}

#[test]
fn the_validator_rejects_a_broken_message() {
    // Negative control: the validation above would catch a schema violation.
    let text = reference_schema("foxglove.FrameTransform").unwrap();
    let v = jsonschema::validator_for(&serde_json::from_str(&text).unwrap()).unwrap();
    let bad = serde_json::json!({
        "timestamp": {"sec": 1, "nsec": 2_000_000_000u64},
        "parent_frame_id": "map", "child_frame_id": "base_link",
        "translation": {"x": 0.0, "y": 0.0, "z": 0.0},
        "rotation": {"x": 0.0, "y": 0.0, "z": 0.0}
    });
    assert!(v.iter_errors(&bad).count() >= 2);
}

#[test]
fn point_cloud_data_is_packed_float32_xyz() {
    let bytes = recording();
    let first = mcap::MessageStream::new(&bytes)
        .unwrap()
        .map(Result::unwrap)
        .find(|m| m.channel.topic == topics::CLOUD)
        .unwrap();
    let v: Value = serde_json::from_slice(&first.data).unwrap();
    assert_eq!(v["frame_id"], "velodyne");
    assert_eq!(v["point_stride"], 12);
    let fields: Vec<(String, u64, u64)> = v["fields"]
        .as_array()
        .unwrap()
        .iter()
        .map(|f| {
            (
                f["name"].as_str().unwrap().to_owned(),
                f["offset"].as_u64().unwrap(),
                f["type"].as_u64().unwrap(),
            )
        })
        .collect();
    assert_eq!(
        fields,
        [("x".into(), 0, 7), ("y".into(), 4, 7), ("z".into(), 8, 7)]
    );
    // Step 0 of the fixture has 50 points: 600 bytes -> 800 base64 characters.
    assert_eq!(v["data"].as_str().unwrap().len(), 800);
}
