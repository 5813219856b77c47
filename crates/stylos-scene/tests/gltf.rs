//! glTF scenes: loading, rendering content views whose depth agrees with a ray cast of the mesh, and
//! hostile or broken files refused with clear errors. Real third-party models are read from
//! `$STYLOS_EXTERNAL` (default `../shared/external`) when present.
use std::path::{Path, PathBuf};

use base64::Engine;
use stylos_gpu::{GpuContext, GpuOptions};
use stylos_scene::gltf_scene::{MeshScene, load};
use stylos_scene::mesh_views::{MeshRenderer, MeshViewOptions};
use stylos_scene::placement::{ViewSpec, ring};
use stylos_splat::bounds::SceneBounds;
use stylos_splat::camera::Camera;
use stylos_splat::vec3::{cross, dot};

fn external(rel: &str) -> Option<PathBuf> {
    let root = std::env::var_os("STYLOS_EXTERNAL")
        .map(PathBuf::from)
        .unwrap_or_else(|| {
            PathBuf::from(concat!(
                env!("CARGO_MANIFEST_DIR"),
                "/../../../shared/external"
            ))
        });
    let p = root.join(rel);
    if p.exists() {
        Some(p)
    } else {
        eprintln!("{} is absent; skipped", p.display());
        None
    }
}

fn cameras(scene: &MeshScene, n: usize, size: u32) -> Vec<Camera> {
    let pts: Vec<[f32; 3]> = scene.positions().collect();
    let bounds = SceneBounds::of_points(&pts, 0.0).unwrap();
    let spec = ViewSpec {
        width: size,
        height: size,
        fov_y: 45f32.to_radians(),
        up: [0.0, 1.0, 0.0],
    };
    ring(&bounds, n, &spec, 25f32.to_radians()).unwrap()
}

/// Camera-space depth of the nearest triangle hit through the centre of pixel (x, y).
fn ray_cast(scene: &MeshScene, cam: &Camera, x: u32, y: u32) -> Option<f32> {
    let k = cam.intrinsics;
    let d_cam = [
        (x as f32 + 0.5 - k.cx) / k.fx,
        (y as f32 + 0.5 - k.cy) / k.fy,
        1.0,
    ];
    let c2w = cam.camera_to_world();
    let o = cam.center();
    let d = [0, 1, 2].map(|r| (0..3).map(|c| c2w[r][c] * d_cam[c]).sum::<f32>());
    let mut best: Option<f32> = None;
    for draw in &scene.draws {
        for t in draw.vertices.chunks_exact(3) {
            let [a, b, c] = [t[0].position, t[1].position, t[2].position];
            let e1 = [0, 1, 2].map(|i| b[i] - a[i]);
            let e2 = [0, 1, 2].map(|i| c[i] - a[i]);
            let p = cross(d, e2);
            let det = dot(e1, p);
            if det.abs() < 1e-12 {
                continue;
            }
            let s = [0, 1, 2].map(|i| o[i] - a[i]);
            let u = dot(s, p) / det;
            let q = cross(s, e1);
            let v = dot(d, q) / det;
            let t = dot(e2, q) / det;
            if u >= 0.0 && v >= 0.0 && u + v <= 1.0 && t > 0.0 && best.is_none_or(|b| t < b) {
                best = Some(t);
            }
        }
    }
    // d has camera-space z = 1, so the ray parameter is the depth.
    best
}

/// Renders views and checks coverage, colour and depth against a ray cast at sampled pixels.
fn check_renders(ctx: &GpuContext, scene: &MeshScene, what: &str) {
    let renderer = MeshRenderer::new(ctx, scene).unwrap();
    let size = 64;
    let (mut compared, mut bad) = (0, 0);
    for cam in cameras(scene, 3, size) {
        let v = renderer
            .render(ctx, &cam, &MeshViewOptions::default())
            .unwrap();
        let n = (size * size) as usize;
        let covered = (0..n).filter(|&i| v.valid(i)).count();
        // Long thin models seen end-on (the fox) cover little of a view framing their bounds.
        assert!(
            covered * 50 > n,
            "{what}: only {covered} of {n} pixels drawn"
        );
        let coloured = (0..n)
            .filter(|&i| v.valid(i) && v.rgb.data[3 * i..3 * i + 3] != [255, 255, 255])
            .count();
        assert!(
            coloured * 2 > covered,
            "{what}: drawn pixels are mostly background-coloured"
        );
        let depth = v.depth.as_ref().unwrap();
        for y in (2..size - 2).step_by(4) {
            for x in (2..size - 2).step_by(4) {
                let i = (y * size + x) as usize;
                // Away from silhouettes: the neighbours are drawn too.
                let inner = [i - 1, i + 1, i - size as usize, i + size as usize]
                    .iter()
                    .all(|&j| v.valid(j))
                    && v.valid(i);
                let Some(t) = ray_cast(scene, &cam, x, y) else {
                    continue;
                };
                if !inner {
                    continue;
                }
                compared += 1;
                if (depth[i] - t).abs() > 0.01 * t {
                    bad += 1;
                }
            }
        }
    }
    assert!(compared >= 10, "{what}: only {compared} pixels compared");
    assert!(
        bad <= compared / 50,
        "{what}: {bad} of {compared} depths differ from the ray cast by > 1%"
    );
    eprintln!("{what}: {compared} depths checked against the ray cast, {bad} off by more than 1%");
}

#[test]
fn third_party_models_render_with_plausible_depth() {
    let ctx = GpuContext::new(&GpuOptions::default()).unwrap();
    let mut seen = 0;
    for name in [
        "Duck.glb",
        "BoxTextured.glb",
        "CesiumMilkTruck.glb",
        "Fox.glb",
        "Cesium_Man.glb",
    ] {
        let Some(path) = external(&format!("gltf/{name}")) else {
            continue;
        };
        let scene = load(&path).unwrap_or_else(|e| panic!("{e}"));
        assert!(scene.triangles() > 0);
        check_renders(&ctx, &scene, name);
        seen += 1;
    }
    eprintln!("{seen} external glTF models rendered");
}

#[test]
fn the_default_scene_renders_with_plausible_depth() {
    let ctx = GpuContext::new(&GpuOptions::default()).unwrap();
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../assets/scenes/still_life.glb"
    );
    let scene = load(Path::new(path)).unwrap();
    check_renders(&ctx, &scene, "still_life.glb");
}

/// A unit cube as a .gltf with its buffer in a data: URI, optionally edited as JSON text.
fn cube_gltf(edit: &dyn Fn(&mut serde_json::Value)) -> String {
    let p: [[f32; 3]; 8] = [
        [-0.5, -0.5, -0.5],
        [0.5, -0.5, -0.5],
        [0.5, 0.5, -0.5],
        [-0.5, 0.5, -0.5],
        [-0.5, -0.5, 0.5],
        [0.5, -0.5, 0.5],
        [0.5, 0.5, 0.5],
        [-0.5, 0.5, 0.5],
    ];
    let idx: [u16; 36] = [
        0, 2, 1, 0, 3, 2, 4, 5, 6, 4, 6, 7, 0, 1, 5, 0, 5, 4, 3, 7, 6, 3, 6, 2, 0, 4, 7, 0, 7, 3,
        1, 2, 6, 1, 6, 5,
    ];
    let mut bytes: Vec<u8> = p.iter().flatten().flat_map(|v| v.to_le_bytes()).collect();
    bytes.extend(idx.iter().flat_map(|i| i.to_le_bytes()));
    let b64 = base64::engine::general_purpose::STANDARD.encode(&bytes);
    let mut v = serde_json::json!({
        "asset": {"version": "2.0"},
        "scene": 0,
        "scenes": [{"nodes": [0]}],
        "nodes": [{"mesh": 0, "translation": [0.0, 0.5, 0.0]}],
        "meshes": [{"primitives": [{"attributes": {"POSITION": 0}, "indices": 1, "material": 0}]}],
        "materials": [{"pbrMetallicRoughness": {"baseColorFactor": [0.8, 0.2, 0.1, 1.0]}}],
        "accessors": [
            {"bufferView": 0, "componentType": 5126, "count": 8, "type": "VEC3",
             "min": [-0.5, -0.5, -0.5], "max": [0.5, 0.5, 0.5]},
            {"bufferView": 1, "componentType": 5123, "count": 36, "type": "SCALAR"}
        ],
        "bufferViews": [
            {"buffer": 0, "byteOffset": 0, "byteLength": 96},
            {"buffer": 0, "byteOffset": 96, "byteLength": 72}
        ],
        "buffers": [{"byteLength": 168, "uri": format!("data:application/octet-stream;base64,{b64}")}]
    });
    edit(&mut v);
    v.to_string()
}

fn temp_dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("stylos-gltf-{name}-{}", std::process::id()));
    std::fs::remove_dir_all(&d).ok();
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn write(dir: &Path, name: &str, text: &str) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

#[test]
fn a_cube_renders_with_exact_depth() {
    let ctx = GpuContext::new(&GpuOptions::default()).unwrap();
    let dir = temp_dir("cube");
    let scene = load(&write(&dir, "cube.gltf", &cube_gltf(&|_| {}))).unwrap();
    assert_eq!(scene.triangles(), 12);
    let ys: Vec<f32> = scene.positions().map(|p| p[1]).collect();
    assert!(
        ys.iter().all(|&y| (-1e-6..=1.0 + 1e-6).contains(&y)),
        "node translation applied"
    );
    check_renders(&ctx, &scene, "cube");
    // The front face seen straight on: depth is the distance to the face everywhere on it.
    let k = stylos_splat::camera::Intrinsics::from_fov(32, 32, 40f32.to_radians());
    let cam = Camera::look_at(k, [0.0, 0.5, 3.0], [0.0, 0.5, 0.0], [0.0, 1.0, 0.0]).unwrap();
    let v = MeshRenderer::new(&ctx, &scene)
        .unwrap()
        .render(&ctx, &cam, &MeshViewOptions::default())
        .unwrap();
    let d = v.depth.as_ref().unwrap()[16 * 32 + 16];
    assert!((d - 2.5).abs() < 1e-4, "centre depth {d}");
    let px = &v.rgb.data[3 * (16 * 32 + 16)..][..3];
    assert!(
        px[0] > px[1] && px[1] >= px[2],
        "base colour factor: {px:?}"
    );
    assert!(!v.valid(0), "a corner sees the background");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn hostile_and_broken_gltf_files_are_clear_errors() {
    let dir = temp_dir("hostile");
    std::fs::create_dir_all(dir.join("sub")).unwrap();
    let uri = |u: &'static str| move |v: &mut serde_json::Value| v["buffers"][0]["uri"] = u.into();
    type Edit = Box<dyn Fn(&mut serde_json::Value)>;
    let cases: Vec<(&str, Edit, &str)> = vec![
        ("missing buffer file", Box::new(uri("cube.bin")), "cube.bin"),
        (
            "parent directory",
            Box::new(uri("../secret.bin")),
            "outside the model's folder",
        ),
        (
            "absolute path",
            Box::new(uri("/etc/passwd")),
            "outside the model's folder",
        ),
        (
            "scheme",
            Box::new(uri("https://example.com/x.bin")),
            "outside the model's folder",
        ),
        (
            "encoded parent",
            Box::new(uri("sub/%2E%2E/%2E%2E/x.bin")),
            "outside the model's folder",
        ),
        (
            "bad base64",
            Box::new(uri("data:application/octet-stream;base64,@@@")),
            "bad base64",
        ),
        (
            "index out of range",
            Box::new(|v| v["accessors"][0]["count"] = 4.into()),
            "out of range",
        ),
        (
            "huge count",
            Box::new(|v| v["accessors"][1]["count"] = 4_000_000_000u64.into()),
            "elements",
        ),
        (
            "wrong accessor type",
            Box::new(|v| v["accessors"][0]["type"] = "VEC2".into()),
            "expected Vec3",
        ),
        (
            "accessor past its view",
            Box::new(|v| v["accessors"][1]["byteOffset"] = 8.into()),
            "do not fit",
        ),
        (
            "view past its buffer",
            Box::new(|v| v["bufferViews"][1]["byteLength"] = 200.into()),
            "outside its buffer",
        ),
        (
            "short buffer",
            Box::new(|v| v["buffers"][0]["byteLength"] = 400.into()),
            "declared",
        ),
        (
            "float indices",
            Box::new(|v| v["accessors"][1]["componentType"] = 5126.into()),
            "indices",
        ),
        (
            "missing material",
            Box::new(|v| v["meshes"][0]["primitives"][0]["material"] = 7.into()),
            "not a valid glTF file",
        ),
    ];
    for (what, edit, expected) in &cases {
        let path = write(&dir, "case.gltf", &cube_gltf(edit.as_ref()));
        let e = load(&path)
            .err()
            .unwrap_or_else(|| panic!("{what}: loaded"))
            .to_string();
        assert!(e.contains(expected), "{what}: {e}");
        assert!(e.starts_with(&path.display().to_string()), "{what}: {e}");
        assert!(!e.contains('\n'), "{what}: more than one line: {e}");
    }
    // Not JSON at all, and a truncated .glb.
    let e = load(&write(&dir, "junk.gltf", "{ nope"))
        .unwrap_err()
        .to_string();
    assert!(e.contains("not a valid glTF file"), "{e}");
    if let Some(duck) = external("gltf/Duck.glb") {
        let bytes = std::fs::read(duck).unwrap();
        let p = dir.join("truncated.glb");
        std::fs::write(&p, &bytes[..bytes.len() / 2]).unwrap();
        let e = load(&p).unwrap_err().to_string();
        assert!(e.contains("truncated.glb"), "{e}");
    }
    let p = dir.join("short.glb");
    std::fs::write(&p, b"glTF\x02\x00\x00\x00\xff\xff\x00\x00").unwrap();
    assert!(load(&p).unwrap_err().to_string().contains("short.glb"));
    std::fs::remove_dir_all(&dir).ok();
}
