#!/usr/bin/env bash
# Builds the web demo into dist/web (wasm + JS glue + index.html) and, with --serve, serves it on
# http://127.0.0.1:8080 (or $PORT). Needs the wasm32 target and wasm-bindgen-cli 0.2.130 (both
# installed here when missing).
set -euo pipefail
cd "$(dirname "$0")/.."
export CARGO_BUILD_JOBS="${CARGO_BUILD_JOBS:-2}"

if ! rustup target list --installed 2>/dev/null | grep -q wasm32-unknown-unknown; then
    rustup target add wasm32-unknown-unknown
fi
if [ "$(wasm-bindgen --version 2>/dev/null | cut -d' ' -f2)" != "0.2.130" ]; then
    echo "installing wasm-bindgen-cli 0.2.130 (must match the wasm-bindgen crate exactly)"
    cargo install wasm-bindgen-cli --version 0.2.130
fi

# A separate target folder: the wasm build does not disturb the native one.
cargo build --release --target wasm32-unknown-unknown -p stylos-web --target-dir target-wasm
rm -rf dist/web.partial
mkdir -p dist/web.partial
wasm-bindgen --target web --no-typescript --out-dir dist/web.partial \
    target-wasm/wasm32-unknown-unknown/release/stylos_web.wasm
cp crates/stylos-web/www/index.html dist/web.partial/
rm -rf dist/web
mv dist/web.partial dist/web
echo "built dist/web ($(du -h dist/web/stylos_web_bg.wasm | cut -f1) of wasm)"

if [ "${1:-}" = "--serve" ]; then
    port="${PORT:-8080}"
    echo "serving http://127.0.0.1:$port/ (Ctrl-C stops)"
    exec python3 -m http.server --bind 127.0.0.1 "$port" --directory dist/web
fi
