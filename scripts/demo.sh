#!/usr/bin/env bash
# The main job on a shipped example, from a fresh Debian 12 machine: install
# what is missing, build pshield, validate the example, draw it, certify it
# (writing a safety certificate) and re-check the certificate.
# Usage: scripts/demo.sh [SCENARIO]   (default: examples/exp1-narrow-corridor.json)
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
cd "$root"
scenario=${1:-examples/exp1-narrow-corridor.json}

scripts/install-deps.sh
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release -DPSHIELD_BUILD_TESTS=OFF -DPSHIELD_BUILD_BENCH=OFF >/dev/null
cmake --build build --target pshield

build/cli/pshield validate "$scenario"
build/cli/pshield show "$scenario"
cert=${CERT:-build/$(basename "$scenario" .json).cert.json}
build/cli/pshield certify "$scenario" -o "$cert"
build/cli/pshield check-cert "$cert" "$scenario"
build/cli/pshield run "$scenario" --method ours --episodes 5 --seed 1
echo "certificate: $cert"
