#!/bin/bash
# cmake --install puts an importable package under PREFIX/lib/python3/dist-packages.
set -euo pipefail
build=$1
python=$2
prefix=$(mktemp -d)
trap 'rm -rf "$prefix"' EXIT
cmake --install "$build" --prefix "$prefix" >/dev/null
pkg="$prefix/lib/python3/dist-packages"
[ -f "$pkg/pshield/__init__.py" ] || { echo "FAIL: no $pkg/pshield/__init__.py"; exit 1; }
cd "$prefix"
PYTHONPATH="$pkg" "$python" -c "
import pshield, sys
assert pshield.__file__.startswith('$pkg'), pshield.__file__
print('installed', pshield.__version__, pshield.__file__)
"
