#!/usr/bin/env bash
# Installs every Debian package ssvdag needs (idempotent, non-interactive), then
# configures and builds Release into build/. Safe to run again.
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
pkgs=(
  build-essential cmake pkg-config git python3
  libgtest-dev libgmock-dev libbenchmark-dev
  libglm-dev nlohmann-json3-dev libopenmesh-dev libcli11-dev
  libtbb-dev zlib1g-dev libzip-dev libssl-dev
  # libzip's CMake package config refers to its command-line tools.
  zipcmp zipmerge ziptool
  # Checks that the layout headers compile as GLSL.
  glslang-tools
  # Headless OpenGL 4.5 through EGL (GLVND libEGL/libOpenGL + headers); Mesa's EGL and
  # llvmpipe, so GL works with no GPU and no X (the NVIDIA driver brings its own EGL).
  libegl-dev libopengl-dev libegl-mesa0 libgl1-mesa-dri
  # The interactive viewer (ssvdag view): GLFW windows; Xvfb runs its test with no display.
  libglfw3-dev xvfb xauth
  # Exact triangle ray casting, the reference of the voxel tracer's accuracy.
  libembree-dev
  # Reference storage rows (experiments/reference_storage.cpp): OpenVDB topology grids
  # (its CMake module needs Boost.Iostreams' headers) and zstd.
  libopenvdb-dev libboost-iostreams-dev libzstd-dev
  # Plots of the sweep report (experiments/report.py); its confidence intervals and paired
  # ratios (experiments/report_stats.py) use numpy and scipy.
  python3-matplotlib python3-numpy python3-scipy
  # Google Benchmark's compare.py (Mann-Whitney U): benchmarks/run_benchmarks.sh's
  # comparison with a previous run (SSVDAG_BENCH_BASELINE).
  libbenchmark-tools
  # The libFuzzer targets (scripts/fuzz.sh): Debian's clang and its fuzzer/sanitizer runtimes.
  clang libclang-rt-14-dev
)
missing=()
for p in "${pkgs[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q 'install ok installed' || missing+=("$p")
done
if ((${#missing[@]})); then
  sudo_cmd=""
  [[ $(id -u) -ne 0 ]] && sudo_cmd="sudo"
  echo "setup: installing ${missing[*]}"
  $sudo_cmd env DEBIAN_FRONTEND=noninteractive apt-get update -qq
  $sudo_cmd env DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi
build_type=${SSVDAG_BUILD_TYPE:-Release}
# SSVDAG_WERROR=ON (what .ci/run sets): any compiler warning in our sources fails the build.
cmake -S "$here" -B "$here/build" -DCMAKE_BUILD_TYPE="$build_type" -DSSVDAG_WERROR="${SSVDAG_WERROR:-OFF}" >/dev/null
cmake --build "$here/build" -j"$(nproc)"
