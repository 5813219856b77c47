#!/usr/bin/env python3
"""Compiles every WGSL kernel with the browser's own WGSL compiler (Chromium's Tint, through
SwiftShader's WebGPU) and prints each error. Tint is stricter than naga in places (for example it
refuses `a * b ^ c` without parentheses), so a kernel naga accepts can still fail in the browser.
Kernels that need subgroups or f16 (which the browser's WebGPU here lacks) are listed as skipped.

    cargo run --example wgsl_sources > dist/wgsl.json && python3 scripts/check_wgsl_browser.py
"""
import http.server
import json
import os
import shutil
import subprocess
import sys
import threading

ROOT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..")
SOURCES = os.path.join(ROOT, "dist", "wgsl.json")

PAGE = """<!doctype html><meta charset="utf-8"><script type="module">
const sources = await (await fetch("wgsl.json")).json();
const out = { errors: {}, skipped: [], compiled: 0 };
try {
  const adapter = await navigator.gpu.requestAdapter();
  const device = await adapter.requestDevice({ requiredLimits: {
    maxStorageBuffersPerShaderStage: adapter.limits.maxStorageBuffersPerShaderStage,
    maxComputeWorkgroupStorageSize: adapter.limits.maxComputeWorkgroupStorageSize,
    maxComputeInvocationsPerWorkgroup: adapter.limits.maxComputeInvocationsPerWorkgroup } });
  for (const [file, code] of Object.entries(sources)) {
    if (/enable f16|subgroup/.test(code)) { out.skipped.push(file); continue; }
    const m = device.createShaderModule({ code, label: file });
    const info = await m.getCompilationInfo();
    const errs = info.messages.filter(x => x.type === "error")
      .map(x => `${file}:${x.lineNum}:${x.linePos}: ${x.message}`);
    if (errs.length) out.errors[file] = errs; else out.compiled++;
  }
} catch (e) { out.failure = String(e); }
await fetch("report", { method: "POST", body: JSON.stringify(out) });
</script>"""


def main():
    if not os.path.exists(SOURCES):
        sys.exit("dist/wgsl.json is missing: cargo run --example wgsl_sources > dist/wgsl.json")
    chromium = shutil.which("chromium") or shutil.which("google-chrome")
    if not chromium:
        sys.exit("no Chromium (apt-get install chromium)")
    done = threading.Event()
    result = {}

    class Handler(http.server.BaseHTTPRequestHandler):
        def log_message(self, *a):
            pass

        def do_GET(self):
            body = PAGE.encode() if "wgsl.json" not in self.path else open(SOURCES, "rb").read()
            self.send_response(200)
            self.send_header("Content-Type", "text/html" if "wgsl.json" not in self.path else "application/json")
            self.end_headers()
            self.wfile.write(body)

        def do_POST(self):
            result.update(json.loads(self.rfile.read(int(self.headers["Content-Length"]))))
            self.send_response(204)
            self.end_headers()
            done.set()

    server = http.server.ThreadingHTTPServer(("127.0.0.1", 0), Handler)
    threading.Thread(target=server.serve_forever, daemon=True).start()
    url = f"http://127.0.0.1:{server.server_address[1]}/"
    proc = subprocess.Popen([chromium, "--headless=new", "--no-sandbox", "--enable-unsafe-webgpu",
                             "--remote-debugging-port=0", url],
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    ok = done.wait(600)
    proc.kill()
    server.shutdown()
    if not ok:
        sys.exit("the page did not report")
    for errs in result.get("errors", {}).values():
        for e in errs:
            print(e)
    print(f"compiled {result.get('compiled')}, failed {len(result.get('errors', {}))}, "
          f"skipped (subgroups/f16) {len(result.get('skipped', []))}")
    if result.get("failure"):
        sys.exit("failure: " + result["failure"])
    if result.get("errors"):
        sys.exit(1)


if __name__ == "__main__":
    main()
