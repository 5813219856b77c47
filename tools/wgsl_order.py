"""Orders the multiply-adds of the generated conv kernels for CPU drivers (imported by the generators).

With 128 accumulators per invocation nothing stays in registers on a CPU (llvmpipe runs 8 lanes per SIMD
register, so every per-lane value is a whole register). Issuing each accumulator's multiply-adds one after
another lets the compiler load and store it once per input channel instead of once per kernel tap: on
lavapipe this took the 3x3 conv from 10.5 to 6.5 ms on the style residual shape.
"""
import re

# Accumulators that read the same inputs are issued in pairs, their multiply-adds alternating: each
# input then serves two multiply-adds while both accumulators (8 SIMD registers for two vec4s) stay in
# registers, where one accumulator at a time reloads every input once per multiply-add.
PAIR = 2


def interleaved(fmas: dict) -> list:
    """The multiply-adds of `fmas` (accumulator -> its lines in order), accumulators that read the same
    sequence of inputs (the second fma operand) issued PAIR at a time with their lines alternating."""
    groups: dict = {}
    for acc, lines in fmas.items():
        key = tuple(re.match(r" *\S+ = fma\([^,]+, ([^,]+),", line).group(1) for line in lines)
        groups.setdefault(key, []).append(lines)
    out = []
    for members in groups.values():
        for i in range(0, len(members), PAIR):
            chunk = members[i:i + PAIR]
            for step in zip(*chunk):
                out.extend(step)
            assert len({len(m) for m in chunk}) == 1
    return out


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
    body = "\n".join("        " + x for x in lets + interleaved(fmas))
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
    return "\n" + "\n".join(lets + interleaved(fmas))
