#!/usr/bin/env bash
# Installs the Debian 12 packages ftsim needs, and nothing when all are present.
# Idempotent: it asks dpkg which packages are missing and only then touches apt.
set -euo pipefail

packages=(
  # toolchain
  g++ cmake ninja-build pkg-config clang-format
  # libraries (find_package targets in CMakeLists.txt)
  libeigen3-dev
  libopencv-dev
  libboost-dev libboost-program-options-dev
  libyaml-cpp-dev
  libspdlog-dev
  libgtest-dev libgmock-dev
  libbenchmark-dev
  libhwy-dev
  libxxhash-dev
  libsqlite3-dev
  # campaigns over several hosts (mpirun … ftsim campaign)
  libopenmpi-dev openmpi-bin
  # reports/ figures
  python3 python3-matplotlib python3-numpy
  # the report's checks: a headless browser loads index.html (tests/report/),
  # python-markdown renders report.md; Liberation fonts for the screenshot
  chromium fonts-liberation python3-markdown
)

missing=()
for p in "${packages[@]}"; do
  status=$(dpkg-query -W -f='${Status}' "$p" 2>/dev/null || true)
  [[ "$status" == "install ok installed" ]] || missing+=("$p")
done

if ((${#missing[@]} == 0)); then
  echo "install-deps: all ${#packages[@]} packages present"
  exit 0
fi

echo "install-deps: installing ${#missing[@]} missing package(s): ${missing[*]}"
sudo_cmd=()
if [[ $(id -u) -ne 0 ]]; then sudo_cmd=(sudo); fi
export DEBIAN_FRONTEND=noninteractive
"${sudo_cmd[@]}" apt-get update -qq
"${sudo_cmd[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
echo "install-deps: done"
