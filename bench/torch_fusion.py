#!/usr/bin/env python3
"""Voxel fusion in PyTorch on the CPU, the same computation as Stylos-rs' GPU fusion (and as the original
Stylos code): keys = round(p / size); torch.unique(dim=0) with the inverse; per-voxel max confidence;
w = exp(c - max) / (sum + 1e-6); scatter-add of w·p and w·F. Same synthetic inputs as
`cargo bench --bench splat`. Prints JSON: {"rows": [{"points", "voxels", "ms"}], "threads", "version"}.
"""
import json
import sys
import time

import torch


def inputs(n, seed=11):
    g = torch.Generator().manual_seed(seed)
    u = torch.rand(n, generator=g) * 2 - 1
    v = torch.rand(n, generator=g) * 2 - 1
    z = 0.3 * torch.sin(3 * u) * torch.cos(2 * v) + (torch.rand(n, generator=g) * 0.002 - 0.001)
    pos = torch.stack([u, v, z], 1)
    conf = torch.rand(n, generator=g) * 4 - 2
    feats = torch.rand(n, 11, generator=g) * 2 - 1
    return pos, conf, feats


def fuse(pos, conf, feats, size):
    keys = torch.round(pos / size).to(torch.int32)
    unique, inverse = torch.unique(keys, dim=0, return_inverse=True)
    v = unique.shape[0]
    cmax = torch.full((v,), -torch.inf).scatter_reduce(0, inverse, conf, reduce="amax", include_self=True)
    e = torch.exp(conf - cmax[inverse])
    s = torch.zeros(v).scatter_add_(0, inverse, e)
    w = e / (s[inverse] + 1e-6)
    means = torch.zeros(v, 3).index_add_(0, inverse, w[:, None] * pos)
    fused = torch.zeros(v, feats.shape[1]).index_add_(0, inverse, w[:, None] * feats)
    return unique, means, fused


def main():
    runs = int(sys.argv[1]) if len(sys.argv) > 1 else 5
    rows = []
    for n in (800_000, 4_000_000):
        pos, conf, feats = inputs(n)
        fuse(pos, conf, feats, 0.002)
        ts = []
        for _ in range(runs):
            t = time.perf_counter()
            unique, _, _ = fuse(pos, conf, feats, 0.002)
            ts.append((time.perf_counter() - t) * 1e3)
        ts.sort()
        rows.append({"points": n, "voxels": int(unique.shape[0]), "ms": ts[len(ts) // 2]})
    print(json.dumps({"rows": rows, "threads": torch.get_num_threads(), "version": torch.__version__}))


if __name__ == "__main__":
    main()
