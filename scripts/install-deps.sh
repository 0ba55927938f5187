#!/usr/bin/env bash
# Installs, with apt-get, whatever pshield needs that this Debian 12 machine
# lacks. Idempotent: packages already present are not touched, and when
# nothing is missing it does not call apt-get at all. librsvg2-dev and
# libcairo2-dev rasterise `pshield render -o x.png`, libgif-dev writes `-o x.gif`; chromium only runs the
# replay page's browser test (render.replay_chromium skips without it);
# python3-matplotlib draws `pshield experiment plot` (tools/plot_experiments.py);
# GNU parallel runs the jobs `pshield experiment sweep --emit-jobs` writes;
# pybind11-dev, python3-pybind11, python3-dev and python3-numpy build the Python
# module `import pshield` (python/), python3-pytest runs its tests.
set -euo pipefail

packages=(
  build-essential cmake ninja-build pkg-config git clang-format
  libcgal-dev libgmp-dev libmpfr-dev
  libsuitesparse-dev libgraphblas-dev
  libboost-graph-dev
  nlohmann-json3-dev
  libgtest-dev libgmock-dev librapidcheck-dev libbenchmark-dev
  libcli11-dev
  libssl-dev
  python3 python3-jsonschema python3-matplotlib
  python3-dev pybind11-dev python3-pybind11 python3-numpy python3-pytest
  parallel
  z3 libz3-dev spin
  librsvg2-dev libcairo2-dev libgif-dev
  chromium
)

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#packages[@]} packages present"
  exit 0
fi

echo "install-deps: installing ${missing[*]}"
sudo_cmd=()
if [ "$(id -u)" -ne 0 ]; then sudo_cmd=(sudo); fi
export DEBIAN_FRONTEND=noninteractive
"${sudo_cmd[@]}" apt-get update -qq
"${sudo_cmd[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}"
