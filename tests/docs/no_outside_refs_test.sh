#!/bin/bash
# The repository stands alone: scripts/check-no-outside-refs.py passes on the
# checkout and on a copy of its tracked files without git, and fails on
# copies with one injected reference to a file outside the repository.
set -u
src=$1
check="$src/scripts/check-no-outside-refs.py"
. "$(dirname "${BASH_SOURCE[0]}")/../lib/harness.sh"

python3 "$check" "$src" >"$tmp/out" || fail "the repository points outside itself: $(cat "$tmp/out")"

# A plain copy of the tracked files (no .git: the checker walks the folder).
mkdir "$tmp/copy"
(cd "$src" && git ls-files -z | xargs -0 tar cf - 2>/dev/null) | tar xf - -C "$tmp/copy"
[ -f "$tmp/copy/docs/semantics.md" ] || fail "could not copy the repository"
python3 "$check" "$tmp/copy" >"$tmp/out" || fail "the copy points outside itself: $(cat "$tmp/out")"

# mutant FILE TEXT EXPECTED: appends TEXT to FILE in the copy, expects the
# check to fail with EXPECTED, then restores the file. The references are
# assembled from pieces so that this script does not match itself.
mutant() {
  local file=$1 text=$2 expected=$3
  cp "$tmp/copy/$file" "$tmp/saved"
  printf '%s\n' "$text" >>"$tmp/copy/$file"
  if python3 "$check" "$tmp/copy" >"$tmp/out"; then
    fail "mutant in $file not caught: $text"
  elif ! grep -q "^$file:.*$expected" "$tmp/out"; then
    fail "mutant in $file: expected '$expected', got: $(cat "$tmp/out")"
  fi
  cp "$tmp/saved" "$tmp/copy/$file"
}
sh=shared
notes=SEMANTICS
mutant models/src/grid.cpp "// The grid of ../$sh/design/$notes.md." "points outside the repository"
mutant verify/src/promela.cpp "    line(0, \" * Semantics: $sh/design/$notes.md\");" "points outside the repository"
mutant scripts/test.sh "export PSHIELD_MAP_PATH=\$root/../$sh/data/movingai" "points outside the repository"
mutant models/include/pshield/models/world.hpp "// The joint world of $notes.md." "names $notes.md"
mutant docs/algorithms.md "See [the notes](../../$sh/design/x.md)." "links outside the repository"
mutant README.md "See [the map folder](data/nowhere/README.md)." "links to a missing file"
python3 "$check" "$tmp/copy" >"$tmp/out" || fail "the restored copy fails: $(cat "$tmp/out")"

echo "no-outside-refs tests: $failures failures"
[ "$failures" -eq 0 ]
