#!/usr/bin/env python3
"""Writes shaders/nn/conv2d_3x3_subgroup.wgsl from shaders/nn/conv2d_3x3.wgsl: the same tiled 3x3
convolution, but each input channel's 72 weights (9 taps x 8 output channels) are loaded once per subgroup,
one distinct value per lane (lane l takes weights l, l + 8, ...), and handed out with subgroupBroadcast.
On CPU drivers every lane otherwise loads every weight one lane at a time. Needs subgroups of at least 8
lanes whose lanes share one channel block. Run from the repository root after editing conv2d_3x3.wgsl:
python3 tools/gen_conv3x3_subgroup.py (--check: exit 1 if the committed file differs from what this writes).
"""
import re
import sys
from pathlib import Path

from wgsl_order import accumulator_major


def main() -> None:
    nn = Path(__file__).resolve().parent.parent / "shaders" / "nn"
    src = (nn / "conv2d_3x3.wgsl").read_text()
    lines = src.split("\n")
    n = next(i for i, line in enumerate(lines) if not line.startswith("//"))
    note = [
        "// Subgroup variant (generated from conv2d_3x3.wgsl by tools/gen_conv3x3_subgroup.py; edit those):",
        "// each input channel's 72 weights are loaded once per subgroup, one per lane, and shared with",
        "// subgroupBroadcast. Needs subgroups of at least 8 lanes that share one channel block.",
    ]
    out = "\n".join(lines[:n] + note + lines[n:])
    decl = "@group(0) @binding(2) var<storage, read> wp: array<vec4f>;"
    assert decl in out
    out = out.replace(decl, "@group(0) @binding(2) var<storage, read> wf: array<f32>;")
    sig = "fn conv3x3(@builtin(workgroup_id) wg: vec3u, @builtin(num_workgroups) nwg: vec3u, @builtin(local_invocation_index) li: u32) {"
    assert sig in out
    out = out.replace(sig, sig.replace("fn conv3x3(", "fn conv3x3_subgroup(").replace(
        "li: u32) {", "li: u32, @builtin(subgroup_invocation_id) lane: u32) {"))
    last_load = re.search(r"\n( +)let r3_2 = [^\n]*\n", out)
    assert last_load
    indent = last_load.group(1)
    loads = [f"{indent}let wl = wi * 4u + lane % 8u;"] + [
        f"{indent}let s{j} = wf[wl + {8 * j}u];" for j in range(9)
    ]
    out = out[: last_load.end()] + "\n".join(loads) + "\n" + out[last_load.end():]

    def broadcast(m: re.Match) -> str:
        k = int(m.group(3))
        parts = [f"subgroupBroadcast(s{(4 * k + c) // 8}, {(4 * k + c) % 8}u)" for c in range(4)]
        return f"{m.group(1)}let {m.group(2)} = vec4f({', '.join(parts)});"

    out, count = re.subn(r"( +)let (w\d) = wp\[wi \+ (\d+)u\];", broadcast, out)
    assert count == 18, count
    assert "wp[" not in out
    out = accumulator_major(out)
    target = nn / "conv2d_3x3_subgroup.wgsl"
    if "--check" in sys.argv[1:]:
        if not target.exists() or target.read_text() != out:
            print(f"{target} is stale: run python3 tools/gen_conv3x3_subgroup.py")
            sys.exit(1)
        return
    target.write_text(out)


if __name__ == "__main__":
    main()
