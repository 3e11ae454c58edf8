#!/usr/bin/env bash
# Installs mdle's build dependencies from Debian 12's packages (run as root).
set -euo pipefail
packages=(cmake g++ make pkg-config
  libcgal-dev libgmp-dev libmpfr-dev libeigen3-dev coinor-libipopt-dev
  libnlopt-cxx-dev nlohmann-json3-dev libcli11-dev libgtest-dev libbenchmark-dev libboost-dev
  python3-dev pybind11-dev python3-numpy python3-pytest python3-distributed python3-pandas
  python3-matplotlib)
if [ "${MDLE_PEERS:-0}" = 1 ]; then
  packages+=(libompl-dev libboost-filesystem-dev libboost-serialization-dev)
fi
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -qq
  apt-get install -y --no-install-recommends "${missing[@]}"
fi
