#!/bin/bash
# Runs every ```sh and then every ```python block of docs/python.md, as
# written, from a scratch copy of the repository's layout whose build/ holds
# the built CLI and Python package, with `python3` on PATH being the
# interpreter the module was built for. The python blocks run in order in
# one interpreter, the way a reader pastes them.
set -euo pipefail
pshield=$1
pkg=$2
python=$3
src=$4
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
mkdir -p "$work/repo/build/cli" "$work/bin"
ln -s "$pshield" "$work/repo/build/cli/pshield"
ln -s "$pkg" "$work/repo/build/python"
for d in examples tests data docs; do ln -s "$src/$d" "$work/repo/$d"; done
ln -s "$python" "$work/bin/python3"
# The build commands of the page: the build tree exists already, so the
# configure and build lines are checked to be there and skipped; the rest run.
awk '/^```sh$/{on=1; next} /^```$/{on=0; next} on' "$src/docs/python.md" >"$work/all.sh"
grep -q '^cmake --build build --target _pshield$' "$work/all.sh" || { echo "FAIL: the build command is missing"; exit 1; }
{
  echo 'set -euo pipefail'
  grep -v '^cmake ' "$work/all.sh"
} >"$work/page.sh"
awk '/^```python$/{on=1; next} /^```$/{on=0; next} on' "$src/docs/python.md" >"$work/page.py"
[ "$(grep -c . "$work/page.py")" -gt 20 ] || { echo "FAIL: found no python blocks in docs/python.md"; exit 1; }
cd "$work/repo"
export PATH="$work/bin:$PATH"
unset PYTHONPATH
out=$(bash "$work/page.sh" 2>&1) || { echo "FAIL: a shell command failed:"; echo "$out"; exit 1; }
echo "$out"
[ -n "$out" ] || { echo "FAIL: import printed no version"; exit 1; }
out=$(PYTHONPATH=build/python python3 "$work/page.py" 2>&1) || {
  echo "FAIL: the python blocks failed:"
  echo "$out"
  exit 1
}
echo "$out"
# What the page says the snippets print.
grep -q '^certified ' <<<"$out" || { echo "FAIL: the corridor was not certified"; exit 1; }
grep -q '^\[False False\] \[0 0\]$' <<<"$out" || { echo "FAIL: the shield line differs from the page"; exit 1; }
grep -q '^pshield.scenario.E012 .*agent_on_wall.json /agents/0/start$' <<<"$out" || {
  echo "FAIL: the error line differs from the page"
  exit 1
}
echo "docs/python.md: every command and snippet ran"
