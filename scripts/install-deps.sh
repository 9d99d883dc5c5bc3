#!/usr/bin/env bash
# Installs the Debian packages placekb builds, tests and demonstrates with.
# Idempotent: when every package is already installed, apt is not touched at all,
# so a warm machine (or CI on the developer's machine) pays nothing.
set -euo pipefail

PACKAGES=(
  build-essential cmake pkg-config
  libsqlite3-dev sqlite3
  libeigen3-dev
  swi-prolog-nox
  libfmt-dev
  catch2
  libsimdjson-dev
  libcli11-dev
  libraptor2-dev
  libcairo2-dev
  libxml2-dev
  python3 python3-sklearn python3-numpy python3-matplotlib
  libbenchmark-dev
)
# `install-deps.sh fuzz` adds clang and its libFuzzer/sanitizer runtime for make fuzz.
if [[ "${1:-}" == fuzz ]]; then
  PACKAGES+=(clang libclang-rt-14-dev)
fi
# `install-deps.sh ros` adds Debian's ROS 1 (roscpp, rospy, rosmaster, the message
# generators, geometry_msgs) for placekb-ros: make ros, make test-ros, bench/ros.sh.
if [[ "${1:-}" == ros ]]; then
  PACKAGES+=(python3-rospy python3-rosmaster python3-genpy python3-gencpp python3-genmsg
             libroscpp-dev ros-geometry-msgs python3-geometry-msgs libgeometry-msgs-dev
             ros-message-generation python3-roslaunch python3-rosservice rosout)
fi

missing=()
for p in "${PACKAGES[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  exit 0
fi

echo "placekb: installing missing packages: ${missing[*]}" >&2
SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
