#!/usr/bin/env bash
# pshield --version names the version and the commit; the commit header is
# written by cmake/PshieldGitVersion.cmake, "unknown" outside a git
# checkout, rewritten only when the commit changes, and included by one
# translation unit only (so a commit rebuilds one file, not the tool).
# Usage: version_test.sh PSHIELD_BINARY SOURCE_DIR
set -u
bin=$1
src=$2
. "$(dirname "${BASH_SOURCE[0]}")/../lib/harness.sh"
script=$src/cmake/PshieldGitVersion.cmake

"$bin" --version >"$tmp/v" || fail "--version exits $?"
[ "$(wc -l <"$tmp/v")" -eq 2 ] || fail "--version is not two lines: $(cat "$tmp/v")"
grep -q '^pshield [0-9]\+\.[0-9]\+\.[0-9]\+$' "$tmp/v" || fail "--version first line: $(cat "$tmp/v")"
grep -q '^commit \([0-9a-f]\{40\}\( with local changes\)\?\|unknown (not built from a git checkout)\)$' "$tmp/v" ||
  fail "--version second line: $(cat "$tmp/v")"

# Not a checkout: unknown.
mkdir "$tmp/plain"
cmake -DSOURCE_DIR="$tmp/plain" -DOUTPUT="$tmp/plain.hpp" -P "$script" || fail "the script failed outside a checkout"
grep -q '#define PSHIELD_GIT_COMMIT "unknown"' "$tmp/plain.hpp" || fail "outside a checkout: $(cat "$tmp/plain.hpp")"

if command -v git >/dev/null; then
  # A checkout: its HEAD, and "modified" once a tracked file changes.
  repo=$tmp/repo
  git init -q "$repo" && echo a >"$repo/f" && git -C "$repo" add f &&
    git -C "$repo" -c user.name=t -c user.email=t@t commit -qm one || fail "git init"
  head=$(git -C "$repo" rev-parse HEAD)
  cmake -DSOURCE_DIR="$repo" -DOUTPUT="$tmp/g.hpp" -P "$script"
  grep -q "#define PSHIELD_GIT_COMMIT \"$head\"" "$tmp/g.hpp" || fail "checkout: $(cat "$tmp/g.hpp")"
  grep -q '#define PSHIELD_GIT_MODIFIED 0' "$tmp/g.hpp" || fail "a clean checkout reads as modified"
  # Unchanged commit: the file is not rewritten (its time stays).
  touch -d '2000-01-01' "$tmp/g.hpp"
  cmake -DSOURCE_DIR="$repo" -DOUTPUT="$tmp/g.hpp" -P "$script"
  [ "$(stat -c %Y "$tmp/g.hpp")" -eq "$(date -d '2000-01-01' +%s)" ] || fail "the header was rewritten for the same commit"
  echo b >"$repo/f"
  cmake -DSOURCE_DIR="$repo" -DOUTPUT="$tmp/g.hpp" -P "$script"
  grep -q '#define PSHIELD_GIT_MODIFIED 1' "$tmp/g.hpp" || fail "local changes not noticed"
  # A folder inside a checkout but not its top is not that checkout.
  mkdir "$repo/sub"
  cmake -DSOURCE_DIR="$repo/sub" -DOUTPUT="$tmp/s.hpp" -P "$script"
  grep -q '"unknown"' "$tmp/s.hpp" || fail "a folder inside another checkout took its commit"
fi

# One translation unit includes the header.
users=$(grep -rl 'pshield_git.hpp' "$src"/cli --include='*.cpp' --include='*.hpp' | wc -l)
[ "$users" -eq 1 ] || fail "$users files include pshield_git.hpp (want cli/version.cpp alone)"
echo "version: $failures failure(s)"
[ "$failures" -eq 0 ]
