"""Checks PLY files written by stylos-splat with an independent reader, Python's `plyfile`.

Usage: python3 plyfile_check.py PLY JSON [PLY JSON ...]

Each JSON holds the scene the Rust test wrote (activated values: linear scales, opacities in [0, 1],
unit w,x,y,z quaternions, SH as [N][(deg+1)^2][3]). This script reads the PLY with plyfile, applies
the standard 3DGS decoding itself (sigmoid, exp, normalise, channel-major f_rest) and compares.
Prints one "ok" line per file; exits 1 with the first mismatch.
"""

import json
import sys

import numpy as np
from plyfile import PlyData


def expected_names(rest):
    names = ["x", "y", "z", "nx", "ny", "nz", "f_dc_0", "f_dc_1", "f_dc_2"]
    names += [f"f_rest_{j}" for j in range(rest)]
    return names + ["opacity", "scale_0", "scale_1", "scale_2", "rot_0", "rot_1", "rot_2", "rot_3"]


def close(what, got, want, atol, rtol):
    # The JSON holds shortest round-trip f32 text: parse it back to the same f32 values.
    got, want = np.asarray(got, np.float64), np.asarray(want, np.float32).astype(np.float64)
    if got.shape != want.shape:
        raise AssertionError(f"{what}: shape {got.shape} vs {want.shape}")
    bad = np.abs(got - want) > atol + rtol * np.abs(want)
    if bad.any():
        i = np.argwhere(bad)[0]
        raise AssertionError(f"{what}{list(i)}: {got[tuple(i)]} vs {want[tuple(i)]}")


def check(ply_path, json_path):
    want = json.load(open(json_path))
    ply = PlyData.read(ply_path)
    if ply.text or ply.byte_order != "<":
        raise AssertionError("not binary little endian")
    v = ply["vertex"]
    deg = want["sh_degree"]
    k = (deg + 1) ** 2
    names = [p.name for p in v.properties]
    if names != expected_names(3 * (k - 1)):
        raise AssertionError(f"property names {names}")
    if any(v[n].dtype != np.float32 for n in names):
        raise AssertionError("not all properties are float32")
    n = len(want["means"])
    if v.count != n:
        raise AssertionError(f"{v.count} vertices, expected {n}")
    col = lambda *ns: np.stack([np.asarray(v[x], np.float64) for x in ns], axis=-1)
    close("means", col("x", "y", "z"), want["means"], 0, 0)
    close("normals", col("nx", "ny", "nz"), np.zeros((n, 3)), 0, 0)
    opacity = 1 / (1 + np.exp(-col("opacity")))
    close("opacities", opacity, want["opacities"], 1e-6, 1e-5)
    close("scales", np.exp(col("scale_0", "scale_1", "scale_2")), want["scales"], 0, 1e-5)
    q = col("rot_0", "rot_1", "rot_2", "rot_3")
    close("|rot|", np.linalg.norm(q, axis=-1), np.ones(n), 1e-6, 0)
    close("rotations", q, want["rotations"], 1e-6, 0)
    dc = col("f_dc_0", "f_dc_1", "f_dc_2")[:, None, :]
    # Channel-major: f_rest_{c*(k-1)+j} is channel c of coefficient j+1.
    rest = col(*[f"f_rest_{j}" for j in range(3 * (k - 1))]) if k > 1 else np.zeros((n, 0))
    rest = rest.reshape(n, 3, k - 1).transpose(0, 2, 1)
    sh = np.concatenate([dc, rest], axis=1)
    close("sh", sh, np.asarray(want["sh"]).reshape(n, k, 3), 0, 0)
    print(f"ok {ply_path}: {n} Gaussians, SH degree {deg}")


def main(args):
    if len(args) % 2 or not args:
        print(__doc__)
        return 2
    for ply_path, json_path in zip(args[::2], args[1::2]):
        try:
            check(ply_path, json_path)
        except AssertionError as e:
            print(f"MISMATCH {ply_path}: {e}")
            return 1
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
