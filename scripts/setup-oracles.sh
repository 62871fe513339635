#!/usr/bin/env bash
# Builds the Python oracle environment that the parity tests use (and nothing else does).
# It lives on Debian's /usr/bin/python3 with --system-site-packages so that it sees Debian's
# python3-torch (the same libtorch binary the C++ side links); the python3 on PATH is a pyenv build
# without torch. Packages are pinned in tests/oracle/requirements.txt.
set -euo pipefail
repo="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
venv="${GENZI_ORACLE_VENV:-$repo/.venv-oracles}"
requirements="$repo/tests/oracle/requirements.txt"

if [ ! -x /usr/bin/python3 ]; then
  echo "setup-oracles: /usr/bin/python3 is missing; run scripts/install-deps.sh first" >&2
  exit 1
fi
if [ ! -x "$venv/bin/python" ]; then
  /usr/bin/python3 -m venv --system-site-packages "$venv"
fi
# Reinstall only when the requirements changed since the last successful setup.
stamp="$venv/.requirements.sha256"
want="$(sha256sum "$requirements" | cut -d' ' -f1)"
if [ "$(cat "$stamp" 2>/dev/null)" != "$want" ]; then
  "$venv/bin/python" -m pip install --disable-pip-version-check -q -r "$requirements"
  echo "$want" > "$stamp"
fi
# Fail loudly here rather than skipping parity tests later.
"$venv/bin/python" - <<'PY'
import numpy, torch, diffusers, transformers, smplx
print(f"oracle environment ready: numpy {numpy.__version__}, torch {torch.__version__}, "
      f"diffusers {diffusers.__version__}, transformers {transformers.__version__}")
PY
