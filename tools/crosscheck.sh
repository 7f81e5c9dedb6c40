#!/usr/bin/env bash
# Second half of the project's test command (README, "Testing"; it follows `cargo test --release`):
# the Khronos glTF-Validator over the committed scenes, then, when the Python environment from
# tools/requirements.txt is in .venv, the colorimetry cross-check against colour-science
# (docs/colorimetry.md, ~5 s), the Mitsuba 3 cross-check (docs/crosscheck.md), the export
# of the shared third-party scenes, and the distributed-render test (docs/distributed.md).
set -euo pipefail
cd "$(dirname "$0")/.."
if command -v npm >/dev/null; then
    (cd tools/gltf-validate && npm install --silent --no-audit --no-fund >/dev/null)
    node tools/gltf-validate/validate.js scenes/*.gltf tests/scenes/*.gltf
fi
if [ -x .venv/bin/python ]; then
    cargo build --release
    .venv/bin/python tools/colour_check.py "${CARGO_TARGET_DIR:-target}/release/unweave"
    .venv/bin/python tools/mitsuba_check.py --ci --report target/crosscheck
    .venv/bin/python tools/mitsuba_check.py --load-shared ../shared/data/gltf
    if [ -f tools/test_render_distributed.py ]; then
        .venv/bin/python tools/test_render_distributed.py
    fi
fi
