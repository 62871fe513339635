#!/usr/bin/env bash
# Installs the dependencies, builds genzi, and runs the main job: `genzi demo` (the built-in room, the stand-in
# body, template mode; no downloads).
set -euo pipefail
repo="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
"$repo/scripts/install-deps.sh"
# Only the genzi executable: the tests' and benchmarks' targets are built by scripts/test.sh and bench/.
GENZI_TARGETS=genzi "$repo/scripts/build.sh"
"$repo/build/bin/genzi" demo --out "${1:-$repo/runs/demo}"
