#!/usr/bin/env bash
# The project's test command (README, "Testing"): the Rust test suite with optimised code,
# then, when the Python environment from tools/requirements.txt is in .venv, the Mitsuba 3
# cross-check (docs/crosscheck.md) and the distributed-render test (docs/distributed.md).
set -euo pipefail
cd "$(dirname "$0")/.."
cargo test --release
if command -v npm >/dev/null; then
    (cd tools/gltf-validate && npm install --silent --no-audit --no-fund >/dev/null)
    node tools/gltf-validate/validate.js scenes/*.gltf tests/scenes/*.gltf
fi
if [ -x .venv/bin/python ]; then
    cargo build --release
    .venv/bin/python tools/mitsuba_check.py --ci --report target/crosscheck
    .venv/bin/python tools/mitsuba_check.py --load-shared ../shared/data/gltf
    if [ -f tools/test_render_distributed.py ]; then
        .venv/bin/python tools/test_render_distributed.py
    fi
fi
