#!/usr/bin/env bash
# Builds the page: the WebAssembly module into web/www/, beside index.html and app.js.
# From a fresh clone: `bash web/build.sh`, then serve web/www/ (README, "In the browser").
set -euo pipefail
cd "$(dirname "$0")"
rustup target list --installed | grep -q '^wasm32-unknown-unknown$' \
    || rustup target add wasm32-unknown-unknown
cargo build --release -p sphi-web --target wasm32-unknown-unknown
cp ../target/wasm32-unknown-unknown/release/sphi_web.wasm www/
ls -l www/sphi_web.wasm
