#!/usr/bin/env python3
"""Reads what bench/lavapipe_jit_profile.sh wrote: disassembles the dumped JIT code (objdump), attributes
the samples to instructions, and prints the hottest functions (kernels) and, for each, its longest loop:
the instruction count of one iteration, the mix (multiplies, adds, spill loads and stores, blends) and how
the samples spread over the iteration in tenths. Usage: python3 bench/jit_hotspots.py OUT_DIR [TOP]"""
import collections
import re
import subprocess
import sys
from pathlib import Path


def disassemble(path: Path, base: int):
    out = subprocess.run(["objdump", "-D", "-b", "binary", "-mi386:x86-64", f"--adjust-vma={base:#x}", str(path)],
                         capture_output=True, text=True, check=True).stdout
    for line in out.split("\n"):
        m = re.match(r"\s+([0-9a-f]+):\t[0-9a-f ]+\t(.*)", line)
        if m:
            yield int(m.group(1), 16), m.group(2)


def kind(text: str) -> str:
    op = text.split()[0] if text.split() else "?"
    args = text[len(op):].strip()
    if op in ("vmovaps", "vmovups", "vmovdqa", "vmovdqu"):
        return op + (" store" if "(" in args.split(",")[-1] else " load" if "(" in args else " reg")
    return op + (" mem" if "(" in args else "")


def main() -> None:
    out = Path(sys.argv[1])
    top = int(sys.argv[2]) if len(sys.argv) > 2 else 6
    samples = collections.Counter(int(l, 16) for l in (out / "ips.txt").read_text().split() if l.strip())
    total = sum(samples.values())
    functions = []
    for line in (out / "maps.txt").read_text().splitlines():
        lo, hi = (int(v, 16) for v in line.split()[0].split("-"))
        if sum(c for a, c in samples.items() if lo <= a < hi) < total * 0.01:
            continue
        code = list(disassemble(out / f"jit_{lo:x}.bin", lo))
        start = 0
        for i, (_, text) in enumerate(code):
            if text.startswith("ret"):
                functions.append(code[start:i + 1])
                start = i + 1
    ranked = sorted(functions, key=lambda f: -sum(samples[a] for a, _ in f))
    jit = sum(sum(samples[a] for a, _ in f) for f in functions)
    print(f"{total} samples, {100 * jit / max(total, 1):.0f}% in JIT code")
    for f in ranked[:top]:
        share = 100 * sum(samples[a] for a, _ in f) / total
        print(f"\n{share:5.1f}%  {f[0][0]:x}-{f[-1][0]:x}  {len(f)} instructions")
        loops = []
        for i, (a, text) in enumerate(f):
            m = re.match(r"j\w+\s+0x([0-9a-f]+)", text)
            if m and int(m.group(1), 16) < a:
                loops.append((a - int(m.group(1), 16), int(m.group(1), 16), a))
        if not loops:
            continue
        _, lo, hi = max(loops)
        body = [(a, t) for a, t in f if lo <= a <= hi]
        mix = collections.Counter(kind(t) for _, t in body)
        print(f"  longest loop: {len(body)} instructions per iteration, "
              f"{100 * sum(samples[a] for a, _ in body) / max(1, sum(samples[a] for a, _ in f)):.0f}% of the function's samples")
        print("  " + ", ".join(f"{k} {v}" for k, v in mix.most_common(10)))
        n = max(1, len(body) // 10)
        spread = [sum(samples[a] for a, _ in body[i:i + n]) for i in range(0, len(body), n)]
        s = max(1, sum(spread))
        print("  samples by tenth of the iteration: " + " ".join(f"{100 * v / s:.0f}%" for v in spread))


if __name__ == "__main__":
    main()
