#!/usr/bin/env python3
"""The web demo in headless Chromium (SwiftShader's WebGPU): serves dist/web on 127.0.0.1, opens it,
waits for the page to report its first stylization (POST /report), saves a screenshot of the page,
and prints the report. Exit status 0 only when the page stylized the default scene.

    scripts/build-web.sh && python3 scripts/web_test.py [--out DIR] [--timeout SECONDS]
"""
import argparse
import http.server
import json
import os
import shutil
import subprocess
import sys
import threading
import time

ROOT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..")
WEB = os.path.join(ROOT, "dist", "web")
PIXEL = bytes.fromhex("47494638396101000100800000000000ffffff21f90401000000002c00000000010001000002024401003b")


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--out", default=os.path.join(ROOT, "dist", "web-test"))
    ap.add_argument("--timeout", type=float, default=1200)
    args = ap.parse_args()
    if not os.path.exists(os.path.join(WEB, "stylos_web_bg.wasm")):
        sys.exit("dist/web is missing: run scripts/build-web.sh first")
    chromium = shutil.which("chromium") or shutil.which("chromium-browser") or shutil.which("google-chrome")
    if not chromium:
        sys.exit("no Chromium (apt-get install chromium)")
    os.makedirs(args.out, exist_ok=True)
    reported = threading.Event()
    report = {}

    class Handler(http.server.SimpleHTTPRequestHandler):
        def __init__(self, *a, **k):
            super().__init__(*a, directory=WEB, **k)

        def log_message(self, *a):
            pass

        def end_headers(self):
            self.send_header("Cache-Control", "no-store")
            super().end_headers()

        def do_GET(self):
            if self.path.endswith("/wait-for-report"):
                reported.wait(args.timeout)
                # Let the page draw the stylized scene before the load event ends the screenshot.
                time.sleep(3)
                self.send_response(200)
                self.send_header("Content-Type", "image/gif")
                self.end_headers()
                self.wfile.write(PIXEL)
                return
            super().do_GET()

        def do_POST(self):
            n = int(self.headers.get("Content-Length", 0))
            body = self.rfile.read(n).decode()
            try:
                report.update(json.loads(body))
            except json.JSONDecodeError:
                report.update({"ok": False, "error": "unreadable report: " + body[:200]})
            self.send_response(204)
            self.end_headers()
            reported.set()

    http.server.ThreadingHTTPServer.daemon_threads = True
    server = http.server.ThreadingHTTPServer(("127.0.0.1", 0), Handler)
    port = server.server_address[1]
    threading.Thread(target=server.serve_forever, daemon=True).start()
    shot = os.path.join(args.out, "web.png")
    flags = [
        "--headless=new", "--no-sandbox", "--enable-unsafe-webgpu",
        "--use-angle=swiftshader", "--enable-features=Vulkan", "--use-vulkan=swiftshader",
        "--window-size=1280,800", "--hide-scrollbars", f"--screenshot={shot}",
        f"--user-data-dir={os.path.join(args.out, 'profile')}",
    ]
    t0 = time.time()
    proc = subprocess.Popen([chromium, *flags, f"http://127.0.0.1:{port}/index.html"],
                            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    try:
        out, _ = proc.communicate(timeout=args.timeout + 60)
    except subprocess.TimeoutExpired:
        proc.kill()
        out, _ = proc.communicate()
    wall = time.time() - t0
    server.shutdown()
    with open(os.path.join(args.out, "chromium.log"), "w") as f:
        f.write(out)
    report["page_wall_s"] = round(wall, 1)
    report["wasm_bytes"] = os.path.getsize(os.path.join(WEB, "stylos_web_bg.wasm"))
    report["screenshot"] = shot if os.path.exists(shot) else None
    with open(os.path.join(args.out, "report.json"), "w") as f:
        json.dump(report, f, indent=2)
    print(json.dumps(report, indent=2))
    if not report.get("ok"):
        sys.exit("the web demo did not stylize the default scene")


if __name__ == "__main__":
    main()
