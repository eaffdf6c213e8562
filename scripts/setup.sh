#!/usr/bin/env bash
# Installs the Debian 12 packages Targetkit needs (as root), skipping apt-get update
# when everything is already present, then configures and builds in Release (all targets, or
# the targets given as arguments). When the Python module was built (targetkit_python, part of
# "everything"), installs it for Debian's /usr/bin/python3 (docs/python.md).
set -euo pipefail
PKGS=(g++ cmake make pkg-config libeigen3-dev liberfa-dev libyaml-cpp-dev nlohmann-json3-dev
      libcli11-dev libfmt-dev libgtest-dev libgmock-dev libbenchmark-dev libboost-dev
      coinor-libipopt-dev libopenmpi-dev openmpi-bin libssl-dev python3-matplotlib python3-numpy
      python3-jplephem pybind11-dev python3-pybind11 python3-dev python3-pytest)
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
# The Python module: build/python/targetkit/ into the first site directory of Debian's
# interpreter (/usr/local/lib/python3.11/dist-packages on Debian 12), so that
# `/usr/bin/python3 -c "import targetkit"` works without PYTHONPATH. TARGETKIT_PYTHON_SITE
# names another directory (e.g. for a try without root).
pydir="$root/build/python/targetkit"
if compgen -G "$pydir/_core*.so" >/dev/null; then
  site="${TARGETKIT_PYTHON_SITE:-$(/usr/bin/python3 -c 'import site; print(site.getsitepackages()[0])')}"
  if [ -n "${TARGETKIT_PYTHON_SITE:-}" ] || [ "$(id -u)" -eq 0 ]; then
    mkdir -p "$site/targetkit"
    rm -f "$site/targetkit/"_core*.so
    cp "$pydir"/*.py "$pydir"/_core*.so "$site/targetkit/"
    echo "setup: installed the Python module targetkit in $site/targetkit" >&2
  else
    echo "setup: not root: the Python module stays in $root/build/python (PYTHONPATH=$root/build/python)" >&2
  fi
fi
