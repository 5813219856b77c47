#!/usr/bin/env python3
"""Kernel throughput of Stylos-rs on the current adapter next to PyTorch on this machine's CPU.

Runs `cargo bench --bench kernels -- --json` (the WGSL kernels through wgpu) and the same ops in
PyTorch in one go, and prints one table with GFLOP/s and the ratio. Usage:

    python3 bench/compare_torch.py [--markdown] [--runs 5]

PyTorch is installed into bench/.venv from PyPI on first use. Timings are medians; these machines are
shared and noisy, so compare ratios from one run, not absolute numbers across runs.
"""
import argparse
import json
import os
import subprocess
import sys
import venv
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
VENV = ROOT / "bench" / ".venv"


def venv_python() -> Path:
    return VENV / "bin" / "python"


def ensure_torch() -> None:
    py = venv_python()
    if py.exists() and subprocess.run([py, "-c", "import torch"], capture_output=True).returncode == 0:
        return
    print("creating bench/.venv with torch from PyPI (once)", file=sys.stderr)
    venv.create(VENV, with_pip=True)
    subprocess.run([py, "-m", "pip", "install", "--quiet", "torch", "numpy"], check=True)


TORCH_BENCH = r"""
import json, sys, time, torch
import torch.nn.functional as F
torch.manual_seed(0)
runs = int(sys.argv[1])
def median_ms(fn):
    fn()
    ts = []
    for _ in range(runs):
        t = time.perf_counter(); fn(); ts.append((time.perf_counter() - t) * 1e3)
    ts.sort()
    return ts[len(ts) // 2]
rows = []
n = 1024
x = torch.randn(n, n); w = torch.randn(n, n); wb = w.to(torch.bfloat16)
rows.append(("gemm_f32", median_ms(lambda: F.linear(x, w))))
# bf16 weights with f32 activations, as the WGSL kernel takes them: widen, then multiply.
rows.append(("gemm_bf16", median_ms(lambda: F.linear(x, wb.to(torch.float32)))))
for L in (4116, 1029):
    q, k, v = (torch.randn(1, 16, L, 64) for _ in range(3))
    rows.append((f"attention_{L}", median_ms(lambda: F.scaled_dot_product_attention(q, k, v))))
xc = torch.randn(1, 256, 128, 128); wc = torch.randn(256, 256, 3, 3) * 0.02
rows.append(("conv3x3_256", median_ms(lambda: F.conv2d(xc, wc, padding=1))))
print(json.dumps({"threads": torch.get_num_threads(), "version": torch.__version__, "rows": dict(rows)}))
"""


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--markdown", action="store_true", help="print a Markdown table")
    ap.add_argument("--runs", type=int, default=5)
    args = ap.parse_args()
    ensure_torch()
    env = dict(os.environ, XDG_RUNTIME_DIR=os.environ.get("XDG_RUNTIME_DIR", "/tmp"))
    out = subprocess.run(
        ["cargo", "bench", "--quiet", "--workspace", "--bench", "kernels", "--", "--json", f"--runs={args.runs}"],
        cwd=ROOT, env=env, check=True, capture_output=True, text=True,
    ).stdout
    ours = json.loads(out.strip().splitlines()[-1])
    torch_out = subprocess.run([venv_python(), "-c", TORCH_BENCH, str(args.runs)], check=True, capture_output=True, text=True).stdout
    theirs = json.loads(torch_out.strip().splitlines()[-1])

    header = ["op", "GFLOP", "wgpu ms", "wgpu GFLOP/s", "torch ms", "torch GFLOP/s", "wgpu / torch"]
    lines = []
    for r in ours["rows"]:
        t_ms = theirs["rows"].get(r["key"])
        ours_rate = r["gflop"] / (r["median_ms"] / 1e3)
        if t_ms is None:
            lines.append([r["name"], f"{r['gflop']:.2f}", f"{r['median_ms']:.1f}", f"{ours_rate:.1f}", "-", "-", "-"])
            continue
        t_rate = r["gflop"] / (t_ms / 1e3)
        lines.append([r["name"], f"{r['gflop']:.2f}", f"{r['median_ms']:.1f}", f"{ours_rate:.1f}", f"{t_ms:.1f}", f"{t_rate:.1f}", f"{ours_rate / t_rate:.2f}"])
    print(f"adapter: {ours['adapter']}; torch {theirs['version']} on {theirs['threads']} CPU threads; medians of {args.runs} runs")
    if args.markdown:
        print("| " + " | ".join(header) + " |")
        print("|" + "---|" * len(header))
        for l in lines:
            print("| " + " | ".join(l) + " |")
    else:
        widths = [max(len(h), *(len(l[i]) for l in lines)) for i, h in enumerate(header)]
        print("  ".join(h.ljust(w) for h, w in zip(header, widths)))
        for l in lines:
            print("  ".join(c.ljust(w) for c, w in zip(l, widths)))


if __name__ == "__main__":
    main()
