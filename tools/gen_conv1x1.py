#!/usr/bin/env python3
"""Writes the CPU-adapter 1x1 conv kernels, whose accumulators must be indexed by constants (an array
indexed by a variable leaves registers on CPU drivers):

  shaders/nn/conv2d_1x1_subgroup.wgsl  input read in place from a storage buffer, one input channel per step
  shaders/nn/conv2d_1x1_texture.wgsl   input and weights from textures, STEP input channels per step

Both compute 32 output channels x 8 pixels per invocation and share each input channel's 32 weights
across a subgroup of 8 lanes (one vec4 or texel per lane, then subgroupBroadcast).

  python3 tools/gen_conv1x1.py          rewrite the files
  python3 tools/gen_conv1x1.py --check  fail if they differ from what this script writes
"""
import pathlib
import sys

ROOT = pathlib.Path(__file__).resolve().parent.parent
M = 32
STEP = 4

PARAMS = """struct Params {{
    cin: u32, cin_g: u32, cout: u32, cout_g: u32,
    hw: u32, hw4: u32, items: u32, ncob: u32,
    nblk: u32, n_img: u32, has_bias: u32, {last}: u32,
}}
@group(0) @binding(0) var<uniform> p: Params;
// The activation as a pipeline constant: on lavapipe a switch on a uniform value runs every case.
override ACT: u32 = 0u;
"""

COMMON = """@group(0) @binding(3) var<storage, read> bias: array<f32>;
@group(0) @binding(4) var<storage, read_write> out: array<f32>;

const WG: u32 = 64u;

fn store4(base: u32, x0: u32, v: vec4f, b: f32) {
    for (var j = 0u; j < 4u; j++) {
        if (x0 + j < p.hw) {
            out[base + x0 + j] = activate(v[j] + b, ACT);
        }
    }
}

// acc[2c + h] holds pixels 4h .. 4h + 3 of channel c.
fn store_channel(acc: ptr<function, array<vec4f, 64>>, c: u32, g: u32, cob: u32, n: u32, x0: u32) {
    if (cob * 32u + c < p.cout_g) {
        let co = g * p.cout_g + cob * 32u + c;
        let b = select(0.0, bias[co], p.has_bias != 0u);
        let base = (n * p.cout + co) * p.hw;
        store4(base, x0, (*acc)[2u * c], b);
        store4(base, x0 + 4u, (*acc)[2u * c + 1u], b);
    }
}
"""

ENTRY = """
@compute @workgroup_size(64)
fn {name}(@builtin(workgroup_id) wg: vec3u, @builtin(num_workgroups) nwg: vec3u, @builtin(local_invocation_index) li: u32, @builtin(subgroup_invocation_id) lane: u32) {{
    let wk = conv_work(wg.x + wg.y * nwg.x, li, WG, p.items, p.nblk, p.n_img);
    let g = wk.blk / p.ncob;
    let cob = wk.blk % p.ncob;
    let q0 = wk.item * 2u;
    var acc: array<vec4f, 64>;
"""

TAIL = """    if (!wk.valid) {
        return;
    }
    let x0 = q0 * 4u;
"""

INCLUDES = "\n//!include nn/common/activation.wgsl\n//!include nn/common/conv_work.wgsl\n"


def macs(weights, pixels):
    """acc updates for one step: weights[j] names the broadcast vec4 prefix of input channel j (q is
    appended), pixels[j][h] the pixel vec4 h of input channel j."""
    lines = []
    for q in range(M // 4):
        for j, w in enumerate(weights):
            lines.append(f"        let {w}{q} = subgroupBroadcast({w.rstrip('_')}, {q}u);")
    for q in range(M // 4):
        for e, comp in enumerate("xyzw"):
            for h in range(2):
                i = 8 * q + 2 * e + h
                expr = f"acc[{i}]"
                for j, w in enumerate(weights):
                    expr = f"fma(vec4f({w}{q}.{comp}), {pixels[j][h]}, {expr})"
                lines.append(f"        acc[{i}] = {expr};")
    return lines


def stores():
    return [f"    store_channel(&acc, {c}u, g, cob, wk.n, x0);" for c in range(M)]


def subgroup_kernel():
    out = [
        "// stylos-nn: 1x1 stride-1 unpadded convolution for CPU adapters, reading the input in place (generated",
        "// by tools/gen_conv1x1.py; edit that): each invocation computes 32 output channels of one group x 8",
        "// consecutive pixels, and the 32 weights of an input channel, the same for every lane of a subgroup,",
        "// are loaded once per subgroup (one vec4 per lane) and shared with subgroupBroadcast, since CPU",
        "// drivers run lane-varying storage loads one lane at a time. Needs subgroups of at least 8 lanes",
        "// that share one channel block. conv2d_1x1_texture.wgsl is the faster one where rows are whole texels.",
        PARAMS.format(last="act").rstrip("\n"),
        "// [n][cin][h * w / 4]",
        "@group(0) @binding(1) var<storage, read> x: array<vec4f>;",
        "// [groups][ncob][cin_g][32]",
        "@group(0) @binding(2) var<storage, read> wp: array<vec4f>;",
        COMMON.rstrip("\n"),
        ENTRY.format(name="conv1x1_subgroup").rstrip("\n"),
        "    // The last item of a plane may reach past its end: clamp, the extra pixels are not stored.",
        "    var xi = (wk.n * p.cin + g * p.cin_g) * p.hw4;",
        "    let o0 = min(q0, p.hw4 - 1u);",
        "    let o1 = min(q0 + 1u, p.hw4 - 1u);",
        "    var wi = wk.blk * p.cin_g * 8u;",
        "    for (var ci = 0u; ci < p.cin_g; ci++) {",
        "        let gw = wp[wi + lane % 8u];",
        "        let v0 = x[xi + o0];",
        "        let v1 = x[xi + o1];",
    ]
    out += macs(["gw_"], [["v0", "v1"]])
    out += ["        xi += p.hw4;", "        wi += 8u;", "    }"]
    out.append(TAIL.rstrip("\n"))
    out += stores()
    out.append("}")
    return "\n".join(out) + "\n" + INCLUDES


def texture_kernel():
    out = [
        "// stylos-nn: 1x1 stride-1 unpadded convolution for CPU adapters, from textures (generated by",
        "// tools/gen_conv1x1.py; edit that): the input is a feature-map texture (texel (x4, y, plane) = columns",
        "// 4·x4 .. 4·x4 + 3 of row y, rows a whole number of texels) and the weights a texture of 8 texels per",
        "// (channel block, input channel), since CPU drivers gather texels but run lane-varying storage loads",
        "// one lane at a time. Each invocation computes 32 output channels of one group x 8 consecutive pixels;",
        "// the 32 weights of an input channel, the same for every lane of a subgroup, are loaded once per",
        "// subgroup (one texel per lane) and shared with subgroupBroadcast. Needs subgroups of at least 8",
        f"// lanes that share one channel block. {STEP} input channels per step, so that each accumulator takes",
        f"// {STEP} multiply-adds between its loads and stores where the driver keeps it in memory.",
        "// conv1x1_texture writes a buffer, conv1x1_texture_map a feature-map texture of the output's shape.",
        PARAMS.format(last="w4").rstrip("\n"),
        "@group(0) @binding(1) var xt: texture_storage_3d<rgba32float, read>;",
        "// Texel (q, ci, blk): output channels 4q .. 4q + 3 of channel block blk for input channel ci.",
        "@group(0) @binding(2) var wt: texture_storage_3d<rgba32float, read>;",
        COMMON.rstrip("\n"),
        "@group(0) @binding(5) var out_map: texture_storage_3d<rgba32float, write>;",
        "",
        "// Texel t of a plane as (column texel, row).",
        "fn texel_at(t: u32) -> vec2i {",
        "    return vec2i(i32(t % p.w4), i32(t / p.w4));",
        "}",
        "",
        "// Texel q of channel c of the output map (skipped past the plane's end: hw4 odd).",
        "fn store_texel(acc: ptr<function, array<vec4f, 64>>, c: u32, h: u32, g: u32, cob: u32, n: u32, q: u32) {",
        "    if (cob * 32u + c < p.cout_g && q < p.hw4) {",
        "        let co = g * p.cout_g + cob * 32u + c;",
        "        let y = (*acc)[2u * c + h] + vec4f(select(0.0, bias[co], p.has_bias != 0u));",
        "        let at = texel_at(q);",
        "        textureStore(out_map, vec3i(at.x, at.y, i32(n * p.cout + co)), vec4f(activate(y.x, ACT), activate(y.y, ACT), activate(y.z, ACT), activate(y.w, ACT)));",
        "    }",
        "}",
        "",
        "// The 32 channels x 8 pixels of the invocation's item: acc[2c + h] = pixels 4h .. 4h + 3 of channel c.",
        "fn accumulate(wk: ConvWork, lane: u32) -> array<vec4f, 64> {",
        "    let g = wk.blk / p.ncob;",
        "    let q0 = wk.item * 2u;",
        "    var acc: array<vec4f, 64>;",
        "    // The last item of a plane may reach past its end: clamp, the extra pixels are not stored.",
        "    let t0 = texel_at(min(q0, p.hw4 - 1u));",
        "    let t1 = texel_at(min(q0 + 1u, p.hw4 - 1u));",
        "    let plane0 = i32(wk.n * p.cin + g * p.cin_g);",
        "    let blk = i32(wk.blk);",
        "    let wq = i32(lane % 8u);",
        "    var ci = 0u;",
        f"    for (; ci + {STEP - 1}u < p.cin_g; ci += {STEP}u) {{",
        "        let z = plane0 + i32(ci);",
    ]
    for j in range(STEP):
        out.append(f"        let g{j} = textureLoad(wt, vec3i(wq, i32(ci) + {j}, blk));")
    for j in range(STEP):
        for h in range(2):
            out.append(f"        let v{j}_{h} = textureLoad(xt, vec3i(t{h}.x, t{h}.y, z + {j}));")
    out += macs([f"g{j}_" for j in range(STEP)], [[f"v{j}_0", f"v{j}_1"] for j in range(STEP)])
    out += [
        "    }",
        "    for (; ci < p.cin_g; ci++) {",
        "        let z = plane0 + i32(ci);",
        "        let gt = textureLoad(wt, vec3i(wq, i32(ci), blk));",
        "        let v0 = textureLoad(xt, vec3i(t0.x, t0.y, z));",
        "        let v1 = textureLoad(xt, vec3i(t1.x, t1.y, z));",
    ]
    out += macs(["gt_"], [["v0", "v1"]])
    out += ["    }", "    return acc;", "}"]
    for name in ["conv1x1_texture", "conv1x1_texture_map"]:
        out += [
            "",
            "@compute @workgroup_size(64)",
            f"fn {name}(@builtin(workgroup_id) wg: vec3u, @builtin(num_workgroups) nwg: vec3u, @builtin(local_invocation_index) li: u32, @builtin(subgroup_invocation_id) lane: u32) {{",
            "    let wk = conv_work(wg.x + wg.y * nwg.x, li, WG, p.items, p.nblk, p.n_img);",
            "    var acc = accumulate(wk, lane);",
            "    if (!wk.valid) {",
            "        return;",
            "    }",
            "    let g = wk.blk / p.ncob;",
            "    let cob = wk.blk % p.ncob;",
        ]
        if name == "conv1x1_texture":
            out.append("    let x0 = wk.item * 8u;")
            out += stores()
        else:
            out.append("    let q0 = wk.item * 2u;")
            for c in range(M):
                for h in range(2):
                    out.append(f"    store_texel(&acc, {c}u, {h}u, g, cob, wk.n, q0 + {h}u);")
        out.append("}")
    return "\n".join(out) + "\n" + INCLUDES


def main():
    files = {
        ROOT / "shaders/nn/conv2d_1x1_subgroup.wgsl": subgroup_kernel(),
        ROOT / "shaders/nn/conv2d_1x1_texture.wgsl": texture_kernel(),
    }
    check = "--check" in sys.argv[1:]
    stale = []
    for path, text in files.items():
        if check:
            if not path.exists() or path.read_text() != text:
                stale.append(path.relative_to(ROOT))
        else:
            path.write_text(text)
    if stale:
        print("out of date (run python3 tools/gen_conv1x1.py):", ", ".join(map(str, stale)))
        sys.exit(1)


if __name__ == "__main__":
    main()
