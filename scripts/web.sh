#!/usr/bin/env bash
# The browser viewer (docs/web.md).
#   scripts/web.sh setup   installs what the build needs: the wasm32 target and the
#                          wasm-bindgen CLI at the lock file's version (without its TLS
#                          stack, which only serves downloads)
#   scripts/web.sh build   builds the page into target/web
#   scripts/web.sh serve   serves target/web on http://127.0.0.1:8000 (PORT=… to change)
set -euo pipefail
cd "$(dirname "$0")/.."
out=target/web
want=$(awk '/^name = "wasm-bindgen"$/ { getline; gsub(/[^0-9.]/, ""); print }' Cargo.lock)
case "${1:-}" in
  setup)
    rustup target add wasm32-unknown-unknown
    if [ "$(wasm-bindgen --version 2>/dev/null | awk '{ print $2 }')" != "$want" ]; then
      cargo install wasm-bindgen-cli --version "$want" --no-default-features
    fi
    ;;
  build)
    if ! rustup target list --installed 2>/dev/null | grep -qx wasm32-unknown-unknown; then
      echo "error: the wasm32 target is missing: scripts/web.sh setup" >&2
      exit 1
    fi
    have=$(wasm-bindgen --version 2>/dev/null | awk '{ print $2 }' || true)
    if [ "$have" != "$want" ]; then
      echo "error: wasm-bindgen CLI ${have:-missing}, the lock file pins $want: scripts/web.sh setup" >&2
      exit 1
    fi
    cargo build --locked -p sphview-web --profile web --target wasm32-unknown-unknown
    rm -rf "$out"
    mkdir -p "$out"
    wasm-bindgen --target web --no-typescript --out-dir "$out/pkg" \
      target/wasm32-unknown-unknown/web/sphview_web.wasm
    cp web/index.html "$out/"
    size=$(stat -c %s "$out/pkg/sphview_web_bg.wasm")
    echo "built $out: sphview_web_bg.wasm $((size / 1024)) KiB"
    ;;
  serve)
    [ -f "$out/index.html" ] || { echo "error: no page in $out: scripts/web.sh build first" >&2; exit 1; }
    port=${PORT:-8000}
    echo "serving $out on http://127.0.0.1:$port/"
    exec python3 -m http.server "$port" --bind 127.0.0.1 --directory "$out"
    ;;
  *)
    echo "usage: scripts/web.sh setup|build|serve" >&2
    exit 2
    ;;
esac
