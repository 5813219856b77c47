//! What each way of reading memory costs a kernel on the current adapter: storage buffers, uniform
//! blocks, textures, workgroup memory and subgroup broadcasts, next to plain multiply-adds.
//! `cargo run --release -p stylos-nn --example load_paths`. Each variant runs 16 independent
//! operations per loop iteration in 16,384 invocations; the table gives the median of 5 runs per
//! operation and lane, and per operation of 8 lanes on one of two cores (what a subgroup pays on
//! lavapipe). The conv kernels' texture variants (tools/gen_conv_texture.py) follow from it.
use std::time::Instant;

use stylos_nn::GpuContext;

const HEADER: &str = r#"
@group(0) @binding(0) var<storage, read> xs: array<f32>;
@group(0) @binding(1) var<storage, read> xv: array<vec4f>;
@group(0) @binding(2) var<uniform> u: array<vec4f, 4096>;
@group(0) @binding(3) var tex: texture_2d<f32>;
@group(0) @binding(4) var<storage, read_write> out: array<f32>;
@group(0) @binding(5) var tex3: texture_3d<f32>;
@group(0) @binding(6) var stex: texture_storage_3d<rgba32float, write>;
@group(0) @binding(7) var<storage, read_write> outv: array<vec4f>;
@group(0) @binding(8) var rtex3: texture_storage_3d<rgba32float, read>;
var<workgroup> sh: array<f32, 1024>;
override K: u32 = 1024u;
fn sink(g: u32, a: vec4f) {
    let s = a.x + a.y + a.z + a.w;
    if (s == 12345.678) {
        out[0] = xs[0] + xv[0].x + u[0].x + textureLoad(tex, vec2i(0), 0).x + sh[0] + textureLoad(tex3, vec3i(0), 0).x + outv[0].x + textureLoad(rtex3, vec3i(0)).x;
        textureStore(stex, vec3i(0), a);
    }
    out[g] = s;
}
"#;

fn variants() -> Vec<(&'static str, String, u32)> {
    // (name, body, ops per iteration): 16 independent ops per loop iteration.
    let rep = |f: &dyn Fn(usize) -> String| (0..16).map(f).collect::<Vec<_>>().join("\n");
    vec![
        ("empty loop", String::new(), 16),
        (
            "fma (per SIMD fma)",
            rep(&|k| format!("a{} = fma(a{}, vec4f(1.0001), vec4f(0.5));", k % 8, k % 8)),
            64,
        ),
        (
            "fma x4 nested per assignment",
            rep(&|k| {
                format!(
                    "a{} = fma(fma(fma(fma(a{}, vec4f(1.0001), vec4f(0.5)), vec4f(0.9999), vec4f(0.1)), vec4f(1.0001), vec4f(0.5)), vec4f(0.9999), vec4f(0.1));",
                    k % 8,
                    k % 8
                )
            }),
            256,
        ),
        (
            "fma scalar f32 per assignment",
            rep(&|k| format!("a{}.x = fma(a{}.x, 1.0001, 0.5);", k % 8, k % 8)),
            16,
        ),
        (
            "fma 3 vec4 acc (12 regs)",
            rep(&|k| format!("a{} = fma(a{}, vec4f(1.0001), vec4f(0.5));", k % 3, k % 3)),
            64,
        ),
        (
            "fma 2 vec4 acc (8 regs)",
            rep(&|k| format!("a{} = fma(a{}, vec4f(1.0001), vec4f(0.5));", k % 2, k % 2)),
            64,
        ),
        (
            "fma 3 vec4 acc, bcast from b",
            rep(&|k| format!("a{} = fma(vec4f(b[{}]), c, a{});", k % 3, k % 4, k % 3)),
            64,
        ),
        (
            "texture3d vec4 varying",
            rep(&|k| {
                format!(
                    "a{} += textureLoad(tex3, vec3i(i32(g & 63u), i32((i + {k}u * 16u) & 63u), i32((g >> 6u) & 63u)), 0);",
                    k % 8
                )
            }),
            16,
        ),
        (
            "storage texture3d read vec4 varying",
            rep(&|k| {
                format!(
                    "a{} += textureLoad(rtex3, vec3i(i32(g & 63u), i32((i + {k}u * 16u) & 63u), i32((g >> 6u) & 63u)));",
                    k % 8
                )
            }),
            16,
        ),
        (
            "store ssbo vec4 varying",
            rep(&|k| format!("outv[(g * 16u + {k}u) & 262143u] = a{};", k % 8)),
            16,
        ),
        (
            "store ssbo f32 varying",
            rep(&|k| format!("out[(g * 16u + {k}u) & 16383u] = a{}.x;", k % 8)),
            16,
        ),
        (
            "store texture3d vec4 varying",
            rep(&|k| {
                format!(
                    "textureStore(stex, vec3i(i32(g & 63u), i32((i + {k}u * 16u) & 63u), i32((g >> 6u) & 63u)), a{});",
                    k % 8
                )
            }),
            16,
        ),
        (
            "ssbo f32 varying",
            rep(&|k| {
                format!(
                    "a{}.x += xs[(g * 8u + i * 64u + {k}u * 4096u) & 1048575u];",
                    k % 8
                )
            }),
            16,
        ),
        (
            "ssbo vec4 varying",
            rep(&|k| {
                format!(
                    "a{} += xv[(g * 2u + i * 64u + {k}u * 1024u) & 262143u];",
                    k % 8
                )
            }),
            16,
        ),
        (
            "ssbo f32 uniform(loop)",
            rep(&|k| format!("a{}.x += xs[(i * 64u + {k}u) & 1048575u];", k % 8)),
            16,
        ),
        (
            "ssbo vec4 small contiguous",
            rep(&|k| format!("a{} += xv[(li + i * 16u + {k}u * 64u) & 4095u];", k % 8)),
            16,
        ),
        (
            "ssbo f32 small contiguous",
            rep(&|k| format!("a{}.x += xs[(li + i * 16u + {k}u * 64u) & 4095u];", k % 8)),
            16,
        ),
        (
            "ubo vec4 dynamic(loop)",
            rep(&|k| format!("a{} += u[(i + {k}u * 200u) & 4095u];", k % 8)),
            16,
        ),
        (
            "ubo f32 dynamic(loop)",
            rep(&|k| format!("a{}.x += u[(i + {k}u * 200u) & 4095u].x;", k % 8)),
            16,
        ),
        (
            "ubo vec4 varying",
            rep(&|k| format!("a{} += u[(g + i + {k}u * 200u) & 4095u];", k % 8)),
            16,
        ),
        (
            "ubo f32 const",
            rep(&|k| format!("a{}.x += u[{}u].x;", k % 8, k * 7)),
            16,
        ),
        (
            "ubo bcast+fma const",
            rep(&|k| format!("a{} = fma(vec4f(u[{}u].x), b, a{});", k % 8, k * 7, k % 8)),
            64,
        ),
        (
            "texture vec4 varying",
            rep(&|k| {
                format!(
                    "a{} += textureLoad(tex, vec2i(i32(g & 255u), i32((i + {k}u * 16u) & 255u)), 0);",
                    k % 8
                )
            }),
            16,
        ),
        (
            "shared f32 varying",
            rep(&|k| format!("a{}.x += sh[(li + i + {k}u * 64u) & 1023u];", k % 8)),
            16,
        ),
        (
            "subgroupBroadcast f32",
            rep(&|k| format!("a{}.x += subgroupBroadcast(b.x, {}u);", k % 8, k % 8)),
            16,
        ),
    ]
}

fn main() {
    let ctx = GpuContext::new(&Default::default()).unwrap();
    println!("{}", ctx.describe());
    let d = &ctx.device;
    let n_inv: u32 = 64 * 256;
    let xs = d.create_buffer(&wgpu::BufferDescriptor {
        label: None,
        size: 4 << 20,
        usage: wgpu::BufferUsages::STORAGE,
        mapped_at_creation: false,
    });
    let ub = d.create_buffer(&wgpu::BufferDescriptor {
        label: None,
        size: 65536,
        usage: wgpu::BufferUsages::UNIFORM,
        mapped_at_creation: false,
    });
    let out = d.create_buffer(&wgpu::BufferDescriptor {
        label: None,
        size: (n_inv as u64) * 4,
        usage: wgpu::BufferUsages::STORAGE,
        mapped_at_creation: false,
    });
    let tex = d.create_texture(&wgpu::TextureDescriptor {
        label: None,
        size: wgpu::Extent3d {
            width: 256,
            height: 256,
            depth_or_array_layers: 1,
        },
        mip_level_count: 1,
        sample_count: 1,
        dimension: wgpu::TextureDimension::D2,
        format: wgpu::TextureFormat::Rgba32Float,
        usage: wgpu::TextureUsages::TEXTURE_BINDING,
        view_formats: &[],
    });
    let view = tex.create_view(&Default::default());
    let mk3 = |usage| {
        d.create_texture(&wgpu::TextureDescriptor {
            label: None,
            size: wgpu::Extent3d {
                width: 64,
                height: 64,
                depth_or_array_layers: 64,
            },
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D3,
            format: wgpu::TextureFormat::Rgba32Float,
            usage,
            view_formats: &[],
        })
    };
    let t3 = mk3(wgpu::TextureUsages::TEXTURE_BINDING);
    let s3 = mk3(wgpu::TextureUsages::STORAGE_BINDING);
    let r3 = mk3(wgpu::TextureUsages::STORAGE_BINDING);
    let v3 = t3.create_view(&Default::default());
    let rv3 = r3.create_view(&Default::default());
    let sv3 = s3.create_view(&Default::default());
    let outv = d.create_buffer(&wgpu::BufferDescriptor {
        label: None,
        size: 4 << 20,
        usage: wgpu::BufferUsages::STORAGE,
        mapped_at_creation: false,
    });
    for (name, body, ops) in variants() {
        let src = format!(
            "{HEADER}\n@compute @workgroup_size(64) fn main(@builtin(global_invocation_id) gid: vec3u, @builtin(local_invocation_index) li: u32) {{\n let g = gid.x;\n var a0 = vec4f(f32(g)); var a1 = vec4f(1.0); var a2 = vec4f(2.0); var a3 = vec4f(3.0); var a4 = vec4f(4.0); var a5 = vec4f(5.0); var a6 = vec4f(6.0); var a7 = vec4f(7.0); let b = vec4f(f32(li)); let c = vec4f(f32(g));\n for (var i = 0u; i < K; i++) {{\n{body}\n }}\n sink(g, a0 + a1 + a2 + a3 + a4 + a5 + a6 + a7);\n}}\n"
        );
        let m = d.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: None,
            source: wgpu::ShaderSource::Wgsl(src.into()),
        });
        let iters: u32 = 128;
        let pl = d.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
            label: None,
            layout: None,
            module: &m,
            entry_point: Some("main"),
            compilation_options: wgpu::PipelineCompilationOptions {
                constants: &[("K", iters as f64)],
                ..Default::default()
            },
            cache: None,
        });
        let bg = d.create_bind_group(&wgpu::BindGroupDescriptor {
            label: None,
            layout: &pl.get_bind_group_layout(0),
            entries: &[
                wgpu::BindGroupEntry {
                    binding: 0,
                    resource: xs.as_entire_binding(),
                },
                wgpu::BindGroupEntry {
                    binding: 1,
                    resource: xs.as_entire_binding(),
                },
                wgpu::BindGroupEntry {
                    binding: 2,
                    resource: ub.as_entire_binding(),
                },
                wgpu::BindGroupEntry {
                    binding: 3,
                    resource: wgpu::BindingResource::TextureView(&view),
                },
                wgpu::BindGroupEntry {
                    binding: 4,
                    resource: out.as_entire_binding(),
                },
                wgpu::BindGroupEntry {
                    binding: 5,
                    resource: wgpu::BindingResource::TextureView(&v3),
                },
                wgpu::BindGroupEntry {
                    binding: 6,
                    resource: wgpu::BindingResource::TextureView(&sv3),
                },
                wgpu::BindGroupEntry {
                    binding: 7,
                    resource: outv.as_entire_binding(),
                },
                wgpu::BindGroupEntry {
                    binding: 8,
                    resource: wgpu::BindingResource::TextureView(&rv3),
                },
            ],
        });
        let run = || {
            let mut enc = d.create_command_encoder(&Default::default());
            {
                let mut p = enc.begin_compute_pass(&Default::default());
                p.set_pipeline(&pl);
                p.set_bind_group(0, &bg, &[]);
                p.dispatch_workgroups(n_inv / 64, 1, 1);
            }
            let t = Instant::now();
            ctx.queue.submit([enc.finish()]);
            ctx.wait_idle().unwrap();
            t.elapsed().as_secs_f64()
        };
        run();
        let mut ts: Vec<f64> = (0..5).map(|_| run()).collect();
        ts.sort_by(f64::total_cmp);
        let per = ts[2] / (n_inv as f64 * iters as f64 * ops as f64) * 1e9;
        // ns per op per invocation, and per 8-lane group on one of 2 cores: x 8 / 2 threads
        println!(
            "{name:34} {:8.3} ms  {:7.3} ns/op/lane  ~{:6.1} ns per subgroup-op",
            ts[2] * 1e3,
            per,
            per * 8.0 * 2.0
        );
    }
    dispatch_overhead(&ctx);
}

/// Wall time per dispatch of a one-workgroup kernel, 200 in one submission: what a short kernel
/// costs beyond its own work (bind group, pipeline and the driver's dispatch).
fn dispatch_overhead(ctx: &GpuContext) {
    let d = &ctx.device;
    let out = d.create_buffer(&wgpu::BufferDescriptor {
        label: None,
        size: 256,
        usage: wgpu::BufferUsages::STORAGE,
        mapped_at_creation: false,
    });
    let m = d.create_shader_module(wgpu::ShaderModuleDescriptor {
        label: None,
        source: wgpu::ShaderSource::Wgsl(
            "@group(0) @binding(0) var<storage, read_write> o: array<f32>;\n@compute @workgroup_size(64) fn main(@builtin(local_invocation_index) i: u32) { o[i] = f32(i); }".into(),
        ),
    });
    let pl = d.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
        label: None,
        layout: None,
        module: &m,
        entry_point: Some("main"),
        compilation_options: Default::default(),
        cache: None,
    });
    let count = 200;
    let bind_group = || {
        d.create_bind_group(&wgpu::BindGroupDescriptor {
            label: None,
            layout: &pl.get_bind_group_layout(0),
            entries: &[wgpu::BindGroupEntry {
                binding: 0,
                resource: out.as_entire_binding(),
            }],
        })
    };
    // The median of 5 runs after a warm-up.
    let median = |run: &dyn Fn() -> f64| {
        run();
        let mut ts: Vec<f64> = (0..5).map(|_| run()).collect();
        ts.sort_by(f64::total_cmp);
        ts[2]
    };
    // µs per dispatch of a command buffer of `count` one-workgroup dispatches, submitted and waited for.
    let median_us = |record: &dyn Fn() -> wgpu::CommandBuffer| {
        median(&|| {
            let t = Instant::now();
            ctx.queue.submit([record()]);
            ctx.wait_idle().unwrap();
            t.elapsed().as_secs_f64() / count as f64 * 1e6
        })
    };
    let one_pass = median_us(&|| {
        let mut enc = d.create_command_encoder(&Default::default());
        let bg = bind_group();
        {
            let mut p = enc.begin_compute_pass(&Default::default());
            p.set_pipeline(&pl);
            p.set_bind_group(0, &bg, &[]);
            for _ in 0..count {
                p.dispatch_workgroups(1, 1, 1);
            }
        }
        enc.finish()
    });
    println!("dispatch of one workgroup, {count} in one compute pass: {one_pass:.1} µs each");
    // The same through a Batch (a parameter block, a bind group and an error scope per dispatch),
    // its recording timed too.
    let count_t = stylos_gpu::Tensor::zeros(ctx, &[4], stylos_gpu::DType::U32).unwrap();
    let batch = median(&|| {
        let t = Instant::now();
        let mut b = stylos_gpu::Batch::new(ctx);
        for _ in 0..count {
            b.indirect_args(&count_t, 0, 64).unwrap();
        }
        b.submit().unwrap();
        ctx.wait_idle().unwrap();
        t.elapsed().as_secs_f64() / count as f64 * 1e6
    });
    println!(
        "dispatch of one workgroup through a Batch: {batch:.1} µs each ({count} per submission)"
    );
    for fresh in [false, true] {
        let per = median_us(&|| {
            let mut enc = d.create_command_encoder(&Default::default());
            let shared = bind_group();
            for _ in 0..count {
                let bg = if fresh { bind_group() } else { shared.clone() };
                let mut p = enc.begin_compute_pass(&Default::default());
                p.set_pipeline(&pl);
                p.set_bind_group(0, &bg, &[]);
                p.dispatch_workgroups(1, 1, 1);
            }
            enc.finish()
        });
        println!(
            "dispatch of one workgroup, {} bind group: {per:.1} µs each ({count} per submission)",
            if fresh { "a new" } else { "one" },
        );
    }
}
