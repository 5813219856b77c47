"""Checks depth EXR files written by stylos-scene with an independent reader, the OpenEXR Python
bindings (PyPI `OpenEXR`).

Usage: python3 exr_check.py EXR RAW WIDTH HEIGHT [EXR RAW WIDTH HEIGHT ...]

RAW holds the expected depth as little-endian f32, row-major. Each EXR must have exactly one channel,
`Z`, of 32-bit floats with that size, equal bit for bit. Exits non-zero with one line per problem.
"""
import sys

import numpy as np
import OpenEXR


def check(exr_path, raw_path, width, height):
    want = np.fromfile(raw_path, dtype="<f4").reshape(height, width)
    with OpenEXR.File(exr_path) as f:
        channels = f.channels()
        if list(channels) != ["Z"]:
            return f"{exr_path}: channels {list(channels)}, expected ['Z']"
        got = channels["Z"].pixels
    if got.dtype != np.float32:
        return f"{exr_path}: Z is {got.dtype}, expected float32"
    if got.shape != want.shape:
        return f"{exr_path}: Z is {got.shape}, expected {want.shape}"
    if not np.array_equal(got.view(np.uint32), want.view(np.uint32)):
        bad = int(np.sum(got.view(np.uint32) != want.view(np.uint32)))
        return f"{exr_path}: {bad} depth values differ"
    return None


def main():
    args = sys.argv[1:]
    if not args or len(args) % 4:
        sys.exit("usage: exr_check.py EXR RAW WIDTH HEIGHT [...]")
    problems = []
    for i in range(0, len(args), 4):
        p = check(args[i], args[i + 1], int(args[i + 2]), int(args[i + 3]))
        if p:
            problems.append(p)
    for p in problems:
        print(p)
    sys.exit(1 if problems else 0)


if __name__ == "__main__":
    main()
