#!/usr/bin/env bash
# Installs every Debian 12 package that quadstep's build, tests, benchmarks and demo need.
# Idempotent: packages already present are skipped; apt-get runs only if something is missing.
set -euo pipefail

PACKAGES=(
  build-essential cmake make pkg-config git
  libeigen3-dev libyaml-cpp-dev libcli11-dev nlohmann-json3-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  # libqhull-dev: mujoco's CMake target lists its include folder
  libmujoco-dev libqhull-dev liboctomap-dev libalglib-dev
  # libtinyxml2-dev: the scene assembly parses the robot's MJCF
  libtinyxml2-dev
  libstb-dev
  xvfb xauth libglfw3-dev libgl-dev libgl1-mesa-dri libglx-mesa0
  clang-format
  # clang and its runtimes (libFuzzer, ASan, UBSan): the fuzz targets (fuzz/, make fuzz-smoke)
  clang libclang-rt-14-dev
  # python3: scripts/mutation_check.py
  python3
  # chromium: tests/apps/report_test.cc opens report/index.html in headless Chromium
  chromium
  # ffmpeg (and its ffprobe): `quadstep run --video` encodes H.264 through it; the video test
  ffmpeg
)

missing=()
for p in "${PACKAGES[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#PACKAGES[@]} packages present"
  exit 0
fi

SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
echo "install-deps: installing ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
