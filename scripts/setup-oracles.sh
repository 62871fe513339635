#!/usr/bin/env bash
# Builds the Python oracle environments that the parity tests use (and nothing else does).
# They live on Debian's /usr/bin/python3 with --system-site-packages so that they see Debian's
# python3-torch (the same libtorch binary the C++ side links); the python3 on PATH is a pyenv build
# without torch. Packages are pinned in tests/oracle/requirements.txt and requirements-pose.txt.
# Also installs the Khronos glTF validator (npm's gltf-validator, pinned in tests/oracle/gltf-validator/) into
# .node-oracles/, for the tests that validate the exported GLBs (tests/test_gltf_validator.h).
set -euo pipefail
repo="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
venv="${GENZI_ORACLE_VENV:-$repo/.venv-oracles}"
requirements="$repo/tests/oracle/requirements.txt"
pose_venv="${GENZI_POSE_ORACLE_VENV:-$repo/.venv-oracles-pose}"
# Fixed, not overridable: the tests look for the validator here (tests/test_gltf_validator.h).
node_oracles="$repo/.node-oracles"

if [ ! -x /usr/bin/python3 ]; then
  echo "setup-oracles: /usr/bin/python3 is missing; run scripts/install-deps.sh first" >&2
  exit 1
fi
# Whatever node is on PATH will do (this machine's comes from NodeSource, a fresh Debian 12 gets Debian's).
for tool in node npm; do
  if ! command -v "$tool" > /dev/null; then
    echo "setup-oracles: '$tool' is not on PATH; the glTF validator oracle needs Node.js and npm: run scripts/install-deps.sh first" >&2
    exit 1
  fi
done
# build_venv DIR REQUIREMENTS [PIP FLAGS...]: reinstalls only when the requirements changed since its last success.
build_venv() {
  local dir="$1" requirements="$2"
  shift 2
  if [ ! -x "$dir/bin/python" ]; then
    /usr/bin/python3 -m venv --system-site-packages "$dir"
  fi
  local stamp="$dir/.requirements.sha256" want
  want="$(sha256sum "$requirements" | cut -d' ' -f1)"
  if [ "$(cat "$stamp" 2>/dev/null)" != "$want" ]; then
    "$dir/bin/python" -m pip install --disable-pip-version-check -q "$@" -r "$requirements"
    echo "$want" > "$stamp"
  fi
}
build_venv "$venv" "$requirements"
# The pose oracles need a newer transformers than the diffusers oracles (tests/oracle/requirements-pose.txt).
build_venv "$pose_venv" "$repo/tests/oracle/requirements-pose.txt" --no-deps

# install_node_oracle DIR PACKAGE_DIR PACKAGE: `npm ci` of PACKAGE_DIR's package.json + package-lock.json (the exact
# versions and hashes) into DIR; reinstalls only when they changed since its last success or PACKAGE is gone.
install_node_oracle() {
  local dir="$1" package_dir="$2" package="$3"
  local stamp="$dir/.package-lock.sha256" want
  want="$(cat "$package_dir/package.json" "$package_dir/package-lock.json" | sha256sum | cut -d' ' -f1)"
  if [ "$(cat "$stamp" 2>/dev/null)" != "$want" ] || [ ! -f "$dir/node_modules/$package/package.json" ]; then
    mkdir -p "$dir"
    cp "$package_dir/package.json" "$package_dir/package-lock.json" "$dir/"
    npm ci --prefix "$dir" --ignore-scripts --no-audit --no-fund --loglevel=error
    echo "$want" > "$stamp"
  fi
}
install_node_oracle "$node_oracles" "$repo/tests/oracle/gltf-validator" gltf-validator

# Fail loudly here rather than skipping parity tests later.
"$venv/bin/python" - <<'PY'
import numpy, torch, diffusers, transformers, smplx
print(f"oracle environment ready: numpy {numpy.__version__}, torch {torch.__version__}, "
      f"diffusers {diffusers.__version__}, transformers {transformers.__version__}")
PY
"$pose_venv/bin/python" - <<'PY'
import torch, transformers, onnxruntime
from transformers import VitPoseForPoseEstimation, VitPoseImageProcessor
print(f"pose oracle environment ready: torch {torch.__version__}, transformers {transformers.__version__}, "
      f"onnxruntime {onnxruntime.__version__}")
PY
GENZI_NODE_ORACLES="$node_oracles" node - <<'JS'
const validator = require(process.env.GENZI_NODE_ORACLES + "/node_modules/gltf-validator");
console.log(`glTF validator ready: gltf-validator ${validator.version()} on node ${process.version}`);
JS
