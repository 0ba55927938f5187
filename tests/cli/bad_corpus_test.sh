#!/usr/bin/env bash
# Every file under tests/data/bad, fed to the subcommand that reads its kind,
# under 4 GB of address space and a 20 s timeout: exit 2 (or 1 for a forged
# certificate, whose name starts with "forged_") with an error id on stderr,
# never a signal, a timeout or an internal error.
#   *.json (top level)  a scenario: pshield validate
#   maps/*.map          pshield scen-gen
#   maps/*.scen         read through the scenarios above that name them
#   scen/*.scen         a scenario with an inline 4 x 2 map and agents_from (count 2)
#   policies/*.json     pshield run GOOD --policy
#   traces/*.json       pshield render GOOD --trace
#   certificates/*      pshield check-cert CERT GOOD, and pshield explain CERT
#   floorplans/*.json   pshield rasterize
# Usage: bad_corpus_test.sh PSHIELD_BINARY SOURCE_DIR
set -u
bin=${1}
src=$2
bad=$src/tests/data/bad
good=$src/tests/data/good/two_agents_see_each_other.json
. "$(dirname "${BASH_SOURCE[0]}")/../lib/harness.sh"
count=0
# AddressSanitizer reserves terabytes of address space for its shadow memory,
# so an ASan build cannot run under ulimit -v: there the address-space bound
# is left to the Release run of the same test (timeouts still apply).
if ldd "$bin" 2>/dev/null | grep -q libasan; then asan=1; else asan=0; fi
vlimit() { [ "$asan" -eq 1 ] || ulimit -v "$1"; }

check() { # check FILE EXPECTED_RC ARGS...
  local file=$1 want=$2
  shift 2
  count=$((count + 1))
  (vlimit 4000000 && exec timeout 20 "$bin" "$@") >"$tmp/out" 2>"$tmp/err" </dev/null
  local rc=$?
  local name=${file#"$bad"/}
  if [ "$rc" -eq 124 ]; then
    fail "$name: timed out"
  elif [ "$rc" -gt 4 ]; then
    fail "$name: exit $rc (a signal?): $(head -c 300 "$tmp/err")"
  elif [ "$rc" -ne "$want" ]; then
    fail "$name: exit $rc, expected $want: $(head -c 300 "$tmp/err")"
  elif ! grep -q 'pshield\.[a-z]*\.E[0-9][0-9][0-9]' "$tmp/err" && [ "$want" -eq 2 ]; then
    fail "$name: no error id on stderr: $(head -c 300 "$tmp/err")"
  elif [ "$want" -eq 1 ] && [ ! -s "$tmp/err" ]; then
    fail "$name: exit 1 but no problem named"
  fi
  # No message quotes the file at length (the *_long_* files).
  if awk 'length > 1024 { found = 1 } END { exit !found }' "$tmp/err"; then
    fail "$name: a line of more than 1024 bytes on stderr (the input echoed?)"
  fi
  if grep -q 'terminate called\|Sanitizer\|runtime error:' "$tmp/err"; then
    fail "$name: $(grep -m1 'terminate called\|Sanitizer\|runtime error:' "$tmp/err")"
  fi
}

shopt -s nullglob
for f in "$bad"/*.json; do check "$f" 2 validate "$f"; done
for f in "$bad"/maps/*.map; do check "$f" 2 scen-gen "$f" -n 1 --seed 1 -o "$tmp/x.scen"; done
for f in "$bad"/maps/*.scen; do
  count=$((count + 1))
  grep -qF "maps/$(basename "$f")" "$bad"/*.json || fail "maps/$(basename "$f"): no scenario names it"
done
for f in "$bad"/scen/*.scen; do
  printf '{"format": "pshield-scenario/1", "name": "w", "map": {"rows": ["....", "...."]},\n "agents_from": {"scen": "%s", "count": 2}}\n' "$f" >"$tmp/wrap.json"
  check "$f" 2 validate "$tmp/wrap.json"
done
for f in "$bad"/policies/*.json; do check "$f" 2 run "$good" --method ours --policy "$f" --episodes 1; done
for f in "$bad"/traces/*.json; do check "$f" 2 render "$good" --trace "$f" -o "$tmp/x.svg"; done
for f in "$bad"/certificates/*; do
  case $(basename "$f") in
    forged_*) check "$f" 1 check-cert "$f" "$good" ;;
    *) check "$f" 2 check-cert "$f" "$good" ;;
  esac
done
for f in "$bad"/floorplans/*.json; do check "$f" 2 rasterize "$f" -o "$tmp/x.map"; done
# pshield explain validates a certificate alone: every malformed one is bad
# input (exit 2, an id); a forged one is well-formed enough to describe, or
# refused with an id, never a crash (check-cert, above, refutes its claims).
explained=0
for f in "$bad"/certificates/*; do
  case $(basename "$f") in
    forged_*)
      (vlimit 4000000 && exec timeout 20 "$bin" explain "$f") >"$tmp/out" 2>"$tmp/err" </dev/null
      rc=$?
      [ "$rc" -le 3 ] || fail "explain $(basename "$f"): exit $rc: $(head -c 300 "$tmp/err")"
      [ "$rc" -ne 2 ] || grep -q 'pshield\.cert\.E001' "$tmp/err" || fail "explain $(basename "$f"): exit 2 without an id"
      ;;
    *) check "$f" 2 explain "$f" && explained=$((explained + 1)) ;;
  esac
done
count=$((count - explained))

files=$(find "$bad" -type f ! -name '*.tsv' ! -name '*.md' ! -name '*.py' | wc -l)
[ "$count" -eq "$files" ] || fail "ran $count files, the corpus has $files (a file in no known folder?)"
[ "$count" -ge 150 ] || fail "only $count bad inputs (want >= 150)"
echo "$count bad inputs, $failures failure(s)"
[ "$failures" -eq 0 ]
