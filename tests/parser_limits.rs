//! Inputs crafted to make a parser allocate, loop or overflow without bound: each is refused with
//! an error naming the file (found by reading the parsers and by fuzzing; see docs/TESTING.md).
// The closures return the libraries' own error types, whatever their size.
#![allow(clippy::result_large_err)]
use std::path::Path;
use std::time::{Duration, Instant};

use stylos::model::default_style::RgbImage;
use stylos::scene::{cameras, gltf_scene, photos, rgbd};
use stylos::splat::ply::{ReadOptions, read_ply_bytes};

/// Runs `f`, which must fail quickly with a message containing `fragment`.
fn refused<T, E: std::fmt::Display>(what: &str, fragment: &str, f: impl FnOnce() -> Result<T, E>) {
    let t = Instant::now();
    let e = match f() {
        Ok(_) => panic!("{what}: accepted"),
        Err(e) => e.to_string(),
    };
    assert!(e.contains(fragment), "{what}: {e}");
    assert!(!e.contains('\n'), "{what}: not one line: {e}");
    assert!(
        t.elapsed() < Duration::from_secs(2),
        "{what}: took {:?}",
        t.elapsed()
    );
}

fn ply(header: &str) -> Vec<u8> {
    format!("ply\nformat binary_little_endian 1.0\n{header}end_header\n").into_bytes()
}

#[test]
fn ply_headers_cannot_overflow_or_grow_without_bound() {
    let xyz = "property float x\nproperty float y\nproperty float z\n";
    let o = ReadOptions::default();
    let huge_rest = ply(&format!(
        "element vertex 0\n{xyz}property float f_rest_18446744073709551615\n"
    ));
    refused("f_rest index", "f_rest_", || {
        read_ply_bytes(&huge_rest, "a.ply", &o)
    });
    let many_elements: String = (0..300).map(|i| format!("element e{i} 0\n")).collect();
    refused("elements", "more than 256 elements", || {
        read_ply_bytes(&ply(&many_elements), "b.ply", &o)
    });
    let many_props: String = (0..2000)
        .map(|i| format!("property float p{i}\n"))
        .collect();
    refused("properties", "more than 1024 properties", || {
        read_ply_bytes(
            &ply(&format!("element vertex 0\n{many_props}")),
            "c.ply",
            &o,
        )
    });
    let required: String = [
        "f_dc_0", "f_dc_1", "f_dc_2", "opacity", "scale_0", "scale_1", "scale_2", "rot_0", "rot_1",
        "rot_2", "rot_3",
    ]
    .iter()
    .map(|p| format!("property float {p}\n"))
    .collect();
    let twice = ply(&format!(
        "element vertex 0\n{xyz}{required}property float f_rest_1\nproperty float f_rest_01\n"
    ));
    refused("f_rest twice", "twice", || {
        read_ply_bytes(&twice, "d.ply", &o)
    });
    // A count far beyond the data is refused before anything is allocated.
    let count = ply(&format!("element vertex 4000000000000\n{xyz}"));
    refused("count", "d.ply", || read_ply_bytes(&count, "d.ply", &o));
}

fn gltf(body: &str) -> Vec<u8> {
    format!(r#"{{"asset":{{"version":"2.0"}},{body}}}"#).into_bytes()
}

#[test]
fn gltf_files_cannot_overflow_offsets_or_explode_shared_nodes() {
    let folder = std::env::temp_dir();
    let load = |bytes: &[u8]| gltf_scene::load_bytes(Path::new("m.gltf"), bytes, &folder);
    // A GLB header whose length field is under its own 12 bytes.
    let mut glb = b"glTF".to_vec();
    glb.extend(2u32.to_le_bytes());
    glb.extend(5u32.to_le_bytes());
    refused("GLB length", "GLB header", || load(&glb));
    refused("GLB short", "GLB", || load(b"glTF\x02\0"));
    // 64 nodes, each with the next one as its two children: 2^64 instances from 2 KB.
    let nodes: Vec<String> = (0..64)
        .map(|i| match i {
            63 => "{}".to_string(),
            _ => format!(r#"{{"children":[{},{}]}}"#, i + 1, i + 1),
        })
        .collect();
    let shared = gltf(&format!(
        r#""scenes":[{{"nodes":[0]}}],"nodes":[{}]"#,
        nodes.join(",")
    ));
    refused("shared nodes", "more than", || load(&shared));
    // An accessor offset near 2^64.
    let offset = gltf(
        r#""scenes":[{"nodes":[0]}],"nodes":[{"mesh":0}],
        "meshes":[{"primitives":[{"attributes":{"POSITION":0}}]}],
        "accessors":[{"bufferView":0,"byteOffset":18446744073709551612,"componentType":5126,"count":1,"type":"VEC3","min":[0,0,0],"max":[0,0,0]}],
        "bufferViews":[{"buffer":0,"byteLength":12}],
        "buffers":[{"byteLength":12,"uri":"data:application/octet-stream;base64,AAAAAAAAAAAAAAAA"}]"#,
    );
    refused("accessor offset", "accessor 0", || load(&offset));
}

#[test]
fn safetensors_offsets_past_the_file_are_refused() {
    // Eight one-byte tensors of 2^61 − 1 elements each, end to end: their ends overflow u64.
    let mut header = serde_json::Map::new();
    let n = (1u64 << 61) - 1;
    for i in 0..8u64 {
        header.insert(
            format!("t{i}"),
            serde_json::json!({"dtype": "U8", "shape": [n], "data_offsets": [i * n, (i + 1) * n]}),
        );
    }
    let json = serde_json::to_vec(&header).unwrap();
    let mut file = (json.len() as u64).to_le_bytes().to_vec();
    file.extend(json);
    refused("offsets", "data section", || {
        stylos::nn::weights::WeightFile::from_bytes("w.safetensors", file)
    });
}

#[test]
fn checkpoint_shapes_cannot_make_the_resolver_loop_or_overflow() {
    use stylos::model::stylos::{ConfigOnly, StylosConfig, schema};
    let released = || -> stylos::model::stylos::config::Shapes {
        schema(&StylosConfig::released())
            .into_iter()
            .map(|(k, (s, _))| (k, s))
            .collect()
    };
    assert!(StylosConfig::resolve(&released(), &ConfigOnly::default()).is_ok());
    let mut blocks = released();
    blocks.insert(
        "aggregator.frame_blocks.99999999999.norm1.weight".into(),
        vec![1],
    );
    refused("block index", "more than 1024 blocks", || {
        StylosConfig::resolve(&blocks, &ConfigOnly::default())
    });
    let mut wide = released();
    wide.insert("aggregator.camera_token".into(), vec![0, 2, 1, 1 << 63]);
    refused("width", "at most", || {
        StylosConfig::resolve(&wide, &ConfigOnly::default())
    });
    let mut patch = released();
    let proj = "aggregator.patch_embed.patch_embed.proj.weight";
    let mut shape = patch[proj].clone();
    shape[2] = 0;
    patch.insert(proj.into(), shape);
    refused("patch size", "patch size is 0", || {
        StylosConfig::resolve(&patch, &ConfigOnly::default())
    });
}

fn png(width: u32, height: u32) -> Vec<u8> {
    let img = image::RgbImage::from_pixel(width, height, image::Rgb([90, 120, 200]));
    let mut out = std::io::Cursor::new(Vec::new());
    img.write_to(&mut out, image::ImageFormat::Png).unwrap();
    out.into_inner()
}

/// A valid PNG whose header claims `width × height` (the data is for 1 × 1).
fn png_claiming(width: u32, height: u32) -> Vec<u8> {
    let mut p = png(1, 1);
    p[16..20].copy_from_slice(&width.to_be_bytes());
    p[20..24].copy_from_slice(&height.to_be_bytes());
    // The IHDR checksum covers the sizes.
    let crc = crc32(&p[12..29]);
    p[29..33].copy_from_slice(&crc.to_be_bytes());
    p
}

fn crc32(bytes: &[u8]) -> u32 {
    let mut c = !0u32;
    for &b in bytes {
        c ^= b as u32;
        for _ in 0..8 {
            c = if c & 1 == 1 {
                0xEDB8_8320 ^ (c >> 1)
            } else {
                c >> 1
            };
        }
    }
    !c
}

#[test]
fn images_over_the_pixel_cap_are_refused_from_their_header() {
    let big = png_claiming(30000, 30000);
    refused("photo", "over the limit", || {
        photos::decode(Path::new("p.png"), &big)
    });
    refused("style", "over the limit", || RgbImage::decode(&big));
    refused("rgb", "over the limit", || {
        rgbd::read_rgb_bytes(Path::new("r.png"), &big)
    });
    // Strips that sizing would blow up to billions of pixels.
    let strip = photos::decode(Path::new("s.png"), &png(1, 20000)).unwrap();
    refused("fit", "too elongated", || {
        photos::fit(&strip, photos::Fit::Square)
    });
    refused("style strip", "at most 16×", || {
        RgbImage::decode(&png(32, 4000))
    });
}

#[test]
fn depth_maps_and_camera_files_are_capped_before_decoding() {
    // A real EXR whose data window is then made 2^30 × 2^30.
    let dir = std::env::temp_dir().join(format!("stylos-limits-exr-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("d.exr");
    rgbd::write_depth(&path, 4, 3, &[1.0; 12]).unwrap();
    let mut exr = std::fs::read(&path).unwrap();
    for name in [&b"dataWindow\0box2i\0"[..], &b"displayWindow\0box2i\0"[..]] {
        let at = exr.windows(name.len()).position(|w| w == name).unwrap() + name.len() + 4;
        exr[at + 8..at + 16].copy_from_slice(&[0xFF, 0xFF, 0xFF, 0x3F, 0xFF, 0xFF, 0xFF, 0x3F]);
    }
    refused("exr", "d.exr", || rgbd::read_depth_bytes(&path, &exr));
    std::fs::remove_dir_all(&dir).ok();
    let entry = |w: u32| {
        format!(
            r#"{{"name":"a","width":{w},"height":4,"fx":1,"fy":1,"cx":0,"cy":0,"world_to_camera":[[1,0,0,0],[0,1,0,0],[0,0,1,0]]}}"#
        )
    };
    let file = |entries: Vec<String>| {
        format!(
            r#"{{"convention":"opencv","cameras":[{}]}}"#,
            entries.join(",")
        )
    };
    assert!(cameras::parse(Path::new("c.json"), file(vec![entry(4)]).as_bytes()).is_ok());
    refused("camera size", "sides at most", || {
        cameras::parse(Path::new("c.json"), file(vec![entry(1 << 20)]).as_bytes())
    });
    let many = file(vec![entry(4); 5000]);
    refused("camera count", "at most 4096", || {
        cameras::parse(Path::new("c.json"), many.as_bytes())
    });
}

/// Inputs the fuzz targets found (see docs/TESTING.md), kept as files.
#[test]
fn inputs_found_by_fuzzing_are_clear_errors() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fuzz_regressions");
    // An EXR whose tiles are declared far larger than its 16×2060 pixels: the reader reserved
    // 1.9 GB for one block.
    let exr = std::fs::read(dir.join("exr_chunk_count.exr")).unwrap();
    refused("exr chunks", "chunks", || {
        rgbd::read_depth_bytes(Path::new("exr_chunk_count.exr"), &exr)
    });
    // A GLB whose POSITION names a missing accessor: the gltf crate's validation panicked.
    let glb = std::fs::read(dir.join("glb_missing_position_accessor.glb")).unwrap();
    let folder = std::env::temp_dir();
    refused("glb accessor", "names accessor 0, of 0", || {
        gltf_scene::load_bytes(Path::new("m.glb"), &glb, &folder)
    });
    // An image with neither a uri nor a bufferView: the gltf crate unwrapped the missing uri.
    let gltf = std::fs::read(dir.join("gltf_image_without_mime_type.gltf")).unwrap();
    refused(
        "gltf image",
        "image 0: neither a uri nor a bufferView",
        || gltf_scene::load_bytes(Path::new("m.gltf"), &gltf, &folder),
    );
    let text = String::from_utf8(gltf).unwrap();
    let view = text.replace(r#"{"uki":"tex.png"}"#, r#"{"bufferView":0}"#);
    refused(
        "gltf image view",
        "image 0: a bufferView with no mimeType",
        || gltf_scene::load_bytes(Path::new("m.gltf"), view.as_bytes(), &folder),
    );
    // A 1×7208 JPEG (rotated by its EXIF block): sizing it took seconds; strips are refused.
    let strip = std::fs::read(dir.join("jpeg_1x7208_strip.jpg")).unwrap();
    let photo = photos::decode(Path::new("strip.jpg"), &strip).unwrap();
    assert_eq!(
        (photo.width.min(photo.height), photo.width.max(photo.height)),
        (1, 7208)
    );
    refused("strip", "at most 16:1", || {
        photos::fit(
            &photo,
            photos::Fit::Crop {
                width: 28,
                height: 28,
            },
        )
    });
}

#[test]
fn malformed_config_json_is_refused_with_the_field_named() {
    use stylos::model::stylos::ConfigOnly;
    for (text, fragment) in [
        ("{", "not JSON"),
        (r#"{"voxel_size": -1}"#, "voxel_size"),
        (r#"{"voxel_size": "big"}"#, "voxel_size"),
        (
            r#"{"aggregator": {"intermediate_layer_idx": [1, -2]}}"#,
            "intermediate_layer_idx",
        ),
        (
            r#"{"encoder_cfg": {"style_intermediate_layer_idx": "all"}}"#,
            "style_intermediate_layer_idx",
        ),
        (
            r#"{"style_aggregator": {"aa_order": "global"}}"#,
            "style order",
        ),
        (
            r#"{"camera_head": {"num_iterations": 0}}"#,
            "num_iterations",
        ),
        (
            r#"{"camera_head": {"num_iterations": 1000000000000}}"#,
            "num_iterations",
        ),
    ] {
        refused(text, fragment, || ConfigOnly::from_json(text));
    }
    assert!(ConfigOnly::from_json(r#"{"camera_head": {"num_iterations": 4}}"#).is_ok());
}

#[test]
fn photos_with_broken_exif_blocks_still_load_or_fail_in_one_line() {
    // A JPEG whose APP1 block claims to be EXIF but holds a truncated TIFF header.
    let img = image::RgbImage::from_pixel(40, 30, image::Rgb([10, 200, 30]));
    let mut jpeg = std::io::Cursor::new(Vec::new());
    img.write_to(&mut jpeg, image::ImageFormat::Jpeg).unwrap();
    let jpeg = jpeg.into_inner();
    for tiff in [
        &b"II*\0\xff\xff\xff\x7f"[..],
        b"MM\0*",
        b"",
        b"II*\0\x08\0\0\0\xff\xff",
    ] {
        let out = photos::exif::with_exif(&jpeg, tiff);
        match photos::decode(Path::new("broken-exif.jpg"), &out) {
            Ok(photo) => assert_eq!((photo.width, photo.height), (40, 30)),
            Err(e) => {
                let e = e.to_string();
                assert!(
                    e.starts_with("broken-exif.jpg: ") && !e.contains('\n'),
                    "{e}"
                );
            }
        }
    }
}
