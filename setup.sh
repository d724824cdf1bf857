#!/usr/bin/env bash
# Installs texgraph's build dependencies (Debian 12 packages) and builds into build/.
# Usage: ./setup.sh [extra CMake arguments, e.g. -DTEXGRAPH_WERROR=ON]
set -euo pipefail
cd "$(dirname "$0")"

packages=(
  cmake g++ ninja-build pkg-config ccache
  libopenimageio-dev openimageio-tools libopenexr-dev libimath-dev
  libopenvdb-dev libboost-iostreams-dev libtbb-dev libglm-dev
  nlohmann-json3-dev libcli11-dev libtinyobjloader-dev
  libgtest-dev libgmock-dev libbenchmark-dev libhwy-dev libnoise-dev dpkg-dev libsquish-dev
  libcpp-httplib-dev
  libegl-dev libgl-dev libegl-mesa0 libgl1-mesa-dri
)

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "setup.sh: installing ${missing[*]}"
  sudo=""
  [ "$(id -u)" -ne 0 ] && sudo="sudo"
  $sudo apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi

cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release "$@"
cmake --build build --parallel "$(nproc)"
echo "setup.sh: built build/texgraph"
