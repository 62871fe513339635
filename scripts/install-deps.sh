#!/usr/bin/env bash
# Installs every Debian package genzi needs to build, test and benchmark.
# libopenblas0-openmp is listed on purpose: without it libtorch falls back to the
# single-threaded reference BLAS (about 30x slower matmuls on our machines).
set -euo pipefail

packages=(
  build-essential cmake ninja-build pkg-config git lld
  libtorch-dev python3-torch libopenblas0-openmp
  libembree-dev libassimp-dev libopencv-dev
  nlohmann-json3-dev libcli11-dev libspdlog-dev libfmt-dev libeigen3-dev
  libicu-dev  # Unicode categories, NFC and lower-casing for the CLIP tokenizer (std::regex has no \p{L})
  libtbb-dev libzip-dev zlib1g-dev libyaml-cpp-dev
  libgtest-dev libgmock-dev googletest libbenchmark-dev
  clang libclang-rt-14-dev
  python3-venv python3-numpy python3-pip
  chromium  # headless browser: tests/export/report_html_test.cpp loads report.html and checks its images load
  blender  # headless: scripts/blender-check.sh, which tests/pipeline/generate_test.cpp runs on its results
)

# Node.js and npm run the Khronos glTF validator (scripts/setup-oracles.sh). Any node on PATH will do, so they are
# only asked for when missing: Debian's npm conflicts with NodeSource's nodejs (which bundles npm), and asking for
# both on such a machine would make apt refuse the whole install.
if ! command -v node > /dev/null || ! command -v npm > /dev/null; then
  packages+=(nodejs npm)
fi

sudo_cmd=()
if [ "$(id -u)" -ne 0 ]; then sudo_cmd=(sudo); fi

lock_opts=(-o DPkg::Lock::Timeout=600)
for attempt in 1 2 3; do
  if "${sudo_cmd[@]}" apt-get "${lock_opts[@]}" update; then break; fi
  echo "apt-get update failed (attempt $attempt), retrying in 20 s" >&2
  sleep 20
done
DEBIAN_FRONTEND=noninteractive "${sudo_cmd[@]}" apt-get "${lock_opts[@]}" install -y --no-install-recommends "${packages[@]}"
