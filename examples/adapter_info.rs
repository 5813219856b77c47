//! Prints the adapter Stylos-rs picks, its backend, limits and optional features.
use stylos::gpu::{GpuContext, GpuOptions};

fn main() {
    let ctx = match GpuContext::new(&GpuOptions::default()) {
        Ok(ctx) => ctx,
        Err(e) => {
            eprintln!("error: {e}");
            std::process::exit(1);
        }
    };
    let c = ctx.caps;
    println!("adapter: {}", ctx.describe());
    println!(
        "driver: {} {}",
        ctx.adapter_info.driver, ctx.adapter_info.driver_info
    );
    println!(
        "limits: {} MiB per storage binding, {} invocations and {} KiB workgroup memory per workgroup",
        ctx.max_binding_bytes() >> 20,
        ctx.limits.max_compute_invocations_per_workgroup,
        ctx.limits.max_compute_workgroup_storage_size >> 10
    );
    println!(
        "features: subgroups {} (sizes {}..{}), shader-f16 {}, timestamp queries {}",
        c.subgroups, c.subgroup_min_size, c.subgroup_max_size, c.shader_f16, c.timestamps
    );
}
