//! The Stylos configuration resolver and checkpoint check against the reference: the released
//! full-size schema (both geometry-head variants, from `full-size-keys.json`) and every tiny case
//! folder, and precise errors for a missing, unexpected or mis-shaped tensor and for broken headers.
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use stylos_model::stylos::checkpoint::{PREFIX, TensorEntry};
use stylos_model::stylos::{
    CheckpointInfo, ConfigOnly, HeadNorm, HeadResize, ReleasedDtype, StyleOrder, StylosConfig,
    StylosError, TensorTable, check, schema,
};
use stylos_nn::testing::reference_path;

/// The full-size variants: name → (tensor → (shape, dtype)).
fn full_size(dir: &Path) -> BTreeMap<String, BTreeMap<String, (Vec<usize>, String)>> {
    let text = std::fs::read_to_string(dir.join("full-size-keys.json")).unwrap();
    let v: serde_json::Value = serde_json::from_str(&text).unwrap();
    let mut out = BTreeMap::new();
    for (variant, body) in v["variants"].as_object().unwrap() {
        let tensors = body["tensors"]
            .as_object()
            .unwrap()
            .iter()
            .map(|(k, t)| {
                let shape = t["shape"]
                    .as_array()
                    .unwrap()
                    .iter()
                    .map(|d| d.as_u64().unwrap() as usize)
                    .collect();
                (k.clone(), (shape, t["dtype"].as_str().unwrap().to_string()))
            })
            .collect();
        out.insert(variant.clone(), tensors);
    }
    out
}

/// A tensor table with these shapes (offsets are not looked at by the check).
fn table(tensors: &BTreeMap<String, (Vec<usize>, String)>) -> TensorTable {
    TensorTable {
        path: PathBuf::from("model.safetensors"),
        tensors: tensors
            .iter()
            .map(|(k, (shape, dtype))| {
                (
                    k.clone(),
                    TensorEntry {
                        dtype: dtype.clone(),
                        shape: shape.clone(),
                        offsets: (0, 0),
                    },
                )
            })
            .collect(),
    }
}

#[test]
fn the_released_schema_resolves_and_matches_exactly() {
    let Some(dir) = reference_path("stylos") else {
        return;
    };
    let variants = full_size(&dir);
    assert_eq!(variants.len(), 2);
    for (variant, tensors) in &variants {
        let t = table(tensors);
        let cfg = StylosConfig::resolve(&t.shapes(), &ConfigOnly::default())
            .unwrap_or_else(|e| panic!("{variant}: {e}"));
        // The released dimensions (§2.1, §9.4).
        assert_eq!(cfg.aggregator.embed_dim, 1024);
        assert_eq!(cfg.aggregator.depth, 24);
        assert_eq!(cfg.aggregator.num_heads, 16);
        assert_eq!(cfg.dinov2.depth, 24);
        assert_eq!(cfg.dinov2.patch_size, 14);
        assert_eq!(cfg.dinov2.pos_embed_len, 1370);
        assert_eq!(cfg.style.order, vec![StyleOrder::Global]);
        assert_eq!(cfg.style.depth, 12);
        assert_eq!(cfg.camera_head.dim, 2048);
        assert_eq!(cfg.camera_head.trunk_depth, 4);
        assert_eq!(cfg.depth_head.features, 256);
        assert_eq!(cfg.depth_head.out_channels, [256, 512, 1024, 1024]);
        assert_eq!(
            (cfg.depth_head.mid_channels, cfg.depth_head.output_dim),
            (32, 2)
        );
        assert_eq!(cfg.gaussian_head.output_dim, 9);
        assert_eq!(
            (cfg.style_head.dim_in, cfg.style_head.output_dim),
            (1024, 4)
        );
        assert_eq!(cfg.style_head.norm, HeadNorm::LayerNorm);
        assert_eq!(cfg.style_head.resize, HeadResize::Deconv);
        assert_eq!(cfg.sh_degree, 0);
        assert_eq!(
            cfg.gaussian_head.input_merger,
            variant == "geo_input_merger_on"
        );
        // The schema of that configuration is the file's, tensor for tensor, dtypes included.
        let want = schema(&cfg);
        assert_eq!(want.len(), tensors.len(), "{variant}");
        for (name, (shape, dtype)) in tensors {
            let short = name.strip_prefix(PREFIX).unwrap();
            let (s, d) = want
                .get(short)
                .unwrap_or_else(|| panic!("{variant}: {name} not in the schema"));
            assert_eq!(s, shape, "{name}");
            let released = match dtype.as_str() {
                "BF16" => ReleasedDtype::Bf16,
                _ => ReleasedDtype::F32,
            };
            assert_eq!(*d, released, "{name}");
        }
        check(&t, &cfg).unwrap();
        if variant == "geo_input_merger_off" {
            assert_eq!(cfg, StylosConfig::released());
        }
        let params: usize = want
            .values()
            .map(|(s, _)| s.iter().product::<usize>())
            .sum();
        let expected = if variant == "geo_input_merger_on" {
            1_422_386_177
        } else {
            1_422_219_649
        };
        assert_eq!(params, expected, "{variant}: parameter count");
    }
}

#[test]
fn a_wrong_tensor_is_a_precise_error() {
    let Some(dir) = reference_path("stylos") else {
        return;
    };
    let variants = full_size(&dir);
    let good = &variants["geo_input_merger_off"];
    let cfg = StylosConfig::resolve(&table(good).shapes(), &ConfigOnly::default()).unwrap();
    let message = |tensors: &BTreeMap<String, (Vec<usize>, String)>| {
        let e = check(&table(tensors), &cfg).unwrap_err();
        assert!(matches!(e, StylosError::Mismatch { .. }), "{e}");
        e.to_string()
    };
    let gone = "encoder.aggregator.global_blocks.7.mlp.fc2.bias";
    let mut t = good.clone();
    t.remove(gone);
    let m = message(&t);
    assert!(m.contains("1 missing") && m.contains(gone), "{m}");

    let mut t = good.clone();
    t.insert(
        "encoder.depth_head.extra.weight".into(),
        (vec![3], "F32".into()),
    );
    let m = message(&t);
    assert!(
        m.contains("1 unexpected") && m.contains("encoder.depth_head.extra.weight"),
        "{m}"
    );

    let bent = "encoder.camera_head.pose_branch.fc1.weight";
    let mut t = good.clone();
    t.get_mut(bent).unwrap().0 = vec![1024, 2047];
    let m = message(&t);
    assert!(
        m.contains(bent) && m.contains("[1024, 2047]") && m.contains("[1024, 2048]"),
        "{m}"
    );

    let mut t = good.clone();
    t.get_mut(bent).unwrap().1 = "I32".into();
    assert!(message(&t).contains("expected a float"));

    // A tensor the resolver needs names itself.
    let mut t = good.clone();
    t.remove("encoder.aggregator.camera_token");
    let e = StylosConfig::resolve(&table(&t).shapes(), &ConfigOnly::default()).unwrap_err();
    assert!(
        e.to_string().contains("encoder.aggregator.camera_token"),
        "{e}"
    );
    // Taps past the depth are refused.
    let only = ConfigOnly {
        intermediate_layer_idx: vec![4, 30],
        ..Default::default()
    };
    let e = StylosConfig::resolve(&table(good).shapes(), &only).unwrap_err();
    assert!(e.to_string().contains("taps"), "{e}");
}

#[test]
fn every_tiny_case_folder_opens_and_matches_its_config() {
    let Some(dir) = reference_path("stylos") else {
        return;
    };
    let mut cases: Vec<PathBuf> = std::fs::read_dir(&dir)
        .unwrap()
        .flatten()
        .map(|e| e.path())
        .filter(|p| p.join("config.json").is_file())
        .collect();
    cases.sort();
    assert!(!cases.is_empty(), "no case folders in {}", dir.display());
    for case in cases {
        let info = CheckpointInfo::open(&case).unwrap_or_else(|e| panic!("{e}"));
        let text = std::fs::read_to_string(case.join("config.json")).unwrap();
        let j: serde_json::Value = serde_json::from_str(&text).unwrap();
        let c = &info.config;
        let n = |v: &serde_json::Value| v.as_u64().unwrap() as usize;
        let what = case.display().to_string();
        assert_eq!(c.dinov2.embed_dim, n(&j["dinov2"]["embed_dim"]), "{what}");
        assert_eq!(c.dinov2.depth, n(&j["dinov2"]["depth"]), "{what}");
        assert_eq!(c.dinov2.num_heads, n(&j["dinov2"]["num_heads"]), "{what}");
        assert_eq!(c.dinov2.mlp_hidden, n(&j["dinov2"]["mlp_hidden"]), "{what}");
        assert_eq!(c.aggregator.depth, n(&j["aggregator"]["depth"]), "{what}");
        assert_eq!(
            c.aggregator.num_heads,
            n(&j["aggregator"]["num_heads"]),
            "{what}"
        );
        let taps: Vec<usize> = j["aggregator"]["intermediate_layer_idx"]
            .as_array()
            .unwrap()
            .iter()
            .map(n)
            .collect();
        assert_eq!(c.aggregator.intermediate_layer_idx, taps, "{what}");
        let order: Vec<StyleOrder> = j["style_aggregator"]["aa_order"]
            .as_array()
            .unwrap()
            .iter()
            .map(|o| match o.as_str().unwrap() {
                "global" => StyleOrder::Global,
                _ => StyleOrder::Frame,
            })
            .collect();
        assert_eq!(c.style.order, order, "{what}");
        assert_eq!(c.style.depth, n(&j["style_aggregator"]["depth"]), "{what}");
        assert_eq!(c.camera_head.dim, n(&j["camera_head"]["dim_in"]), "{what}");
        assert_eq!(
            c.camera_head.num_heads,
            n(&j["camera_head"]["num_heads"]),
            "{what}"
        );
        assert_eq!(
            c.camera_head.trunk_depth,
            n(&j["camera_head"]["trunk_depth"]),
            "{what}"
        );
        assert_eq!(c.depth_head.features, n(&j["dpt"]["features"]), "{what}");
        for (h, key) in [
            (&c.depth_head, "depth_head"),
            (&c.gaussian_head, "gaussian_param_head"),
            (&c.style_head, "style_gaussian_param_head"),
        ] {
            assert_eq!(h.dim_in, n(&j[key]["dim_in"]), "{what} {key}");
            assert_eq!(h.output_dim, n(&j[key]["output_dim"]), "{what} {key}");
            assert_eq!(h.mid_channels, n(&j[key]["mid_channels"]), "{what} {key}");
            let merger = j[key]["use_img_feat"].as_bool().unwrap_or(false);
            assert_eq!(h.input_merger, merger, "{what} {key}");
        }
        let voxel = j["voxel_size"].as_f64().unwrap() as f32;
        assert_eq!(c.voxel_size, voxel, "{what}");
        // Every tensor of the file is in the schema (the check passed), and the alias metadata of
        // the shared DINOv2 is not taken for tensors.
        assert_eq!(info.table.tensors.len(), schema(c).len(), "{what}");
    }
}

#[test]
fn broken_headers_are_clear_errors() {
    let dir = std::env::temp_dir().join(format!("stylos-ckpt-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let write = |name: &str, bytes: &[u8]| {
        let p = dir.join(name);
        std::fs::write(&p, bytes).unwrap();
        p
    };
    let header = |json: &str, data: usize| {
        let mut b = (json.len() as u64).to_le_bytes().to_vec();
        b.extend(json.as_bytes());
        b.extend(vec![0u8; data]);
        b
    };
    let cases = [
        ("short.safetensors", vec![1u8, 2, 3], "shorter than"),
        (
            "long.safetensors",
            header("{}", 0)[..4]
                .iter()
                .chain(&[0xff; 4])
                .copied()
                .collect(),
            "header of",
        ),
        ("json.safetensors", header("{not json", 0), "not JSON"),
        (
            "range.safetensors",
            header(
                r#"{"encoder.a":{"dtype":"F32","shape":[4],"data_offsets":[0,16]}}"#,
                8,
            ),
            "do not hold",
        ),
        (
            "dtype.safetensors",
            header(
                r#"{"encoder.a":{"dtype":"Q7","shape":[1],"data_offsets":[0,1]}}"#,
                1,
            ),
            "unknown dtype",
        ),
    ];
    for (name, bytes, want) in cases {
        let p = write(name, &bytes);
        let e = TensorTable::open(&p).unwrap_err();
        let m = e.to_string();
        assert!(m.contains(name) && m.contains(want), "{name}: {m}");
    }
    // A folder without weights names what it needs.
    let e = CheckpointInfo::open(&dir.join("nowhere")).unwrap_err();
    assert!(e.to_string().contains("model.safetensors"), "{e}");
    std::fs::remove_dir_all(&dir).ok();
}
