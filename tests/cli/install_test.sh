#!/usr/bin/env bash
# cmake --install into a temporary prefix, then the installed tool: its
# version, man page, bash completion, schemas and examples; and cpack's .deb.
# Usage: install_test.sh BUILD_DIR
set -u
build=$1
. "$(dirname "${BASH_SOURCE[0]}")/../lib/harness.sh"

prefix=$tmp/prefix
cmake --install "$build" --prefix "$prefix" >"$tmp/install.log" 2>&1 || { cat "$tmp/install.log"; echo "FAIL: cmake --install"; exit 1; }
bin=$prefix/bin/pshield
share=$prefix/share/pshield
[ -x "$bin" ] || { echo "FAIL: no bin/pshield under the prefix"; exit 1; }

"$bin" --version >"$tmp/v" 2>&1 || fail "installed --version exits $?"
grep -q '^pshield [0-9]\+\.[0-9]\+\.[0-9]\+$' "$tmp/v" || fail "installed --version: $(cat "$tmp/v")"
grep -q '^commit \([0-9a-f]\{40\}\( with local changes\)\?\|unknown (not built from a git checkout)\)$' "$tmp/v" ||
  fail "installed --version names no commit: $(cat "$tmp/v")"

man=$prefix/share/man/man1/pshield.1
[ -s "$man" ] || fail "no share/man/man1/pshield.1"
head -1 "$man" | grep -q '^\.TH PSHIELD 1 ' || fail "pshield.1 does not start with .TH"
for sub in validate certify check-cert explain run render "experiment sweep"; do
  grep -q "^\.SS \"\?$sub\"\?$" "$man" || fail "pshield.1 has no section for $sub"
done
grep -q -- '--performance-episodes' "$man" || fail "pshield.1 lacks certify's options"
if command -v groff >/dev/null; then
  warnings=$(groff -man -Tutf8 -ww -z "$man" 2>&1)
  [ -z "$warnings" ] || fail "groff warns about pshield.1: $(echo "$warnings" | head -3)"
fi

completion=$prefix/share/bash-completion/completions/pshield
[ -s "$completion" ] || fail "no bash completion"
complete_words() { # complete_words WORD...: what TAB offers after them
  bash -c 'source "$1"; shift; COMP_WORDS=("$@"); COMP_CWORD=$(($# - 1)); _pshield; printf "%s\n" "${COMPREPLY[@]}"' \
    _ "$completion" "$@"
}
complete_words pshield cert | grep -qx certify || fail "completion: 'pshield cert' does not offer certify"
complete_words pshield certify --met | grep -qx -- --method || fail "completion: 'certify --met' does not offer --method"
complete_words pshield experiment sw | grep -qx sweep || fail "completion: 'experiment sw' does not offer sweep"
complete_words pshield experiment sweep --va | grep -qx -- --vary || fail "completion: 'experiment sweep --va'"
[ -z "$(complete_words pshield certify --no-such-opt)" ] || fail "completion offers an option certify lacks"
[ -z "$(complete_words pshield certfy)" ] || fail "completion offers a subcommand for a typo"

for s in scenario certificate; do
  python3 -c 'import json,sys; json.load(open(sys.argv[1]))' "$share/schemas/$s.schema.json" 2>/dev/null ||
    fail "no schema $s under share/pshield/schemas"
done
cd "$tmp" || exit 1
"$bin" validate "$share"/examples/exp1-narrow-corridor.json >/dev/null || fail "installed validate of an installed example"
PSHIELD_MAP_PATH=$share/data/movingai "$bin" validate "$share"/examples/movingai/room-32-32-4-8.json >/dev/null ||
  fail "installed example with a MovingAI map"
"$bin" certify "$share"/examples/exp1-narrow-corridor.json -o "$tmp/x.cert" --quiet || fail "installed certify exits $?"
"$bin" check-cert "$tmp/x.cert" "$share"/examples/exp1-narrow-corridor.json >/dev/null || fail "installed check-cert"
"$bin" explain "$tmp/x.cert" | grep -q '^CERTIFIED' || fail "installed explain"

# The Debian package holds the same files.
if command -v cpack >/dev/null && command -v dpkg-deb >/dev/null; then
  if (cd "$build" && cpack -G DEB -B "$tmp/pkg") >"$tmp/cpack.log" 2>&1; then
    deb=$(ls "$tmp"/pkg/*.deb 2>/dev/null | head -1)
    if [ -z "$deb" ]; then
      fail "cpack wrote no .deb"
    else
      dpkg-deb -c "$deb" >"$tmp/contents"
      for f in ./usr/bin/pshield ./usr/share/man/man1/pshield.1 ./usr/share/bash-completion/completions/pshield \
        ./usr/share/pshield/schemas/certificate.schema.json ./usr/share/pshield/examples/exp1-narrow-corridor.json; do
        grep -q " $f\$" "$tmp/contents" || fail "the .deb lacks $f"
      done
      dpkg-deb -f "$deb" Depends | grep -q 'libc6' || fail "the .deb declares no library dependencies"
    fi
  else
    fail "cpack -G DEB: $(tail -5 "$tmp/cpack.log")"
  fi
fi
echo "install: $failures failure(s)"
[ "$failures" -eq 0 ]
