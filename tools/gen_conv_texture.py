#!/usr/bin/env python3
"""Writes the texture variants of the subgroup conv kernels: shaders/nn/conv2d_3x3_texture.wgsl from
conv2d_3x3_subgroup.wgsl, conv2d_row9_texture.wgsl from conv2d_row9_subgroup.wgsl, and the stride-2 3x3
kernel conv2d_s2_texture.wgsl (written here whole).

The same arithmetic, two different loads. The padded input is read from a 3-D rgba32float texture
(texel (x4, y, plane) holds padded columns 4·x4 .. 4·x4 + 3, written by conv2d_pad_texture.wgsl) and the
packed weights from a uniform block of 64 KiB, and the output goes to a feature-map texture (texel (x4, y,
plane) = output columns 4·x4 .. 4·x4 + 3, see crates/stylos-nn/src/feature_map.rs). On CPU drivers every storage-buffer load runs one lane at a
time, while texel fetches and uniform loads are vector gathers: on lavapipe a vec4 storage load costs about
seven texel fetches, a scalar one about ten uniform loads. Run from the repository root after regenerating
the subgroup kernels: python3 tools/gen_conv_texture.py (--check: exit 1 if the committed files differ).
"""
import re
import sys
from pathlib import Path

from wgsl_order import group_by_accumulator, interleaved

NN = Path(__file__).resolve().parent.parent / "shaders" / "nn"

NOTE = [
    "// Texture variant (generated from the subgroup kernel by tools/gen_conv_texture.py; edit those): the",
    "// padded input comes from a 3-D rgba32float texture (texel (x4, y, plane) = padded columns 4·x4..4·x4+3,",
    "// see conv2d_pad_texture.wgsl) and the packed weights from a 64 KiB uniform block, and the output goes",
    "// to a feature-map texture (texel (x4, y, plane) = output columns 4·x4..4·x4+3), because CPU drivers",
    "// gather texels and uniforms but load storage buffers one lane at a time.",
]

WEIGHTS = "@group(0) @binding(2) var<uniform> wf: array<vec4f, 4096>;"


def common(src: str, input_decl: str) -> str:
    lines = src.split("\n")
    n = next(i for i, line in enumerate(lines) if not line.startswith("//"))
    out = "\n".join(lines[:n] + NOTE + lines[n:])
    assert input_decl in out, input_decl
    out = out.replace(input_decl, "@group(0) @binding(1) var xt: texture_storage_3d<rgba32float, read>;")
    decl = "@group(0) @binding(2) var<storage, read> wf: array<f32>;"
    assert decl in out
    out = out.replace(decl, WEIGHTS)
    out, count = re.subn(r"wf\[wl \+ (\d+)u\]", lambda m: f"wf[(wl + {m.group(1)}u) >> 2u][(wl + {m.group(1)}u) & 3u]", out)
    assert count > 0
    assert "wf[wl" not in out
    return out


OUTPUT_DECL = "@group(0) @binding(4) var<storage, read_write> out: array<f32>;"

STORE4 = """fn store4(base: u32, x0: u32, v: vec4f, b: f32) {
    for (var j = 0u; j < 4u; j++) {
        if (x0 + j < p.wo) {
            out[base + x0 + j] = activate(v[j] + b, ACT);
        }
    }
}"""

TEXTURE_STORE4 = """// Columns x0 .. x0 + 3 of output row `at.x` of plane `at.y` (one texel; columns past wo hold whatever
// the kernel computed there).
fn store4(at: vec2i, x0: u32, v: vec4f, b: f32) {
    if (x0 < p.wo) {
        let y = v + vec4f(b);
        textureStore(out, vec3i(i32(x0 / 4u), at.x, at.y), vec4f(activate(y.x, ACT), activate(y.y, ACT), activate(y.z, ACT), activate(y.w, ACT)));
    }
}"""


def texture_output(out: str) -> str:
    """The stores of a kernel go to a feature-map texture instead of a buffer."""
    for old, new in [(OUTPUT_DECL, "@group(0) @binding(4) var out: texture_storage_3d<rgba32float, write>;"), (STORE4, TEXTURE_STORE4)]:
        assert old in out, old
        out = out.replace(old, new)
    out = out.replace("    let hw = p.ho * p.wo;\n", "")
    out, rows = re.subn(r"let base = \(\(p\.n0 \+ n\) \* p\.cout \+ co\) \* hw \+ oy \* p\.wo;",
                        "let base = vec2i(i32(oy), i32((p.n0 + n) * p.cout + co));", out)
    out, planes = re.subn(r"let base = \(\(p\.n0 \+ n\) \* p\.cout \+ co\) \* hw;",
                          "let plane = i32((p.n0 + n) * p.cout + co);", out)
    out, tiles = re.subn(r"let rb = base \+ \(oy0 \+ (\d+)u\) \* p\.wo;", r"let rb = vec2i(i32(oy0 + \1u), plane);", out)
    assert rows + planes > 0 and tiles == 2 * planes, (rows, planes, tiles)
    assert "hw" not in out.split("fn store4")[1], "leftover buffer indexing"
    return out


def broadcast(k: int, prefix: str = "g") -> str:
    """Weight k (0-based within a block of loads) shared from the lane that loaded its vec4."""
    v = k // 4
    return f"subgroupBroadcast({prefix}{v // 8}.{'xyzw'[k % 4]}, {v % 8}u)"


def vec4_weight_loads(out: str) -> str:
    """Scalar weight loads `s{j} = wf[(wl + 8j) >> 2][(wl + 8j) & 3]` (lane l takes weight 8j + l)
    become vec4 loads (lane l takes vec4 8i + l): a quarter of the uniform gathers, and no lane-dependent
    component index. Each broadcast then names the lane and component that hold its weight."""
    def block(m: re.Match) -> str:
        ind = m.group(1)
        count = len(re.findall(r"let s\d+ = ", m.group(0)))
        return "".join(f"{ind}let g{i} = wf[wi + {8 * i}u + lane % 8u];\n" for i in range((count + 3) // 4))

    out, n = re.subn(r"( +)let wl = wi \* 4u \+ lane % 8u;\n(?:\1let s\d+ = wf\[\(wl \+ \d+u\) >> 2u\]\[\(wl \+ \d+u\) & 3u\];\n)+", block, out)
    assert n > 0
    out = re.sub(r"subgroupBroadcast\(s(\d+), (\d+)u\)", lambda m: broadcast(8 * int(m.group(1)) + int(m.group(2))), out)
    assert "wl" not in out
    return out


def unrolled(out: str, var: str, factor: int) -> str:
    """Every `for (var <var> = 0u; <var> < Nu; <var>++) { body }` with `factor` copies of the body per
    iteration, each in its own block with `<var>` bound to its value (the whole loop when factor = N).
    lavapipe loads, blends under the loop's mask and stores every value a loop carries once per
    iteration, which for 128 accumulators and a short body costs as much as a fifth of the body."""
    head = re.compile(rf"( *)for \(var {var} = 0u; {var} < (\d+)u; {var}\+\+\) \{{\n")
    pos = 0
    while (m := head.search(out, pos)) is not None:
        ind, count = m.group(1), int(m.group(2))
        assert count % factor == 0, (count, factor)
        depth, i = 1, m.end()
        while depth:
            depth += {"{": 1, "}": -1}.get(out[i], 0)
            i += 1
        body = out[m.end():i - 1].rstrip(" ")
        body = "".join(f"    {line}\n" if line else "\n" for line in body.rstrip("\n").split("\n"))
        outer = f"{var}{factor}"
        copies = []
        for k in range(factor):
            value = f"{k}u" if factor == count else (outer if k == 0 else f"{outer} + {k}u")
            copies.append(f"{ind}    {{\n{ind}        let {var} = {value};\n{body}{ind}    }}\n")
        if factor == count:
            new = "".join(c[4:].replace("\n    ", "\n") for c in copies)
        else:
            new = f"{ind}for (var {outer} = 0u; {outer} < {count}u; {outer} += {factor}u) {{\n" + "".join(copies) + f"{ind}}}"
        # The loop's closing brace and the newline after it.
        end = i + 1 if out[i:i + 1] == "\n" else i
        out = out[:m.start()] + new.rstrip("\n") + "\n" + out[end:]
        pos = m.start() + len(new)
    return out


def tiled3x3() -> str:
    out = common((NN / "conv2d_3x3_subgroup.wgsl").read_text(), "@group(0) @binding(1) var<storage, read> xp: array<vec4f>;")
    out = out.replace("fn conv3x3_subgroup(", "fn conv3x3_texture(")
    # Weights bound a window of channel blocks at a time (blocks cob0 ..): the block indexes the
    # window's weights and, offset by cob0, the output channels.
    for old, new in [
        ("    act: u32, _p0: u32, _p1: u32, _p2: u32,", "    act: u32, cob0: u32, _p1: u32, _p2: u32,"),
        ("    let cob = wk.blk;\n", "    let cob = wk.blk + p.cob0;\n"),
        ("    var wi = cob * p.cin * 9u * 2u;", "    var wi = wk.blk * p.cin * 9u * 2u;"),
        ("    let plane = p.hp * p.wp4;\n", ""),
        ("    var xi = (n * p.cin * p.hp + oy0) * p.wp4 + xq;\n", "    var layer = i32(n * p.cin);\n    let ty = i32(oy0);\n    let tx = i32(xq);\n"),
        ("        xi += plane;\n", "        layer += 1;\n"),
    ]:
        assert old in out, old
        out = out.replace(old, new)

    out, count = re.subn(r"xp\[xi \+ (?:(\d+)u \* p\.wp4 \+ )?(\d+)u\]", texel, out)
    assert count == 12, count
    assert "xp[" not in out and "xi" not in out
    return texture_output(vec4_weight_loads(out))


def texel(m: re.Match) -> str:
    r = int(m.group(1) or 0)
    c = int(m.group(2))
    return f"textureLoad(xt, vec3i(tx + {c}, ty + {r}, layer))"


def row9() -> str:
    out = common((NN / "conv2d_row9_subgroup.wgsl").read_text(), "@group(0) @binding(1) var<storage, read> xp: array<f32>;")
    out = out.replace("_subgroup(", "_texture(")
    old_plane = "        let plane = (n * p.cin + g * p.cin_g + ci) * p.hp;\n"
    count = out.count(old_plane)
    assert count == 2, count
    out = out.replace(old_plane, "        let layer = i32(n * p.cin + g * p.cin_g + ci);\n")
    old_xi = "            let xi = (plane + oy + ky) * p.wp + x0;\n"
    assert out.count(old_xi) == 2

    # The scalar window loads r0 .. r{win-1} become texel fetches of four values each (x0 is a multiple
    # of 4 in both entry points).
    def window(block: str) -> str:
        idx = [int(k) for k in re.findall(r"let r(\d+) = xp\[xi \+ \d+u\];", block)]
        assert idx == list(range(len(idx))) and len(idx) % 4 == 0, idx
        texels = [
            f"            let t{j} = textureLoad(xt, vec3i(i32(x0 / 4u) + {j}, i32(oy + ky), layer));"
            for j in range(len(idx) // 4)
        ]
        values = [f"            let r{k} = t{k // 4}.{'xyzw'[k % 4]};" for k in idx]
        first = re.search(r"            let r0 = xp\[xi \+ 0u\];\n", block)
        last = re.search(rf"            let r{idx[-1]} = xp\[xi \+ {idx[-1]}u\];\n", block)
        assert first and last
        return block[: first.start()] + "\n".join(texels + values) + "\n" + block[last.end():]

    parts = out.split(old_xi)
    out = parts[0] + "".join(window(part) for part in parts[1:])
    assert "xp[" not in out and "xi" not in out, "leftover storage loads"
    out = re.sub(r"(\n            let w0_0 = .*?)(\n            wi \+= )", lambda m: group_by_accumulator(m.group(1)) + m.group(2), out, flags=re.S)
    return texture_output(vec4_weight_loads(out))


STRIDE2_HEADER = """// stylos-nn: 3x3 convolution, stride 2, groups 1, on a padded input in a 3-D rgba32float texture (texel
// (x4, y, plane) = padded columns 4·x4..4·x4+3, see conv2d_pad_texture.wgsl), weights in a 64 KiB uniform
// block. Each invocation computes 16 output channels x 8 pixels of one row: per (input channel, kernel row)
// it fetches the 20 input columns 2·x0 .. 2·x0 + 19 as five texels, and the 48 weights of that kernel row
// are loaded once per subgroup, one distinct value per lane, and shared with subgroupBroadcast. For CPU
// adapters with subgroups of at least 8 lanes that share one channel block (conv_work gives each block
// whole subgroups). Generated by tools/gen_conv_texture.py; edit that instead.
struct Params {
    cin: u32, cin_g: u32, cout: u32, cout_g: u32,
    ho: u32, wo: u32, hp: u32, wp: u32,
    kh: u32, kw: u32, sy: u32, sx: u32,
    ncob: u32, nblk: u32, xb: u32, n_img: u32,
    n0: u32, has_bias: u32, act: u32, cob0: u32,
}
@group(0) @binding(0) var<uniform> p: Params;
// The activation as a pipeline constant: on lavapipe a switch on a uniform value runs every case.
override ACT: u32 = 0u;
@group(0) @binding(1) var xt: texture_storage_3d<rgba32float, read>;
// [blocks][cin][9][16] for the window of channel blocks cob0 .. cob0 + nblk
@group(0) @binding(2) var<uniform> wf: array<vec4f, 4096>;
@group(0) @binding(3) var<storage, read> bias: array<f32>;
@group(0) @binding(4) var<storage, read_write> out: array<f32>;

const WG: u32 = 64u;

fn store4(base: u32, x0: u32, v: vec4f, b: f32) {
    for (var j = 0u; j < 4u; j++) {
        if (x0 + j < p.wo) {
            out[base + x0 + j] = activate(v[j] + b, ACT);
        }
    }
}
"""


def stride2() -> str:
    m = 16
    lines = [
        "@compute @workgroup_size(64)",
        "fn conv_s2_texture(@builtin(workgroup_id) wg: vec3u, @builtin(num_workgroups) nwg: vec3u, "
        "@builtin(local_invocation_index) li: u32, @builtin(subgroup_invocation_id) lane: u32) {",
        "    let wk = conv_work(wg.x + wg.y * nwg.x, li, WG, p.ho * p.xb, p.nblk, p.n_img);",
        "    let n = wk.n;",
        "    let cob = wk.blk + p.cob0;",
        "    let oy = wk.item / p.xb;",
        "    let x0 = (wk.item % p.xb) * 8u;",
        "    let tx = i32(x0 / 2u);",
    ]
    for c in range(m):
        for j in range(2):
            lines.append(f"    var a{c}_{j} = vec4f(0.0);")
    lines += [
        f"    var wi = wk.blk * p.cin * 9u * {m // 4}u;",
        "    for (var ci = 0u; ci < p.cin; ci++) {",
        "        let layer = i32(n * p.cin + ci);",
        "        for (var ky = 0u; ky < 3u; ky++) {",
        "            let ty = i32(oy * 2u + ky);",
    ]
    for t in range(5):
        lines.append(f"            let t{t} = textureLoad(xt, vec3i(tx + {t}, ty, layer));")
    for k in range(20):
        lines.append(f"            let r{k} = t{k // 4}.{'xyzw'[k % 4]};")
    for i in range((3 * m // 4 + 7) // 8):
        lines.append(f"            let g{i} = wf[wi + {8 * i}u + lane % 8u];")
    # Multiply-adds grouped by accumulator pairs (see wgsl_order.interleaved).
    for kx in range(3):
        lines.append(f"            let v{kx}_0 = vec4f(r{kx}, r{2 + kx}, r{4 + kx}, r{6 + kx});")
        lines.append(f"            let v{kx}_1 = vec4f(r{8 + kx}, r{10 + kx}, r{12 + kx}, r{14 + kx});")
        for c in range(m):
            k = kx * m + c
            lines.append(f"            let w{kx}_{c} = vec4f({broadcast(k)});")
    fmas = {f"a{c}_{j}": [f"            a{c}_{j} = fma(w{kx}_{c}, v{kx}_{j}, a{c}_{j});" for kx in range(3)]
            for j in range(2) for c in range(m)}
    lines += interleaved(fmas)
    lines += [
        f"            wi += {3 * m // 4}u;",
        "        }",
        "    }",
        "    if (!wk.valid) {",
        "        return;",
        "    }",
        "    let hw = p.ho * p.wo;",
    ]
    for c in range(m):
        lines += [
            f"    if (cob * {m}u + {c}u < p.cout) {{",
            f"        let co = cob * {m}u + {c}u;",
            "        let b = select(0.0, bias[co], p.has_bias != 0u);",
            "        let base = ((p.n0 + n) * p.cout + co) * hw + oy * p.wo;",
            f"        store4(base, x0, a{c}_0, b);",
            f"        store4(base, x0 + 4u, a{c}_1, b);",
            "    }",
        ]
    lines.append("}")
    return texture_output(STRIDE2_HEADER + "\n" + "\n".join(lines) + "\n\n//!include nn/common/activation.wgsl\n//!include nn/common/conv_work.wgsl\n")


FUSED_NOTE = [
    "// Fused variant (generated by tools/gen_conv_texture.py from the texture variant; edit those): the input",
    "// window comes straight from the feature-map texture the previous conv wrote, with the pending",
    "// normalisation, activation, padding and upsampling applied by nn/common/conv_window.part.wgsl, so no",
    "// padding pass runs.",
]


def fused(out: str, entry: str | None) -> str:
    """The texture variant `out` reading its window through conv_window.part.wgsl (its entry point
    `entry`_texture renamed, where given)."""
    lines = out.split("\n")
    n = next(i for i, line in enumerate(lines) if not line.startswith("//"))
    out = "\n".join(lines[:n] + FUSED_NOTE + lines[n:])
    if entry is not None:
        assert f"fn {entry}_texture(" in out
        out = out.replace(f"fn {entry}_texture(", f"fn {entry}_fused(")
    return out + "//!include nn/common/conv_window.part.wgsl\n"


def fused3x3_entry(m: int, unroll: int = 1, name: str | None = None) -> str:
    """A fused 3x3 entry point (`name`, by default conv3x3_m<m>_fused) for M = `m` output channels (a
    multiple of 4) x 2 rows x 8 pixels per invocation, the texture variant's arithmetic with its window
    from window12: the window is fetched and transformed once per input channel for all M channels,
    so more channels per invocation spend a smaller share of the time on it. Packed weights
    [cout/M][cin][9][M]: each tap's M weights are M/4 vec4s, vec4 k of an input channel loaded by lane
    k % 8 of load k / 8. With `unroll` = 2 each loop iteration takes two input channels (cin must be
    even): lavapipe stores every accumulator under the loop's mask once per iteration (a load, a blend
    and a store), so two channels per iteration halve that."""
    mv = m // 4
    per_cin = 9 * mv
    name = name or f"conv3x3_m{m}_fused"
    lines = [
        "@compute @workgroup_size(64)",
        f"fn {name}(@builtin(workgroup_id) wg: vec3u, @builtin(num_workgroups) nwg: vec3u, "
        "@builtin(local_invocation_index) li: u32, @builtin(subgroup_invocation_id) lane: u32) {",
        "    let wk = conv_work(wg.x + wg.y * nwg.x, li, WG, p.rows_b * p.xb, p.ncob, p.n_img);",
        "    let n = wk.n;",
        "    let cob = wk.blk + p.cob0;",
        "    let it = wk.item;",
        "    let oy0 = (it / p.xb) * R;",
        "    let xq = (it % p.xb) * 2u;",
    ]
    for c in range(m):
        for r in range(2):
            for j in range(2):
                lines.append(f"    var a{c}_{r}_{j} = vec4f(0.0);")
    lines += [
        "    var layer = i32(n * p.cin);",
        "    let ty = i32(oy0);",
        "    let tx = i32(xq);",
        f"    var wi = wk.blk * p.cin * {per_cin}u;",
        "    for (var ci = 0u; ci < p.cin; ci++) {" if unroll == 1 else f"    for (var ci = 0u; ci < p.cin; ci += {unroll}u) {{",
    ]
    fmas: dict = {}
    for u in range(unroll):
        sfx = "" if unroll == 1 else f"_c{u}"
        plane = "layer" if u == 0 else f"layer + {u}"
        for r in range(4):
            lines.append(f"        let q{r}{sfx} = window12(tx, ty + {r}, {plane});")
            lines += [f"        let r{r}_{c}{sfx} = q{r}{sfx}.{'abc'[c]};" for c in range(3)]
        full, rest = divmod(per_cin, 8)
        base = "wi" if u == 0 else f"wi + {u * per_cin}u"
        for i in range(full):
            lines.append(f"        let g{i}{sfx} = wf[{base} + {8 * i}u + lane % 8u];")
        if rest:
            lines.append(f"        let g{full}{sfx} = wf[{base} + {8 * full}u + lane % {rest}u];")
        for t in range(9):
            ky, kx = divmod(t, 3)
            for h in range(mv):
                k = t * mv + h
                parts = ", ".join(f"subgroupBroadcast(g{k // 8}{sfx}.{comp}, {k % 8}u)" for comp in "xyzw")
                lines.append(f"        let w{h}_t{t}{sfx} = vec4f({parts});")
            for r in range(2):
                for j in range(2):
                    a0, a1 = f"r{r + ky}_{j}{sfx}", f"r{r + ky}_{j + 1}{sfx}"
                    expr = {0: a0, 1: f"vec4f({a0}.yzw, {a1}.x)", 2: f"vec4f({a0}.zw, {a1}.xy)"}[kx]
                    lines.append(f"        let v{r}_{j}_t{t}{sfx} = {expr};")
        for r in range(2):
            for j in range(2):
                for c in range(m):
                    h, comp = divmod(c, 4)
                    acc = f"a{c}_{r}_{j}"
                    fmas.setdefault(acc, []).extend(
                        f"        {acc} = fma(vec4f(w{h}_t{t}{sfx}.{'xyzw'[comp]}), v{r}_{j}_t{t}{sfx}, {acc});"
                        for t in range(9))
    lines += interleaved(fmas)
    lines += [
        f"        layer += {unroll};",
        f"        wi += {unroll * per_cin}u;",
        "    }",
        "    if (!wk.valid) {",
        "        return;",
        "    }",
        "    let x0 = xq * 4u;",
    ]
    for c in range(m):
        lines += [
            f"    if (cob * {m}u + {c}u < p.cout) {{",
            f"        let co = cob * {m}u + {c}u;",
            "        let b = select(0.0, bias[co], p.has_bias != 0u);",
            "        let plane = i32((p.n0 + n) * p.cout + co);",
        ]
        for r in range(2):
            lines += [
                f"        if (oy0 + {r}u < p.ho) {{",
                f"            let rb = vec2i(i32(oy0 + {r}u), plane);",
                f"            store4(rb, x0 + 0u, a{c}_{r}_0, b);",
                f"            store4(rb, x0 + 4u, a{c}_{r}_1, b);",
                "        }",
            ]
        lines.append("    }")
    lines.append("}")
    return "\n".join(lines) + "\n"


# Taps of the upsampling entries: output row parity py, then dy, px, dx (see up2_entry).
def up2_tap(py: int, dy: int, px: int, dx: int) -> int:
    return ((py * 2 + dy) * 2 + px) * 2 + dx


def up2_entry(m: int, unroll: int, texels: int = 2) -> str:
    """A fused 3x3 entry for an input upsampled x2 (nearest), conv3x3_up2_m<m>_fused: on such an input
    the output pixel of parity (py, px) at low-resolution pixel (i, c) sees only a 2x2 window of the
    low-resolution map, rows i + py - 1 + dy and columns c + px - 1 + dx, with the 3x3 taps that land on
    the same low-resolution pixel summed into one (nn/conv2d_pack.wgsl, up2_taps): 16 multiply-adds per
    four outputs instead of 36. Reflect padding of the upsampled map is clamping of the low-resolution
    one, zero padding stays zero (window_up2). Each invocation computes M = `m` output channels x the two
    output rows of one low-resolution row x `texels` output texels (2: one low-resolution texel, 4: two),
    the work split and stores of fused3x3_entry; `unroll` input channels per loop iteration (cin a
    multiple of it). Each weight feeds 2·`texels` multiply-adds, so four texels spend half the share of
    the time on the weights' broadcasts. Packed weights [cout/M][cin][16][M], tap up2_tap(py, dy, px,
    dx)."""
    mv = m // 4
    per_cin = 16 * mv
    name = f"conv3x3_up2_m{m}_fused" if texels == 2 else f"conv3x3_up2_m{m}x{texels}_fused"
    window = "window_up2" if texels == 2 else "window_up2_wide"
    lines = [
        "@compute @workgroup_size(64)",
        f"fn {name}(@builtin(workgroup_id) wg: vec3u, @builtin(num_workgroups) nwg: vec3u, "
        "@builtin(local_invocation_index) li: u32, @builtin(subgroup_invocation_id) lane: u32) {",
        "    let wk = conv_work(wg.x + wg.y * nwg.x, li, WG, p.rows_b * p.xb, p.ncob, p.n_img);",
        "    let n = wk.n;",
        "    let cob = wk.blk + p.cob0;",
        "    let it = wk.item;",
        "    let oy0 = (it / p.xb) * R;",
        f"    let xq = (it % p.xb) * {texels}u;",
    ]
    for c in range(m):
        for r in range(2):
            for j in range(texels):
                lines.append(f"    var a{c}_{r}_{j} = vec4f(0.0);")
    lines += [
        "    var layer = i32(n * p.cin);",
        "    // The low-resolution row and first texel of this invocation's outputs.",
        "    let ly = i32(oy0 / 2u);",
        "    let lt = i32(xq / 2u);",
        f"    var wi = wk.blk * p.cin * {per_cin}u;",
        "    for (var ci = 0u; ci < p.cin; ci++) {" if unroll == 1 else f"    for (var ci = 0u; ci < p.cin; ci += {unroll}u) {{",
    ]
    fmas: dict = {}
    for u in range(unroll):
        sfx = "" if unroll == 1 else f"_c{u}"
        plane = "layer" if u == 0 else f"layer + {u}"
        for r in range(3):
            lines.append(f"        let q{r}{sfx} = {window}(lt, ly + {r - 1}, {plane});")
        full, rest = divmod(per_cin, 8)
        base = "wi" if u == 0 else f"wi + {u * per_cin}u"
        for i in range(full):
            lines.append(f"        let g{i}{sfx} = wf[{base} + {8 * i}u + lane % 8u];")
        if rest:
            lines.append(f"        let g{full}{sfx} = wf[{base} + {8 * full}u + lane % {rest}u];")
        for t in range(16):
            for h in range(mv):
                k = t * mv + h
                parts = ", ".join(f"subgroupBroadcast(g{k // 8}{sfx}.{comp}, {k % 8}u)" for comp in "xyzw")
                lines.append(f"        let w{h}_t{t}{sfx} = vec4f({parts});")
        for py in range(2):
            for dy in range(2):
                for dx in range(2):
                    for c in range(m):
                        h, comp = divmod(c, 4)
                        a, b = (f"w{h}_t{up2_tap(py, dy, px, dx)}{sfx}.{'xyzw'[comp]}" for px in range(2))
                        lines.append(f"        let e{c}_{py}_{dy}_{dx}{sfx} = vec4f({a}, {b}, {a}, {b});")
        for py in range(2):
            for j in range(texels):
                for c in range(m):
                    acc = f"a{c}_{py}_{j}"
                    fmas.setdefault(acc, []).extend(
                        f"        {acc} = fma(e{c}_{py}_{dy}_{dx}{sfx}, q{py + dy}{sfx}.{'abcdefgh'[2 * j + dx]}, {acc});"
                        for dy in range(2) for dx in range(2))
    lines += interleaved(fmas)
    lines += [
        f"        layer += {unroll};",
        f"        wi += {unroll * per_cin}u;",
        "    }",
        "    if (!wk.valid) {",
        "        return;",
        "    }",
        "    let x0 = xq * 4u;",
    ]
    for c in range(m):
        lines += [
            f"    if (cob * {m}u + {c}u < p.cout) {{",
            f"        let co = cob * {m}u + {c}u;",
            "        let b = select(0.0, bias[co], p.has_bias != 0u);",
            "        let plane = i32((p.n0 + n) * p.cout + co);",
        ]
        for r in range(2):
            lines += [
                f"        if (oy0 + {r}u < p.ho) {{",
                f"            let rb = vec2i(i32(oy0 + {r}u), plane);",
                *(f"            store4(rb, x0 + {4 * j}u, a{c}_{r}_{j}, b);" for j in range(texels)),
                "        }",
            ]
        lines.append("    }")
    lines.append("}")
    return "\n".join(lines) + "\n"


def tiled3x3_fused() -> str:
    """The texture variant's parameters, bindings and stores with two fused entries written by
    fused3x3_entry: 8 channels per invocation, and the wide one (16, two input channels per loop
    iteration)."""
    out = tiled3x3()
    start = out.index("@compute @workgroup_size(64)\nfn conv3x3_texture(")
    end = out.index("\n}\n", start) + 3
    const_m = "const M: u32 = 8u;\n"
    assert out.count(const_m) == 1
    head = out[:start].replace(const_m, "")
    entries = (
        fused3x3_entry(8, name="conv3x3_fused")
        + "\n// Wide variant: 16 output channels per invocation (layers of 16 or more channels).\n"
        + fused3x3_entry(16, unroll=2)
        + "\n// Upsampling variants: the input upsampled x2, its taps folded (see up2_entry).\n"
        + up2_entry(8, unroll=2, texels=4)
        + "\n"
        + up2_entry(8, unroll=2)
    )
    return fused(head + entries + out[end:], None)


def stride2_fused() -> str:
    out = stride2()
    old = "".join(f"            let t{t} = textureLoad(xt, vec3i(tx + {t}, ty, layer));\n" for t in range(5))
    new = "            let q = window20(tx, ty, layer);\n" + "".join(f"            let t{t} = q.{'abcde'[t]};\n" for t in range(5))
    assert old in out
    out = out.replace(old, new)
    assert "textureLoad" not in out
    return fused(out, "conv_s2")


def stride2_rows2_entry() -> str:
    """conv_s2_r2_fused: the fused stride-2 kernel for two output rows per invocation (16 channels x 2
    rows x 8 pixels). The two rows' windows share their middle input row (five rows per input channel
    instead of six), and each weight feeds 16 multiply-adds instead of 8, for twice the accumulators."""
    m = 16
    lines = [
        "@compute @workgroup_size(64)",
        "fn conv_s2_r2_fused(@builtin(workgroup_id) wg: vec3u, @builtin(num_workgroups) nwg: vec3u, "
        "@builtin(local_invocation_index) li: u32, @builtin(subgroup_invocation_id) lane: u32) {",
        "    let wk = conv_work(wg.x + wg.y * nwg.x, li, WG, ((p.ho + 1u) / 2u) * p.xb, p.nblk, p.n_img);",
        "    let n = wk.n;",
        "    let cob = wk.blk + p.cob0;",
        "    let oy0 = (wk.item / p.xb) * 2u;",
        "    let x0 = (wk.item % p.xb) * 8u;",
        "    let tx = i32(x0 / 2u);",
    ]
    for c in range(m):
        for r in range(2):
            for j in range(2):
                lines.append(f"    var a{c}_{r}_{j} = vec4f(0.0);")
    lines += [
        f"    var wi = wk.blk * p.cin * 9u * {m // 4}u;",
        "    for (var ci = 0u; ci < p.cin; ci++) {",
        "        let layer = i32(n * p.cin + ci);",
    ]
    for q in range(5):
        lines.append(f"        let q{q} = window20(tx, i32(oy0 * 2u) + {q}, layer);")
        for k in range(20):
            lines.append(f"        let r{q}_{k} = q{q}.{'abcde'[k // 4]}.{'xyzw'[k % 4]};")
    fmas: dict = {}
    per_ky = 3 * m // 4
    for ky in range(3):
        for i in range((per_ky + 7) // 8):
            lines.append(f"        let g{ky}_{i} = wf[wi + {ky * per_ky + 8 * i}u + lane % 8u];")
        for kx in range(3):
            for c in range(m):
                k = kx * m + c
                lines.append(f"        let w{ky}_{kx}_{c} = vec4f({broadcast(k, f'g{ky}_')});")
    for q in range(5):
        for kx in range(3):
            for j in range(2):
                o = 8 * j + kx
                lines.append(f"        let v{q}_{kx}_{j} = vec4f(r{q}_{o}, r{q}_{o + 2}, r{q}_{o + 4}, r{q}_{o + 6});")
    for r in range(2):
        for j in range(2):
            for c in range(m):
                acc = f"a{c}_{r}_{j}"
                fmas[acc] = [f"        {acc} = fma(w{ky}_{kx}_{c}, v{2 * r + ky}_{kx}_{j}, {acc});"
                             for ky in range(3) for kx in range(3)]
    lines += interleaved(fmas)
    lines += [
        f"        wi += {3 * per_ky}u;",
        "    }",
        "    if (!wk.valid) {",
        "        return;",
        "    }",
    ]
    for c in range(m):
        lines += [
            f"    if (cob * {m}u + {c}u < p.cout) {{",
            f"        let co = cob * {m}u + {c}u;",
            "        let b = select(0.0, bias[co], p.has_bias != 0u);",
        ]
        for r in range(2):
            lines += [
                f"        if (oy0 + {r}u < p.ho) {{",
                f"            let base = vec2i(i32(oy0 + {r}u), i32((p.n0 + n) * p.cout + co));",
                f"            store4(base, x0, a{c}_{r}_0, b);",
                f"            store4(base, x0 + 4u, a{c}_{r}_1, b);",
                "        }",
            ]
        lines.append("    }")
    lines.append("}")
    return "\n".join(lines) + "\n"


def row9_fused() -> str:
    out = row9()

    def window(m: re.Match) -> str:
        block = m.group(0)
        count = len(re.findall(r"let t\d+ = textureLoad", block))
        ind = "            "
        lines = [f"{ind}let row = src_row(i32(oy + ky));", f"{ind}let f = tf[layer];", f"{ind}let tx0 = i32(x0 / 4u) - 1;"]
        lines += [f"{ind}let u{j} = src_texel(tx0 + {j}, row, layer, f);" for j in range(count)]
        lines.append(f"{ind}let t0 = left4(u0, u1, u2, 4 * tx0);")
        for j in range(1, count):
            p2 = f"u{j - 2}" if j >= 2 else "vec4f(0.0)"
            lines.append(f"{ind}let t{j} = edge4(u{j}, u{j - 1}, {p2}, 4 * (tx0 + {j}));")
        return "\n".join(lines) + "\n"

    out, count = re.subn(r"(            let t\d+ = textureLoad\(xt, vec3i\(i32\(x0 / 4u\) \+ \d+, i32\(oy \+ ky\), layer\)\);\n)+", window, out)
    assert count == 2, count
    assert "textureLoad" not in out
    out = fused(out, "conv_row9_m8")
    out = out.replace("fn conv_row9_m4_texture(", "fn conv_row9_m4_fused(")
    return with_three_channel_entry(out)


def with_three_channel_entry(out: str) -> str:
    """Adds conv_row9_m3_fused: the 4-channel 9x9 entry without its fourth channel, for 3-channel
    layers (the transformer's output conv), which otherwise spend a quarter of their multiply-adds on
    a channel that is never stored. It reads the same 4-channel weight packing."""
    start = out.index("@compute @workgroup_size(64)\nfn conv_row9_m4_fused(")
    end = out.index("\n}\n", start) + 3
    entry = out[start:end].replace("fn conv_row9_m4_fused(", "fn conv_row9_m3_fused(")
    store = re.search(r"\n    if \(cob \* 4u \+ 3u < p\.cout_g\) \{\n.*?\n    \}", entry, re.S)
    assert store and "a3_" in store.group(0)
    entry = entry[: store.start()] + entry[store.end():]
    lines = [line for line in entry.split("\n") if "a3_" not in line]
    entry = "\n".join(lines)
    note = "\n// Three-channel variant: the 4-channel entry without its fourth channel (same weight packing).\n"
    return out[:end] + note + entry + out[end:]


def with_rows2_entry(out: str) -> str:
    """The fused stride-2 file with conv_s2_r2_fused appended before its includes."""
    at = out.index("//!include")
    note = "// Two-row variant (see stride2_rows2_entry): five input rows per input channel feed two output rows.\n"
    return out[:at] + note + stride2_rows2_entry() + "\n" + out[at:]


def main() -> None:
    targets = {
        "conv2d_3x3_texture.wgsl": tiled3x3(),
        # The stride-2 kernels' three kernel rows unrolled (see unrolled). The same by three for the
        # 9x9 kernels made them 20-30% slower: more window values live at once, and more spills.
        "conv2d_row9_texture.wgsl": row9(),
        "conv2d_s2_texture.wgsl": unrolled(stride2(), "ky", 3),
        "conv2d_3x3_fused.wgsl": tiled3x3_fused(),
        "conv2d_row9_fused.wgsl": row9_fused(),
        "conv2d_s2_fused.wgsl": with_rows2_entry(unrolled(stride2_fused(), "ky", 3)),
    }
    stale = False
    for name, text in targets.items():
        path = NN / name
        if "--check" in sys.argv[1:]:
            if not path.exists() or path.read_text() != text:
                print(f"{path} is stale: run python3 tools/gen_conv_texture.py")
                stale = True
        else:
            path.write_text(text)
    if stale:
        sys.exit(1)


if __name__ == "__main__":
    main()
