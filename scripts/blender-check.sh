#!/usr/bin/env bash
# Opens a genzi result in Blender, headless, and checks what it finds (scripts/blender-check.py says what):
#   scripts/blender-check.sh RUN_FOLDER     checks RUN_FOLDER/results/rank_00/
#   scripts/blender-check.sh RESULT_FOLDER  a results/rank_NN/ folder itself
# Uses $BLENDER, else the blender on PATH (Debian 12: apt-get install --no-install-recommends blender).
# Exit status: 0 all checks passed, 1 a check failed, 2 no blender or not a result folder.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"

if [ $# -ne 1 ]; then
  echo "usage: scripts/blender-check.sh RUN_FOLDER|RESULT_FOLDER" >&2
  exit 2
fi
if [ -f "$1/results/rank_00/scene_with_human.glb" ]; then
  result="$1/results/rank_00"
elif [ -f "$1/scene_with_human.glb" ]; then
  result="$1"
else
  echo "blender-check: neither $1/results/rank_00/scene_with_human.glb nor $1/scene_with_human.glb exists" >&2
  exit 2
fi
blender="${BLENDER:-$(command -v blender || true)}"
if [ -z "$blender" ] || [ ! -x "$blender" ]; then
  echo "blender-check: no blender (set \$BLENDER or put it on PATH; Debian: apt-get install --no-install-recommends blender)" >&2
  exit 2
fi
# --factory-startup: no user preferences or add-ons can change what the importer does; -noaudio: no sound device
# on a headless machine. --python-exit-code turns an exception in the script into a failure.
exec "$blender" -b --factory-startup -noaudio --python-exit-code 1 --python "$here/blender-check.py" -- "$result"
