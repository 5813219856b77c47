//! The default content the project ships, made here from code (no third-party data): a small room
//! scene (`assets/scenes/still_life.glb`: a checkered floor, brick walls, a wooden box, a striped
//! sphere, a ringed cylinder and a hatched pyramid, all with procedural textures whose structure a
//! stylization visibly changes) and three procedural style images (`assets/styles/`). Everything is
//! deterministic, so `cargo run -p stylos-scene --example make_default_assets` rewrites the
//! committed files byte for byte (a test checks it).
use std::f32::consts::{PI, TAU};

use serde_json::{Value, json};
use stylos_splat::vec3::{cross, sub};

/// The unit vector along `v` (the generator's geometry is never degenerate).
fn normalize(v: [f32; 3]) -> [f32; 3] {
    stylos_splat::vec3::normalize(v).expect("non-degenerate generated geometry")
}

/// The default scene's file name under `assets/scenes/`.
pub const SCENE_NAME: &str = "still_life.glb";
/// The default style images, by file name under `assets/styles/`.
pub const STYLE_NAMES: [&str; 3] = ["swirls.png", "mosaic.png", "ink_hatch.png"];

/// A small deterministic generator (xorshift), so outputs never depend on a crate's version.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> f32 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        (self.0 >> 40) as f32 / (1u64 << 24) as f32
    }
}

/// Smooth value noise in [0, 1] on a `cells`-periodic lattice.
fn value_noise(seed: u64, x: f32, y: f32, cells: usize) -> f32 {
    let hash = |i: usize, j: usize| {
        let mut h = seed
            ^ ((i % cells) as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15)
            ^ ((j % cells) as u64).wrapping_mul(0xC2B2_AE3D_27D4_EB4F);
        h ^= h >> 29;
        h = h.wrapping_mul(0xBF58_476D_1CE4_E5B9);
        h ^= h >> 32;
        (h >> 40) as f32 / (1u64 << 24) as f32
    };
    let (fx, fy) = (x * cells as f32, y * cells as f32);
    let (i, j) = (fx.floor() as usize, fy.floor() as usize);
    let (tx, ty) = (fx - fx.floor(), fy - fy.floor());
    let s = |t: f32| t * t * (3.0 - 2.0 * t);
    let (sx, sy) = (s(tx), s(ty));
    let a = hash(i, j) * (1.0 - sx) + hash(i + 1, j) * sx;
    let b = hash(i, j + 1) * (1.0 - sx) + hash(i + 1, j + 1) * sx;
    a * (1.0 - sy) + b * sy
}

fn mix(a: [f32; 3], b: [f32; 3], t: f32) -> [f32; 3] {
    [0, 1, 2].map(|k| a[k] + (b[k] - a[k]) * t.clamp(0.0, 1.0))
}

/// An image from a function of (u, v) in [0, 1)² to RGB in [0, 1], as PNG bytes.
fn png(size: u32, f: impl Fn(f32, f32) -> [f32; 3]) -> Vec<u8> {
    let img = image::RgbImage::from_fn(size, size, |x, y| {
        let c = f(
            (x as f32 + 0.5) / size as f32,
            (y as f32 + 0.5) / size as f32,
        );
        image::Rgb(c.map(|v| (v.clamp(0.0, 1.0) * 255.0).round() as u8))
    });
    let mut out = Vec::new();
    img.write_to(&mut std::io::Cursor::new(&mut out), image::ImageFormat::Png)
        .expect("PNG encoding of an in-memory image");
    out
}

fn checks(u: f32, v: f32) -> [f32; 3] {
    let on = ((u * 8.0).floor() as i32 + (v * 8.0).floor() as i32) % 2 == 0;
    let grain = 0.08 * value_noise(1, u, v, 32);
    let base = if on {
        [0.93, 0.89, 0.78]
    } else {
        [0.12, 0.42, 0.45]
    };
    base.map(|c| c - grain)
}

fn bricks(u: f32, v: f32) -> [f32; 3] {
    let rows = 8.0;
    let row = (v * rows).floor();
    let shift = if row as i32 % 2 == 0 { 0.0 } else { 0.5 };
    let x = u * 4.0 + shift;
    let (fx, fy) = (x - x.floor(), v * rows - row);
    let mortar = fx < 0.04 || fy < 0.08;
    if mortar {
        return [0.78, 0.76, 0.72];
    }
    let id = value_noise(2, (x.floor() + 0.5) / 8.0, (row + 0.5) / rows, 8);
    let speck = 0.12 * value_noise(3, u, v, 64);
    mix([0.55, 0.18, 0.12], [0.72, 0.36, 0.22], id).map(|c| c - speck)
}

fn wood(u: f32, v: f32) -> [f32; 3] {
    let (dx, dy) = (u - 0.3, v - 0.5);
    let warp = 0.15 * value_noise(4, u, v, 4);
    let r = (dx * dx * 4.0 + dy * dy).sqrt() + warp;
    let ring = 0.5 + 0.5 * (r * 60.0).sin();
    let fibre = 0.1 * value_noise(5, u * 0.2, v, 64);
    mix([0.45, 0.26, 0.12], [0.75, 0.52, 0.3], ring).map(|c| c - fibre)
}

fn stripes(u: f32, v: f32) -> [f32; 3] {
    let s = ((u + v) * 10.0).fract();
    if s < 0.5 {
        [0.95, 0.78, 0.15]
    } else {
        [0.15, 0.25, 0.6]
    }
}

fn rings(u: f32, v: f32) -> [f32; 3] {
    let band = (v * 6.0).floor() as i32 % 3;
    let wobble = 0.04 * (u * TAU * 3.0).sin();
    let edge = ((v + wobble) * 6.0).fract() < 0.1;
    if edge {
        return [0.1, 0.1, 0.1];
    }
    [[0.8, 0.2, 0.35], [0.95, 0.95, 0.9], [0.2, 0.6, 0.3]][band as usize]
}

fn hatch(u: f32, v: f32) -> [f32; 3] {
    let a = ((u * 24.0 + v * 24.0).fract() < 0.15) as i32 as f32;
    let b = ((u * 24.0 - v * 24.0).rem_euclid(1.0) < 0.15) as i32 as f32;
    mix([0.9, 0.55, 0.2], [0.25, 0.12, 0.05], a.max(b * 0.7))
}

/// The three style images: swirling strokes, a mosaic, an ink hatch (PNG bytes, in
/// [`STYLE_NAMES`] order).
pub fn style_images() -> [Vec<u8>; 3] {
    let swirls = png(384, |u, v| {
        let w1 = value_noise(10, u, v, 4) * 4.0;
        let w2 = value_noise(11, u + 0.3, v, 4) * 4.0;
        let t = ((u * 9.0 + w1).sin() * (v * 7.0 + w2).cos() * 3.0 + w1).sin() * 0.5 + 0.5;
        let streak = 0.15 * ((u * 80.0 + w2 * 10.0).sin() * 0.5 + 0.5);
        mix(
            mix([0.05, 0.1, 0.35], [0.95, 0.6, 0.1], t),
            [0.95, 0.9, 0.7],
            streak,
        )
    });
    // Voronoi cells with dark grout.
    let mut rng = Rng(0x5EED_1234_ABCD_0001);
    let sites: Vec<([f32; 2], [f32; 3])> = (0..60)
        .map(|_| {
            let p = [rng.next(), rng.next()];
            let hue = rng.next();
            let c = [0, 1, 2].map(|k| 0.5 + 0.45 * (TAU * (hue + k as f32 / 3.0)).cos());
            (p, c)
        })
        .collect();
    let mosaic = png(384, |u, v| {
        let mut d = [(f32::MAX, 0usize), (f32::MAX, 0usize)];
        for (i, (p, _)) in sites.iter().enumerate() {
            let (dx, dy) = (
                (u - p[0] + 1.5).rem_euclid(1.0) - 0.5,
                (v - p[1] + 1.5).rem_euclid(1.0) - 0.5,
            );
            let e = dx * dx + dy * dy;
            if e < d[0].0 {
                d = [(e, i), d[0]];
            } else if e < d[1].0 {
                d[1] = (e, i);
            }
        }
        if d[1].0.sqrt() - d[0].0.sqrt() < 0.008 {
            [0.08, 0.07, 0.06]
        } else {
            sites[d[0].1].1
        }
    });
    let ink = png(384, |u, v| {
        let shade = value_noise(12, u, v, 3);
        let line = |a: f32, period: f32| ((a * period).fract() < 0.18) as i32 as f32;
        let h1 = line(u + v, 40.0) * (shade > 0.3) as i32 as f32;
        let h2 = line(u - v + 2.0, 40.0) * (shade > 0.55) as i32 as f32;
        let h3 = line(v, 60.0) * (shade > 0.75) as i32 as f32;
        let ink = h1.max(h2).max(h3);
        mix([0.96, 0.93, 0.85], [0.05, 0.05, 0.1], ink)
    });
    [swirls, mosaic, ink]
}

/// Triangle mesh data of one object.
#[derive(Default)]
struct Mesh {
    positions: Vec<[f32; 3]>,
    normals: Vec<[f32; 3]>,
    uvs: Vec<[f32; 2]>,
    indices: Vec<u32>,
}

impl Mesh {
    fn vertex(&mut self, p: [f32; 3], n: [f32; 3], uv: [f32; 2]) -> u32 {
        self.positions.push(p);
        self.normals.push(n);
        self.uvs.push(uv);
        self.positions.len() as u32 - 1
    }

    /// A quad from corner `o` along edges `a` and `b` (counter-clockwise seen from the normal side),
    /// with texture coordinates up to `reps`.
    fn quad(&mut self, o: [f32; 3], a: [f32; 3], b: [f32; 3], reps: [f32; 2]) {
        let n = normalize(cross(a, b));
        let at = |s: f32, t: f32| [0, 1, 2].map(|k| o[k] + s * a[k] + t * b[k]);
        let i = [
            self.vertex(at(0.0, 0.0), n, [0.0, reps[1]]),
            self.vertex(at(1.0, 0.0), n, [reps[0], reps[1]]),
            self.vertex(at(1.0, 1.0), n, [reps[0], 0.0]),
            self.vertex(at(0.0, 1.0), n, [0.0, 0.0]),
        ];
        self.indices.extend([i[0], i[1], i[2], i[0], i[2], i[3]]);
    }

    fn cuboid(c: [f32; 3], h: [f32; 3]) -> Self {
        let mut m = Mesh::default();
        let (x, y, z) = (
            [2.0 * h[0], 0.0, 0.0],
            [0.0, 2.0 * h[1], 0.0],
            [0.0, 0.0, 2.0 * h[2]],
        );
        let neg = |v: [f32; 3]| v.map(|k| -k);
        let lo = [c[0] - h[0], c[1] - h[1], c[2] - h[2]];
        let hi = [c[0] + h[0], c[1] + h[1], c[2] + h[2]];
        m.quad([lo[0], lo[1], hi[2]], x, y, [1.0, 1.0]); // +z
        m.quad([hi[0], lo[1], lo[2]], neg(x), y, [1.0, 1.0]); // −z
        m.quad([hi[0], lo[1], hi[2]], neg(z), y, [1.0, 1.0]); // +x
        m.quad([lo[0], lo[1], lo[2]], z, y, [1.0, 1.0]); // −x
        m.quad([lo[0], hi[1], hi[2]], x, neg(z), [1.0, 1.0]); // +y
        m.quad([lo[0], lo[1], lo[2]], x, z, [1.0, 1.0]); // −y
        m
    }

    fn sphere(c: [f32; 3], r: f32, seg: usize, rings: usize) -> Self {
        let mut m = Mesh::default();
        for i in 0..=rings {
            let t = PI * i as f32 / rings as f32;
            for j in 0..=seg {
                let p = TAU * j as f32 / seg as f32;
                let n = [t.sin() * p.cos(), t.cos(), -t.sin() * p.sin()];
                m.vertex(
                    [0, 1, 2].map(|k| c[k] + r * n[k]),
                    n,
                    [j as f32 / seg as f32, i as f32 / rings as f32],
                );
            }
        }
        for i in 0..rings as u32 {
            for j in 0..seg as u32 {
                let (a, b) = (i * (seg as u32 + 1) + j, (i + 1) * (seg as u32 + 1) + j);
                m.indices.extend([a, b, a + 1, a + 1, b, b + 1]);
            }
        }
        m
    }

    fn cylinder(c: [f32; 3], r: f32, h: f32, seg: usize) -> Self {
        let mut m = Mesh::default();
        for j in 0..=seg {
            let p = TAU * j as f32 / seg as f32;
            let n = [p.cos(), 0.0, -p.sin()];
            let u = j as f32 / seg as f32;
            m.vertex([c[0] + r * n[0], c[1], c[2] + r * n[2]], n, [u, 1.0]);
            m.vertex([c[0] + r * n[0], c[1] + h, c[2] + r * n[2]], n, [u, 0.0]);
        }
        for j in 0..seg as u32 {
            let (a, b) = (2 * j, 2 * j + 2);
            m.indices.extend([a, b, a + 1, a + 1, b, b + 1]);
        }
        let top = m.vertex([c[0], c[1] + h, c[2]], [0.0, 1.0, 0.0], [0.5, 0.5]);
        let first = m.positions.len() as u32;
        for j in 0..=seg {
            let p = TAU * j as f32 / seg as f32;
            m.vertex(
                [c[0] + r * p.cos(), c[1] + h, c[2] - r * p.sin()],
                [0.0, 1.0, 0.0],
                [0.5 + 0.5 * p.cos(), 0.5 - 0.5 * p.sin()],
            );
        }
        for j in 0..seg as u32 {
            m.indices.extend([top, first + j, first + j + 1]);
        }
        m
    }

    fn pyramid(c: [f32; 3], half: f32, h: f32) -> Self {
        let mut m = Mesh::default();
        let apex = [c[0], c[1] + h, c[2]];
        let base = [[-1.0, 1.0], [1.0, 1.0], [1.0, -1.0], [-1.0, -1.0]]
            .map(|[x, z]| [c[0] + half * x, c[1], c[2] + half * z]);
        for k in 0..4 {
            let (a, b) = (base[k], base[(k + 1) % 4]);
            let n = normalize(cross(sub(b, a), sub(apex, a)));
            let i = [
                m.vertex(a, n, [0.0, 1.0]),
                m.vertex(b, n, [1.0, 1.0]),
                m.vertex(apex, n, [0.5, 0.0]),
            ];
            m.indices.extend(i);
        }
        m
    }
}

/// Accumulates buffer views and accessors into one binary chunk.
#[derive(Default)]
struct Bin {
    data: Vec<u8>,
    views: Vec<Value>,
    accessors: Vec<Value>,
}

impl Bin {
    fn view(&mut self, bytes: &[u8], target: Option<u32>) -> usize {
        while !self.data.len().is_multiple_of(4) {
            self.data.push(0);
        }
        let mut v = json!({"buffer": 0, "byteOffset": self.data.len(), "byteLength": bytes.len()});
        if let Some(t) = target {
            v["target"] = t.into();
        }
        self.data.extend_from_slice(bytes);
        self.views.push(v);
        self.views.len() - 1
    }

    fn floats<const N: usize>(&mut self, values: &[[f32; N]], kind: &str, bounds: bool) -> usize {
        let bytes: Vec<u8> = values
            .iter()
            .flatten()
            .flat_map(|v| v.to_le_bytes())
            .collect();
        let view = self.view(&bytes, Some(34962));
        let mut a =
            json!({"bufferView": view, "componentType": 5126, "count": values.len(), "type": kind});
        if bounds {
            let lo: Vec<f32> = (0..N)
                .map(|k| values.iter().map(|v| v[k]).fold(f32::MAX, f32::min))
                .collect();
            let hi: Vec<f32> = (0..N)
                .map(|k| values.iter().map(|v| v[k]).fold(f32::MIN, f32::max))
                .collect();
            a["min"] = json!(lo);
            a["max"] = json!(hi);
        }
        self.accessors.push(a);
        self.accessors.len() - 1
    }

    fn indices(&mut self, values: &[u32]) -> usize {
        let bytes: Vec<u8> = values.iter().flat_map(|v| v.to_le_bytes()).collect();
        let view = self.view(&bytes, Some(34963));
        self.accessors
            .push(json!({"bufferView": view, "componentType": 5125, "count": values.len(), "type": "SCALAR"}));
        self.accessors.len() - 1
    }
}

/// The default scene as GLB bytes. The room's floor is y = 0, up is +y, about 4 m across; eight
/// cameras look at it from the open side.
pub fn scene_glb() -> Vec<u8> {
    let textures: [(&str, Vec<u8>); 6] = [
        ("checks", png(256, checks)),
        ("bricks", png(256, bricks)),
        ("wood", png(256, wood)),
        ("stripes", png(256, stripes)),
        ("rings", png(256, rings)),
        ("hatch", png(256, hatch)),
    ];
    // (name, mesh, texture index)
    let objects: Vec<(&str, Mesh, usize)> = vec![
        (
            "floor",
            {
                let mut m = Mesh::default();
                m.quad(
                    [-2.0, 0.0, 2.0],
                    [4.0, 0.0, 0.0],
                    [0.0, 0.0, -4.0],
                    [2.0, 2.0],
                );
                m
            },
            0,
        ),
        (
            "back wall",
            {
                let mut m = Mesh::default();
                m.quad(
                    [-2.0, 0.0, -2.0],
                    [4.0, 0.0, 0.0],
                    [0.0, 2.5, 0.0],
                    [2.0, 1.25],
                );
                m
            },
            1,
        ),
        (
            "left wall",
            {
                let mut m = Mesh::default();
                m.quad(
                    [-2.0, 0.0, 2.0],
                    [0.0, 0.0, -4.0],
                    [0.0, 2.5, 0.0],
                    [2.0, 1.25],
                );
                m
            },
            1,
        ),
        (
            "box",
            Mesh::cuboid([-0.7, 0.35, -0.5], [0.45, 0.35, 0.35]),
            2,
        ),
        ("sphere", Mesh::sphere([0.55, 0.45, 0.2], 0.45, 40, 20), 3),
        (
            "cylinder",
            Mesh::cylinder([-0.3, 0.0, 0.8], 0.3, 0.9, 40),
            4,
        ),
        ("pyramid", Mesh::pyramid([1.1, 0.0, -0.9], 0.4, 0.8), 5),
    ];
    let mut bin = Bin::default();
    let mut images = Vec::new();
    for (_, bytes) in &textures {
        let view = bin.view(bytes, None);
        images.push(json!({"bufferView": view, "mimeType": "image/png"}));
    }
    let mut meshes = Vec::new();
    let mut nodes = Vec::new();
    for (name, m, tex) in &objects {
        let pos = bin.floats(&m.positions, "VEC3", true);
        let nrm = bin.floats(&m.normals, "VEC3", false);
        let uv = bin.floats(&m.uvs, "VEC2", false);
        let idx = bin.indices(&m.indices);
        meshes.push(json!({"name": name, "primitives": [{
            "attributes": {"POSITION": pos, "NORMAL": nrm, "TEXCOORD_0": uv},
            "indices": idx, "material": tex}]}));
        nodes.push(json!({"name": name, "mesh": meshes.len() - 1}));
    }
    // Eight cameras on an arc over the room's open corner, looking at its centre (glTF cameras look
    // down their −z axis, y up; node matrices are column-major).
    let target = [0.0f32, 0.5, 0.0];
    for k in 0..8 {
        let a = (6.0 + 78.0 * k as f32 / 7.0).to_radians();
        let el = 28f32.to_radians();
        let eye = [
            4.6 * el.cos() * a.sin(),
            0.5 + 4.6 * el.sin(),
            4.6 * el.cos() * a.cos(),
        ];
        let z = normalize(sub(eye, target));
        let x = normalize(cross([0.0, 1.0, 0.0], z));
        let y = cross(z, x);
        let matrix: Vec<f32> = [x, y, z, eye]
            .iter()
            .zip([0.0, 0.0, 0.0, 1.0])
            .flat_map(|(c, w)| [c[0], c[1], c[2], w])
            .collect();
        nodes.push(json!({"name": format!("camera {k}"), "camera": 0, "matrix": matrix}));
    }
    let materials: Vec<Value> = textures
        .iter()
        .enumerate()
        .map(|(i, (name, _))| {
            json!({"name": name, "pbrMetallicRoughness": {
            "baseColorTexture": {"index": i}, "metallicFactor": 0.0, "roughnessFactor": 1.0}})
        })
        .collect();
    let tex_json: Vec<Value> = (0..textures.len())
        .map(|i| json!({"sampler": 0, "source": i}))
        .collect();
    while !bin.data.len().is_multiple_of(4) {
        bin.data.push(0);
    }
    let doc = json!({
        "asset": {"version": "2.0", "generator": "stylos-scene default_assets"},
        "scene": 0,
        "scenes": [{"name": "still life", "nodes": (0..nodes.len()).collect::<Vec<_>>()}],
        "cameras": [{"type": "perspective", "perspective": {"yfov": 0.75, "znear": 0.05, "aspectRatio": 1.0}}],
        "nodes": nodes,
        "meshes": meshes,
        "materials": materials,
        "textures": tex_json,
        "samplers": [{"magFilter": 9729, "minFilter": 9729, "wrapS": 10497, "wrapT": 10497}],
        "images": images,
        "accessors": bin.accessors,
        "bufferViews": bin.views,
        "buffers": [{"byteLength": bin.data.len()}],
    });
    let mut text = doc.to_string().into_bytes();
    while !text.len().is_multiple_of(4) {
        text.push(b' ');
    }
    let total = 12 + 8 + text.len() + 8 + bin.data.len();
    let mut out = Vec::with_capacity(total);
    out.extend_from_slice(b"glTF");
    out.extend_from_slice(&2u32.to_le_bytes());
    out.extend_from_slice(&(total as u32).to_le_bytes());
    out.extend_from_slice(&(text.len() as u32).to_le_bytes());
    out.extend_from_slice(b"JSON");
    out.extend_from_slice(&text);
    out.extend_from_slice(&(bin.data.len() as u32).to_le_bytes());
    out.extend_from_slice(b"BIN\0");
    out.extend_from_slice(&bin.data);
    out
}
