// stylos-gpu: turns an item count that lives on the GPU into indirect dispatch arguments.
struct Params { index: u32, group_size: u32, max_per_dim: u32, _pad: u32 }
@group(0) @binding(0) var<uniform> p: Params;
@group(0) @binding(1) var<storage, read> count: array<u32>;
@group(0) @binding(2) var<storage, read_write> args: array<u32>;

@compute @workgroup_size(1)
fn indirect_args() {
    let groups = (count[p.index] + p.group_size - 1u) / p.group_size;
    // Fold over x and y like Grid::linear; kernels rebuild the linear index as wg.x + wg.y * nwg.x.
    let y = max(1u, (groups + p.max_per_dim - 1u) / p.max_per_dim);
    args[0] = (groups + y - 1u) / y;
    args[1] = y;
    args[2] = 1u;
    args[3] = 0u;
}
