#!/usr/bin/env python3
"""Consistency and style-loss table: runs `render --metrics` on the default scene and on glTF scenes
for each normalisation mode, and prints a Markdown table from the run.json files.

    cargo build --release --bin render
    python3 bench/consistency_table.py [--scenes DIR] [--style IMAGE] [--views 8] [--size 256x256]

Scenes: the embedded default, then every .glb/.gltf in --scenes (default ../shared/external/gltf,
skipped when absent). The style must be an image (style losses need one)."""
import argparse
import json
import pathlib
import subprocess
import sys
import tempfile

ROOT = pathlib.Path(__file__).resolve().parent.parent


def run(binary, content, norm, args, out):
    cmd = [str(binary), "--norm", norm, "--style", args.style, "--views", str(args.views),
           "--size", args.size, "--frames", str(args.frames), "--metrics", "--out", str(out)]
    if content is not None:
        cmd += ["--content", str(content)]
    subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    return json.loads((out / "run.json").read_text())


def main():
    p = argparse.ArgumentParser()
    p.add_argument("--scenes", default=str(ROOT.parent / "shared" / "external" / "gltf"))
    p.add_argument("--style", default=str(ROOT / "assets" / "styles" / "swirls.png"))
    p.add_argument("--views", type=int, default=8)
    p.add_argument("--size", default="256x256")
    p.add_argument("--frames", type=int, default=36)
    p.add_argument("--binary", default=str(ROOT / "target" / "release" / "render"))
    args = p.parse_args()
    scenes = [("default (still_life.glb)", None)]
    folder = pathlib.Path(args.scenes)
    if folder.is_dir():
        scenes += [(f.name, f) for f in sorted(folder.iterdir()) if f.suffix in (".glb", ".gltf")]
    else:
        print(f"{folder}: not found, default scene only", file=sys.stderr)
    f3 = lambda v: "-" if v is None else f"{v:.3f}"
    f4 = lambda v: "-" if v is None else f"{v:.4f}"
    print(f"style `{pathlib.Path(args.style).name}`, {args.views} views of {args.size}, "
          f"{args.frames} orbit frames. RMSE: RGB in [0, 1] of views warped by depth, 1 / 7 views "
          "apart. Style losses: image / scene / voxel level, MobileNetV2 features.\n")
    print("| scene | norm | orbit short / long | fused at content cameras short / long | "
          "stylized views (no fusion) short / long | 2D baseline short / long | "
          "style loss, fused | style loss, 2D baseline | style loss, content |")
    print("|---|---|---|---|---|---|---|---|---|")
    with tempfile.TemporaryDirectory() as tmp:
        for name, content in scenes:
            for norm in ("image", "scene", "voxel"):
                out = pathlib.Path(tmp) / f"{len(list(pathlib.Path(tmp).iterdir()))}"
                try:
                    m = run(args.binary, content, norm, args, out)["metrics"]
                except subprocess.CalledProcessError as e:
                    print(f"| {name} | {norm} | failed (exit {e.returncode}) |||||||")
                    continue
                rm = lambda k: f"{f4(m[k]['short_rmse'])} / {f4(m[k]['long_rmse'])}"
                sl = lambda k: " / ".join(f3(m["style_losses"][k][x]) for x in ("image", "scene", "voxel"))
                print(f"| {name} | {norm} | {rm('orbit_renders')} | {rm('fused_at_content_cameras')} | "
                      f"{rm('stylized_views')} | {rm('per_view_2d_baseline')} | "
                      f"{sl('fused_at_content_cameras')} | {sl('per_view_2d_baseline')} | {sl('content')} |",
                      flush=True)


if __name__ == "__main__":
    main()
