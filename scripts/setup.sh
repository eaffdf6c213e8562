#!/usr/bin/env bash
# Installs the Debian 12 packages Targetkit needs (as root), skipping apt-get update
# when everything is already present, then configures and builds in Release (all targets, or
# the targets given as arguments).
set -euo pipefail
PKGS=(g++ cmake make pkg-config libeigen3-dev liberfa-dev libyaml-cpp-dev nlohmann-json3-dev
      libcli11-dev libfmt-dev libgtest-dev libgmock-dev libbenchmark-dev libboost-dev
      coinor-libipopt-dev libopenmpi-dev openmpi-bin libssl-dev python3-matplotlib python3-numpy
      python3-jplephem)
missing=()
for p in "${PKGS[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]})); then
  echo "setup: installing ${missing[*]}" >&2
  export DEBIAN_FRONTEND=noninteractive
  SUDO=""; [ "$(id -u)" -ne 0 ] && SUDO="sudo"
  $SUDO apt-get update -qq
  $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cmake -S "$root" -B "$root/build" -DCMAKE_BUILD_TYPE=Release >/dev/null
# With arguments, only those targets (the README's first command builds the CLI alone and runs
# the flagship in minutes); without, everything: the libraries, the CLI, the tests, the benchmarks.
if (($# > 0)); then
  cmake --build "$root/build" -j"$(nproc)" --target "$@"
else
  cmake --build "$root/build" -j"$(nproc)"
fi
