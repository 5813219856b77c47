//! The Stylos network's forward pass at full size with random weights of the released shapes
//! (BF16 transformers, F32 heads, as the released checkpoint stores them), per stage: wall time,
//! FLOPs (`STYLOS-MODEL.md` §15.2's formulas, checked against its measured totals) and TFLOP/s on
//! the current adapter.
//!
//! `cargo bench --bench stylos_forward -- [--views=1] [--size=224] [--json]`
//! (lavapipe: 1 view at 224² takes a few minutes, most of it building and uploading 3.5 GB of
//! weights).
use std::time::Instant;

use stylos::gpu::{GpuContext, GpuOptions};
use stylos::model::stylos::{ReleasedDtype, StylosConfig, schema};
use stylos::nn::weights::WeightFile;
use stylos::pipeline::network::StylosNetwork;
use stylos::scene::Rgb8;

/// xorshift64*: fast, reproducible uniform numbers in [−1, 1).
struct Noise(u64);

impl Noise {
    fn next(&mut self) -> f32 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        let v = self.0.wrapping_mul(0x2545_f491_4f6c_dd1d);
        ((v >> 40) as f32 / (1u64 << 23) as f32) - 1.0
    }
}

fn bf16_bits(x: f32) -> u16 {
    let b = x.to_bits();
    ((b + 0x7fff + ((b >> 16) & 1)) >> 16) as u16
}

/// A safetensors file of the released schema with variance-preserving random weights.
fn random_checkpoint(cfg: &StylosConfig) -> Vec<u8> {
    let mut noise = Noise(0x9e37_79b9_7f4a_7c15);
    let mut header = serde_json::Map::new();
    let mut data: Vec<u8> = Vec::new();
    for (name, (shape, dtype)) in schema(cfg) {
        let n: usize = shape.iter().product();
        let fan_in: usize = shape.iter().skip(1).product::<usize>().max(1);
        let amp = if name.ends_with(".gamma") {
            0.0
        } else if shape.len() >= 2 && name.ends_with(".weight") {
            (3.0 / fan_in as f32).sqrt()
        } else if name.ends_with(".bias") || name.ends_with(".weight") {
            // Biases 0, norm gains exactly 1 (set below).
            0.0
        } else {
            0.1
        };
        // Norm gains 1, LayerScale 0.1, the depth head's last conv small (depth = exp near 1).
        let base = if name.ends_with(".gamma") {
            0.1
        } else if shape.len() == 1 && name.ends_with(".weight") {
            1.0
        } else {
            0.0
        };
        let amp = if name.starts_with("depth_head.scratch.output_conv2.2") {
            amp * 0.01
        } else {
            amp
        };
        let start = data.len();
        match dtype {
            ReleasedDtype::Bf16 => {
                data.reserve(2 * n);
                for _ in 0..n {
                    data.extend(bf16_bits(base + amp * noise.next()).to_le_bytes());
                }
            }
            ReleasedDtype::F32 => {
                data.reserve(4 * n);
                for _ in 0..n {
                    data.extend((base + amp * noise.next()).to_le_bytes());
                }
            }
        }
        let dt = if dtype == ReleasedDtype::Bf16 {
            "BF16"
        } else {
            "F32"
        };
        header.insert(
            format!("encoder.{name}"),
            serde_json::json!({"dtype": dt, "shape": shape, "data_offsets": [start, data.len()]}),
        );
    }
    let mut text = serde_json::Value::Object(header).to_string();
    while !text.len().is_multiple_of(8) {
        text.push(' ');
    }
    let mut file = (text.len() as u64).to_le_bytes().to_vec();
    file.extend(text.as_bytes());
    file.extend(data);
    file
}

/// A smooth colourful test image.
fn image(w: u32, h: u32, seed: u32) -> Rgb8 {
    let data = (0..w * h)
        .flat_map(|i| {
            let (x, y) = ((i % w) as f32 / w as f32, (i / w) as f32 / h as f32);
            let s = seed as f32;
            [
                (127.0 + 120.0 * (6.0 * x + s).sin()) as u8,
                (127.0 + 120.0 * (5.0 * y + 2.0 * s).sin()) as u8,
                (127.0 + 120.0 * (4.0 * (x + y) + s).cos()) as u8,
            ]
        })
        .collect();
    Rgb8::new(w, h, data).expect("sizes match")
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let arg = |key: &str, default: usize| {
        args.iter()
            .find_map(|a| a.strip_prefix(&format!("--{key}=")))
            .and_then(|v| v.parse().ok())
            .unwrap_or(default)
    };
    let (views, side) = (arg("views", 1), arg("size", 224));
    let json = args.iter().any(|a| a == "--json");
    let ctx = GpuContext::new(&GpuOptions::default()).unwrap_or_else(|e| {
        eprintln!("{e}");
        std::process::exit(1)
    });
    let cfg = StylosConfig::released();
    let t = Instant::now();
    let bytes = random_checkpoint(&cfg);
    let build_s = t.elapsed().as_secs_f64();
    let t = Instant::now();
    let file = WeightFile::from_bytes("random full-size weights", bytes).unwrap();
    let net = StylosNetwork::from_weights(&ctx, &cfg, &file).unwrap();
    drop(file);
    let load_s = t.elapsed().as_secs_f64();
    eprintln!(
        "random weights: {:.2} GB built in {build_s:.1} s, uploaded in {load_s:.1} s",
        net.weight_bytes as f64 / 1e9
    );
    let side = side as u32;
    let content: Vec<Rgb8> = (0..views).map(|v| image(side, side, v as u32)).collect();
    let style = image(side, side, 7);
    let t = Instant::now();
    let out = net.run(&ctx, &content, &style).unwrap();
    let total_ms = t.elapsed().as_secs_f64() * 1e3;
    let f = cfg.flops(views, side as usize, side as usize);
    let flops = |stage: &str| match stage {
        "tokens" => f.tokens,
        "camera" => f.camera,
        "heads" => f.heads,
        _ => 0.0,
    };
    let adapter = ctx.describe();
    if json {
        let rows: Vec<serde_json::Value> = out
            .stage_ms
            .iter()
            .map(|(s, ms)| serde_json::json!({"stage": s, "ms": ms, "flops": flops(s)}))
            .collect();
        println!(
            "{}",
            serde_json::json!({"adapter": adapter, "views": views, "size": side, "total_ms": total_ms, "stages": rows})
        );
        return;
    }
    println!("adapter: {adapter}; {views} view(s) of {side}², random full-size weights");
    println!(
        "{:>8} {:>11} {:>9} {:>9}",
        "stage", "ms", "TFLOP", "TFLOP/s"
    );
    for (stage, ms) in &out.stage_ms {
        let fl = flops(stage);
        let rate = if fl > 0.0 {
            format!("{:.4}", fl / 1e12 / (ms / 1e3))
        } else {
            "-".into()
        };
        println!("{stage:>8} {ms:>11.1} {:>9.4} {rate:>9}", fl / 1e12);
    }
    let all = f.tokens + f.camera + f.heads;
    println!(
        "{:>8} {total_ms:>11.1} {:>9.4} {:>9.4}",
        "total",
        all / 1e12,
        all / 1e12 / (total_ms / 1e3)
    );
    println!("{} Gaussians from {} pixels", out.scene.len(), out.points);
}
