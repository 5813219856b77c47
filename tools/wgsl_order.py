"""Orders the multiply-adds of the generated conv kernels for CPU drivers (imported by the generators).

With 128 accumulators per invocation nothing stays in registers on a CPU (llvmpipe runs 8 lanes per SIMD
register, so every per-lane value is a whole register). Issuing each accumulator's multiply-adds one after
another lets the compiler load and store it once per input channel instead of once per kernel tap: on
lavapipe this took the 3x3 conv from 10.5 to 6.5 ms on the style residual shape.
"""
import re


def accumulator_major(src: str) -> str:
    """The nine tap blocks `{ ... }` of a 3x3 kernel's inner loop as one block: every `let` (renamed per
    tap), then the multiply-adds grouped by accumulator."""
    blocks = list(re.finditer(r"\n        \{\n(.*?)\n        \}", src, re.S))
    assert len(blocks) == 9, len(blocks)
    lets, fmas = [], {}
    for t, b in enumerate(blocks):
        body = b.group(1)
        body = re.sub(r"\b(w\d|v\d_\d)\b", lambda m: f"{m.group(1)}_t{t}", body)
        for line in body.split("\n"):
            line = line.strip()
            if line.startswith("let "):
                lets.append(line)
            else:
                acc = re.match(r"(a\d_\d_\d) = fma\(", line)
                assert acc, line
                fmas.setdefault(acc.group(1), []).append(line)
    body = "\n".join("        " + x for x in lets + [f for acc in fmas.values() for f in acc])
    return src[: blocks[0].start()] + "\n" + body + src[blocks[-1].end():]


def group_by_accumulator(region: str) -> str:
    """The `let`s of a loop body first, then its multiply-adds grouped by accumulator (see
    accumulator_major)."""
    lets, fmas = [], {}
    for line in region.strip("\n").split("\n"):
        acc = re.match(r" *(a\d+_\d+) = fma\(", line)
        if acc:
            fmas.setdefault(acc.group(1), []).append(line)
        else:
            assert line.strip().startswith("let "), line
            lets.append(line)
    return "\n" + "\n".join(lets + [f for acc in fmas.values() for f in acc])
