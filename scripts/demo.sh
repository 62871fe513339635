#!/usr/bin/env bash
# Installs the dependencies, builds genzi, and runs the main job on the shipped scene.
set -euo pipefail
repo="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
"$repo/scripts/install-deps.sh"
"$repo/scripts/build.sh"
# The armchair of the FZK house, in the file's own coordinates (glTF: metres, +y up).
"$repo/build/bin/genzi" views --scene "$repo/data/scenes/fzk_haus/fzk_haus.glb" --at 10.84,0.42,-2.53 \
  --out "${1:-$repo/runs/views-demo}"
