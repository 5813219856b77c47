//! Writes the fuzz targets' seed corpora (small valid files of every format, made here):
//! `cargo run --example fuzz_seeds -- fuzz/corpus` (see docs/TESTING.md).
use std::path::Path;

use anyhow::Result;
use stylos::scene::photos::exif;
use stylos::scene::{Rgb8, rgbd};
use stylos::splat::camera::{Camera, Intrinsics};
use stylos::splat::scene::GaussianScene;

fn main() -> Result<()> {
    let root = std::env::args()
        .nth(1)
        .unwrap_or_else(|| "fuzz/corpus".into());
    let root = Path::new(&root);
    let put = |target: &str, name: &str, bytes: &[u8]| -> Result<()> {
        let dir = root.join(target);
        std::fs::create_dir_all(&dir)?;
        stylos::fs::write_atomic(&dir.join(name), bytes)?;
        Ok(())
    };
    let split = b"--STYLOS-PART--";
    let joined = |parts: &[&[u8]]| -> Vec<u8> { parts.join(&split[..]) };

    // PLY: binary little endian (our writer, SH degree 1), the same as ascii and big endian.
    let scene = gaussians();
    let le = stylos::splat::ply::encode_ply(&scene)?;
    put("ply", "binary_le.ply", &le)?;
    put("ply", "ascii.ply", &reencode(&le, Encoding::Ascii))?;
    put("ply", "binary_be.ply", &reencode(&le, Encoding::BigEndian))?;
    put(
        "ply",
        "extra_element.ply",
        b"ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\nproperty float z\nproperty uchar red\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0 255\n3 0 0 0\n",
    )?;

    // glTF: one triangle, its buffer embedded, external, outside the folder; and as GLB.
    let buffer: Vec<u8> = [0f32, 0., 0., 1., 0., 0., 0., 1., 0.]
        .iter()
        .flat_map(|f| f.to_le_bytes())
        .collect();
    let b64 = {
        use base64::Engine;
        base64::engine::general_purpose::STANDARD.encode(&buffer)
    };
    let gltf = |uri: &str| {
        format!(
            r#"{{"asset":{{"version":"2.0"}},"scene":0,"scenes":[{{"nodes":[0]}}],
"nodes":[{{"mesh":0,"children":[1]}},{{"camera":0,"translation":[0,0,3]}}],
"cameras":[{{"type":"perspective","perspective":{{"yfov":0.8,"znear":0.1}}}}],
"meshes":[{{"primitives":[{{"attributes":{{"POSITION":0}},"material":0}}]}}],
"materials":[{{"pbrMetallicRoughness":{{"baseColorFactor":[1,0.5,0.2,1],"baseColorTexture":{{"index":0}}}}}}],
"textures":[{{"source":0}}],"images":[{{"uri":"tex.png"}}],
"accessors":[{{"bufferView":0,"componentType":5126,"count":3,"type":"VEC3","min":[0,0,0],"max":[1,1,0]}}],
"bufferViews":[{{"buffer":0,"byteLength":36}}],
"buffers":[{{"byteLength":36,"uri":"{uri}"}}]}}"#
        )
    };
    put(
        "gltf",
        "embedded.gltf",
        gltf(&format!("data:application/octet-stream;base64,{b64}")).as_bytes(),
    )?;
    put("gltf", "external.gltf", gltf("buffer.bin").as_bytes())?;
    put("gltf", "outside.gltf", gltf("../outside.bin").as_bytes())?;
    put("gltf", "glb.glb", &glb(&gltf_json_for_glb(), &buffer))?;

    // Safetensors: f32, f16, bf16 and int8 tensors; a Stylos checkpoint header and config.
    put("safetensors", "small.safetensors", &safetensors_file()?)?;
    let released = stylos::model::stylos::schema(&stylos::model::stylos::StylosConfig::released());
    let mut header = serde_json::Map::new();
    let mut offset = 0u64;
    for (name, (shape, _)) in &released {
        let bytes = shape.iter().product::<usize>() as u64 * 4;
        header.insert(
            name.clone(),
            serde_json::json!({"dtype": "F32", "shape": shape, "data_offsets": [offset, offset + bytes]}),
        );
        offset += bytes;
    }
    let header = serde_json::to_vec(&header)?;
    let config = br#"{"intermediate_layer_idx": [4, 11, 17, 23], "style_intermediate_layer_idx": [4, 11, 17, 23], "voxel_size": 0.002}"#;
    let mut table = offset.to_le_bytes().to_vec();
    table.extend(&header);
    put("checkpoint", "released_header", &joined(&[&table, config]))?;
    put("stylos_config", "config.json", config)?;
    put("stylos_config", "empty.json", b"{}")?;

    // Images: PNG (RGB, RGBA), JPEG with an EXIF orientation, GIF.
    let rgb = gradient(40, 34);
    let png = stylos::export::encode_png(&rgb)?;
    put("image", "rgb.png", &png)?;
    let rgba = image::RgbaImage::from_fn(36, 33, |x, y| {
        image::Rgba([x as u8 * 7, y as u8 * 7, 90, (x * y) as u8])
    });
    put(
        "image",
        "rgba.png",
        &encode(
            &image::DynamicImage::ImageRgba8(rgba),
            image::ImageFormat::Png,
        )?,
    )?;
    let jpeg = encode(&to_dynamic(&rgb), image::ImageFormat::Jpeg)?;
    put(
        "image",
        "exif6.jpg",
        &exif::with_exif(&jpeg, &exif::orientation_tiff(6)),
    )?;
    put(
        "image",
        "anim.gif",
        &stylos::export::encode_gif(&[rgb.clone(), gradient(40, 34)])?,
    )?;

    // RGB-D: cameras.json + PNG + EXR of one view, as rgbd::write makes them.
    let tmp = std::env::temp_dir().join(format!("stylos-fuzz-seeds-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&tmp);
    let view = stylos::scene::ContentView {
        rgb: gradient(16, 12),
        depth: Some((0..16 * 12).map(|i| 1.0 + i as f32 / 100.0).collect()),
        camera: Some(Camera::from_rotation_translation(
            Intrinsics {
                fx: 20.0,
                fy: 20.0,
                cx: 8.0,
                cy: 6.0,
                width: 16,
                height: 12,
            },
            [[1., 0., 0.], [0., 1., 0.], [0., 0., 1.]],
            [0., 0., 2.],
        )),
    };
    rgbd::write(&tmp, std::slice::from_ref(&view))?;
    let read = |p: &str| std::fs::read(tmp.join(p));
    let (cams, png, exr) = (
        read("cameras.json")?,
        read("rgb/0000.png")?,
        read("depth/0000.exr")?,
    );
    put("rgbd_folder", "view", &joined(&[&cams, &png, &exr]))?;
    put("exr_depth", "depth.exr", &exr)?;
    std::fs::remove_dir_all(&tmp)?;
    println!("wrote the seed corpora under {}", root.display());
    Ok(())
}

fn gradient(w: u32, h: u32) -> Rgb8 {
    let data = (0..w * h)
        .flat_map(|i| [(i % w * 255 / w) as u8, (i / w * 255 / h) as u8, 128])
        .collect();
    Rgb8::new(w, h, data).expect("sizes agree")
}

fn to_dynamic(rgb: &Rgb8) -> image::DynamicImage {
    image::DynamicImage::ImageRgb8(
        image::RgbImage::from_raw(rgb.width, rgb.height, rgb.data.clone()).expect("sizes agree"),
    )
}

fn encode(img: &image::DynamicImage, format: image::ImageFormat) -> Result<Vec<u8>> {
    let mut out = std::io::Cursor::new(Vec::new());
    img.write_to(&mut out, format)?;
    Ok(out.into_inner())
}

/// Three Gaussians with SH degree 1.
fn gaussians() -> GaussianScene {
    let f = |i: usize| i as f32;
    GaussianScene::new(
        (0..3).map(|i| [f(i), 0.5 * f(i), 1.0]).collect(),
        vec![[0.1, 0.2, 0.05]; 3],
        vec![[1.0, 0.0, 0.0, 0.0]; 3],
        vec![0.8; 3],
        1,
        (0..12)
            .map(|k| [0.1 * f(k / 4), 0.2, -0.1 * f(k % 4)])
            .collect(),
    )
    .expect("a valid scene")
}

enum Encoding {
    Ascii,
    BigEndian,
}

/// Our binary little-endian PLY (all float properties) re-encoded.
fn reencode(le: &[u8], to: Encoding) -> Vec<u8> {
    let end = b"end_header\n";
    let at = le
        .windows(end.len())
        .position(|w| w == end)
        .expect("a header")
        + end.len();
    let header = std::str::from_utf8(&le[..at]).expect("ASCII header");
    let props = header.lines().filter(|l| l.starts_with("property")).count();
    let floats: Vec<f32> = le[at..]
        .chunks_exact(4)
        .map(|b| f32::from_le_bytes([b[0], b[1], b[2], b[3]]))
        .collect();
    match to {
        Encoding::Ascii => {
            let mut out = header.replace("binary_little_endian", "ascii").into_bytes();
            for row in floats.chunks(props) {
                let line: Vec<String> = row.iter().map(|v| v.to_string()).collect();
                out.extend(line.join(" ").bytes());
                out.push(b'\n');
            }
            out
        }
        Encoding::BigEndian => {
            let mut out = header
                .replace("binary_little_endian", "binary_big_endian")
                .into_bytes();
            out.extend(floats.iter().flat_map(|v| v.to_be_bytes()));
            out
        }
    }
}

fn gltf_json_for_glb() -> String {
    r#"{"asset":{"version":"2.0"},"scenes":[{"nodes":[0]}],"nodes":[{"mesh":0}],
"meshes":[{"primitives":[{"attributes":{"POSITION":0}}]}],
"accessors":[{"bufferView":0,"componentType":5126,"count":3,"type":"VEC3","min":[0,0,0],"max":[1,1,0]}],
"bufferViews":[{"buffer":0,"byteLength":36}],"buffers":[{"byteLength":36}]}"#
        .into()
}

/// A GLB: header, JSON chunk, BIN chunk (each padded to 4 bytes).
fn glb(json: &str, bin: &[u8]) -> Vec<u8> {
    let pad = |mut v: Vec<u8>, fill: u8| {
        while !v.len().is_multiple_of(4) {
            v.push(fill);
        }
        v
    };
    let (json, bin) = (pad(json.as_bytes().to_vec(), b' '), pad(bin.to_vec(), 0));
    let total = 12 + 8 + json.len() + 8 + bin.len();
    let mut out = b"glTF".to_vec();
    out.extend(2u32.to_le_bytes());
    out.extend((total as u32).to_le_bytes());
    out.extend((json.len() as u32).to_le_bytes());
    out.extend(b"JSON");
    out.extend(&json);
    out.extend((bin.len() as u32).to_le_bytes());
    out.extend(b"BIN\0");
    out.extend(&bin);
    out
}

fn safetensors_file() -> Result<Vec<u8>> {
    use safetensors::tensor::{Dtype, TensorView};
    let f32s: Vec<u8> = (0..6)
        .flat_map(|i| (i as f32 * 0.5).to_le_bytes())
        .collect();
    let f16s: Vec<u8> = (0..4)
        .flat_map(|i| half::f16::from_f32(i as f32).to_le_bytes())
        .collect();
    let bf16s: Vec<u8> = (0..4)
        .flat_map(|i| half::bf16::from_f32(-(i as f32)).to_le_bytes())
        .collect();
    let i8s: Vec<u8> = vec![1, 255, 3, 128];
    let tensors = [
        ("w.f32", TensorView::new(Dtype::F32, vec![2, 3], &f32s)?),
        ("w.f16", TensorView::new(Dtype::F16, vec![4], &f16s)?),
        ("w.bf16", TensorView::new(Dtype::BF16, vec![2, 2], &bf16s)?),
        ("w.i8", TensorView::new(Dtype::I8, vec![4], &i8s)?),
    ];
    Ok(safetensors::serialize(tensors, None)?)
}
