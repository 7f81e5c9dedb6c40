#!/usr/bin/env bash
# The project's test command (README, "Testing"): the Rust test suite with optimised code,
# then the Mitsuba 3 cross-check when its Python environment (.venv) is present.
set -euo pipefail
cd "$(dirname "$0")/.."
cargo test --release
if [ -x .venv/bin/python ] && [ -f tools/crosscheck.py ]; then
    cargo build --release
    .venv/bin/python tools/crosscheck.py --ci
fi
