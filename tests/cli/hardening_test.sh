#!/usr/bin/env bash
# Hostile inputs end to end: paths that are not regular files (devices,
# FIFOs, directories), files beyond the size limit, names with control
# characters, files whose content must not be echoed. Every run is under a
# timeout, so a regression that blocks on a FIFO or reads /dev/zero fails
# here instead of hanging the suite.
# Usage: hardening_test.sh PSHIELD_BINARY SOURCE_DIR
set -u
bin=$1
src=$2
. "$(dirname "${BASH_SOURCE[0]}")/../lib/harness.sh"

# AddressSanitizer reserves terabytes of address space for its shadow memory,
# so an ASan build cannot run under ulimit -v: there the address-space bound
# (and the out-of-memory case, which needs it) is left to the Release run of
# the same test; the timeouts still apply.
if ldd "$bin" 2>/dev/null | grep -q libasan; then asan=1; else asan=0; fi
vlimit() { [ "$asan" -eq 1 ] || ulimit -v "$1"; }

# run EXPECTED_RC ARGS...: pshield under a 20 s timeout and 4 GB of address
# space; stdout and stderr in $tmp/out and $tmp/err.
run() {
  local want=$1
  shift
  (vlimit 4000000 && exec timeout 20 "$bin" "$@") >"$tmp/out" 2>"$tmp/err" </dev/null
  local rc=$?
  if [ "$rc" -eq 124 ]; then
    fail "pshield $* timed out (blocked or unbounded)"
    return 1
  fi
  if [ "$rc" -ne "$want" ]; then
    fail "pshield $* exited $rc, expected $want; stderr: $(head -c 400 "$tmp/err")"
    return 1
  fi
  return 0
}

# expect_id RC ID ARGS...: exit RC, ID on stderr, and stderr one line
expect_id() {
  local want=$1 id=$2
  shift 2
  if run "$want" "$@"; then
    grep -qF "$id" "$tmp/err" || fail "pshield $*: stderr lacks $id: $(head -c 400 "$tmp/err")"
  fi
}

good=$src/tests/data/good/two_agents_see_each_other.json
mkfifo "$tmp/fifo.json" "$tmp/fifo.map" "$tmp/fifo.scen"
mkdir "$tmp/dir.json"
truncate -s 600M "$tmp/huge.json"
truncate -s 600M "$tmp/huge.map"
truncate -s 600M "$tmp/huge.scen"
cp "$src/examples/movingai/room-32-32-4-8.scen" "$src/data/movingai/room-32-32-4.map" "$tmp/"

# 1. Scenario files
for bad in /dev/zero "$tmp/fifo.json" "$tmp/dir.json"; do
  expect_id 2 pshield.io.E002 validate "$bad"
  expect_id 2 pshield.io.E002 certify "$bad" -o "$tmp/c.cert"
  expect_id 2 pshield.io.E002 check-cert "$src/tests/data/good/two_agents_see_each_other.json" "$bad"
  grep -qF "$bad" "$tmp/err" || fail "the error does not name $bad: $(cat "$tmp/err")"
done
expect_id 2 pshield.io.E001 validate "$tmp/huge.json"
grep -q 'limit' "$tmp/err" || fail "a too-large scenario: $(cat "$tmp/err")"

# 2. Map files (map.file), .scen files (agents_from) and floor plans (map.floorplan)
scen() { # scen NAME MAPFIELD -> writes $tmp/NAME.json naming the map
  printf '{"format": "pshield-scenario/1", "name": "x", "map": %s,\n "agents": [{"name": "a", "start": [0, 0], "goal": [0, 0]}]}\n' "$2" >"$tmp/$1.json"
}
from_scen() { # from_scen NAME SCENFILE
  printf '{"format": "pshield-scenario/1", "name": "x", "map": {"file": "room-32-32-4.map"},\n "agents_from": {"scen": "%s", "count": 2}}\n' "$2" >"$tmp/$1.json"
}
scen map_zero '{"file": "/dev/zero"}'
scen map_fifo '{"file": "fifo.map"}'
scen map_dir '{"file": "dir.json"}'
scen plan_zero '{"floorplan": "/dev/zero"}'
scen plan_fifo '{"floorplan": "fifo.json"}'
from_scen scen_zero /dev/zero
from_scen scen_fifo fifo.scen
for s in map_zero map_fifo map_dir plan_zero plan_fifo scen_zero scen_fifo; do
  expect_id 2 pshield.io.E002 validate "$tmp/$s.json"
done
scen map_huge '{"file": "huge.map"}'
scen plan_huge '{"floorplan": "huge.json"}'
from_scen scen_huge huge.scen
for s in map_huge plan_huge scen_huge; do
  expect_id 2 pshield.io.E001 validate "$tmp/$s.json"
done
from_scen scen_ok room-32-32-4-8.scen
run 0 validate "$tmp/scen_ok.json"

# 3. Floor plans, policies, traces and certificates named on the command line
for bad in /dev/zero "$tmp/fifo.json" "$tmp/dir.json"; do
  expect_id 2 pshield.io.E002 rasterize "$bad" -o "$tmp/r.map"
  expect_id 2 pshield.io.E002 run "$good" --method ours --policy "$bad" --episodes 1
  expect_id 2 pshield.io.E002 render "$good" --trace "$bad" -o "$tmp/r.svg"
  expect_id 2 pshield.io.E002 render "$good" --cert "$bad" -o "$tmp/r.svg"
  expect_id 2 pshield.io.E002 check-cert "$bad" "$good"
done
for cmd in "rasterize $tmp/huge.json -o $tmp/r.map" "run $good --method ours --policy $tmp/huge.json --episodes 1" \
  "render $good --trace $tmp/huge.json -o $tmp/r.svg" "check-cert $tmp/huge.json $good"; do
  # shellcheck disable=SC2086
  expect_id 2 pshield.io.E001 $cmd
done

# 4. No echo of file content: a map file that is something else entirely
printf 'root:$6$SECRETHASH:19000:0:99999:7:::\ndaemon:*:19000:0:99999:7:::\n' >"$tmp/shadow"
scen echo_map '{"file": "shadow"}'
expect_id 2 pshield.map.E005 validate "$tmp/echo_map.json"
grep -q 'SECRET\|root\|daemon' "$tmp/err" && fail "the map's content was echoed: $(cat "$tmp/err")"
expect_id 2 pshield.json.E001 check-cert "$tmp/shadow" "$good"
grep -q 'SECRET\|root\|daemon' "$tmp/err" && fail "the certificate's content was echoed: $(cat "$tmp/err")"
expect_id 2 pshield.json.E001 run "$good" --method ours --policy "$tmp/shadow" --episodes 1
grep -q 'SECRET\|root' "$tmp/err" && fail "the policy's content was echoed: $(cat "$tmp/err")"

# 5. Control characters: refused in names, escaped in everything printed
esc=$(printf '\033')
bel=$(printf '\007')
printf '{"format": "pshield-scenario/1", "name": "x", "map": {"rows": ["..."]},\n "agents": [{"name": "a\\u001b[31mred\\u0007", "start": [0, 0], "goal": [2, 0]}]}\n' >"$tmp/esc_agent.json"
printf '{"format": "pshield-scenario/1", "name": "x\\u001b]0;owned\\u0007", "map": {"rows": ["..."]},\n "agents": [{"name": "a", "start": [0, 0], "goal": [2, 0]}]}\n' >"$tmp/esc_name.json"
for s in esc_agent esc_name; do
  expect_id 2 pshield.scenario.E024 validate "$tmp/$s.json"
  grep -q "[$esc$bel]" "$tmp/err" && fail "$s: a raw control character reached stderr"
  expect_id 2 pshield.scenario.E024 render "$tmp/$s.json" -o "$tmp/$s.svg"
  [ -e "$tmp/$s.svg" ] && fail "$s: an SVG was written for a name with a control character"
done
# a file name with control characters, in errors and in "ok" lines
evil="$tmp/evil${esc}[2J${bel}.json"
cp "$good" "$evil"
run 0 validate "$evil" && grep -q "[$esc$bel]" "$tmp/out" && fail "a raw ESC/BEL in validate's ok line"
rm -f "$evil"
expect_id 2 pshield.io.E001 validate "$evil"
grep -q "[$esc$bel]" "$tmp/err" && fail "a raw ESC/BEL in the error for a missing file"
grep -qF '\x1b[2J\x07' "$tmp/err" || fail "the file name is not shown escaped: $(cat "$tmp/err")"

# 6. Exit codes: 3 for a limit hit or an inconclusive verdict, never 0 or 2
expect_id 3 pshield.verify.E001 certify "$good" --method exhaustive --max-states 10 -o "$tmp/l.cert" --performance-episodes 0
expect_id 3 pshield.verify.E001 export "$src"/examples/exp2-symmetric.json --format dot --max-states 100
# inconclusive (the compositional premises fail, no exhaustive fallback): exit 3
inc=$src/tests/data/good/blind_agents_two_apart_collide.json
run 3 certify "$inc" --method compositional -o "$tmp/inc.cert" --performance-episodes 0
grep -q '"verdict": "inconclusive"' "$tmp/inc.cert" || fail "not an inconclusive certificate"
# a right certificate that proves nothing is not success either
run 3 check-cert "$tmp/inc.cert" "$inc" && grep -q 'inconclusive' "$tmp/err" || fail "check-cert of an inconclusive certificate"
# out of memory in the exhaustive search (1.25 bytes for each of 1.5e10
# joint states, under 3 GB of address space), on 1 and on 2 threads: a clean
# pshield.verify.E001 and exit 3, never "terminate called" or a signal.
# (Workers that throw mid-search: tests/verify/exhaustive_test.cpp.)
for threads in 1 2; do
  [ "$asan" -eq 1 ] && break
  (ulimit -v 3000000 && exec timeout 60 "$bin" certify "$src"/examples/exp3-crowded-passage.json --method exhaustive \
    --threads $threads --max-states 100000000000 --performance-episodes 0 -o "$tmp/oom.cert") >"$tmp/out" 2>"$tmp/err"
  rc=$?
  [ "$rc" -eq 3 ] || fail "out of memory on $threads thread(s): exit $rc: $(head -c 300 "$tmp/err")"
  grep -q 'pshield.verify.E001' "$tmp/err" || fail "out of memory on $threads thread(s): no id: $(head -c 300 "$tmp/err")"
  grep -q 'terminate' "$tmp/err" && fail "terminate called on $threads thread(s)"
  [ "$(wc -l <"$tmp/err")" -le 1 ] || fail "out of memory: more than one line: $(head -c 300 "$tmp/err")"
done

# 7. Forged certificates: each edit of a genuine certificate exits 1
run 0 certify "$good" --method exhaustive --threads 2 -o "$tmp/genuine.cert" --performance-episodes 1
run 0 check-cert "$tmp/genuine.cert" "$good" || fail "the genuine certificate is refused: $(cat "$tmp/err")"
forge() { # forge NAME PYTHON-EXPRESSION-ON-c
  /usr/bin/python3 - "$tmp/genuine.cert" "$tmp/forged-$1.cert" "$2" <<'PY'
import json, sys
c = json.load(open(sys.argv[1]))
exec(sys.argv[3])
json.dump(c, open(sys.argv[2], "w"), indent=2)
PY
}
forge tool_version 'c["tool"]["version"] = "99.0.0"'
forge tool_name 'c["tool"]["name"] = "pshield-pro"'
forge tool_missing 'del c["tool"]'
forge tool_extra 'c["tool"]["signed"] = True'
forge threads 'c["stats"]["threads"] = 100000'
forge threads_zero 'c["stats"]["threads"] = 0'
forge max_states 'c["stats"]["max_states"] = -1'
forge max_states_text 'c["stats"]["max_states"] = "many"'
forge peak_memory 'c["stats"]["peak_memory_bytes"] = "lots"'
forge seconds 'c["stats"]["seconds"] = -3'
forge enumerated 'c["stats"]["enumerated_successors"] = 1.5'
forge assumed 'c["semantics"]["options"]["assumed_neighbour_model"] = "8-connected"'
forge rule 'c["semantics"]["options"]["rule"] = "precedence"'
forge parked 'c["semantics"]["options"]["parked"] = "mobile"'
forge on_done 'c["semantics"]["options"]["on_done"] = "vanish"'
forge corner 'c["semantics"]["options"]["diagonal_corner_cutting"] = True'
forge attempted 'c["semantics"]["options"]["attempted_unsafe_moves_are_violations"] = False'
forge extra_option 'c["semantics"]["options"]["lenient"] = True'
forge states 'c["stats"]["states"] += 1'
forge verdict 'c["verdict"] = "violated"'
forge performance 'c["performance"]["mean_return"] = 1e6'
for f in "$tmp"/forged-*.cert; do
  if run 1 check-cert "$f" "$good"; then
    [ -s "$tmp/err" ] || fail "$(basename "$f"): exit 1 but no problem named"
  fi
done
# a certificate for scenario A checked against B: one line, exit 1
other=$src/tests/data/good/two_agents_precedence.json
if run 1 check-cert "$tmp/genuine.cert" "$other"; then
  [ "$(wc -l <"$tmp/err")" -eq 1 ] || fail "another scenario: more than one line: $(cat "$tmp/err")"
  grep -q 'this certificate is for scenario "two-agents-see-each-other" (digest [0-9a-f]\{64\}), not "' "$tmp/err" ||
    fail "another scenario: $(cat "$tmp/err")"
fi

# Limits the library meets without knowing the file (a search's state budget,
# tabular pretraining's 16 coins) are reported against the scenario the
# command was given, never as <input>.
if expect_id 3 pshield.verify.E001 export "$good" --format dot --max-states 2 -o "$tmp/g.dot"; then
  grep -qF "$good: the joint graph exceeds 2 states" "$tmp/err" || fail "export budget: no file: $(cat "$tmp/err")"
fi
python3 - "$tmp/coins17.json" <<'PY'
import json, sys
coins = [{"at": [x, 0], "color": "red"} for x in range(1, 19)]
json.dump({"format": "pshield-scenario/1", "name": "many-coins", "map": {"rows": ["." * 20] * 3},
           "agents": [{"name": "a", "start": [0, 2], "coins": "red"}], "coins": coins}, open(sys.argv[1], "w"))
PY
if expect_id 2 pshield.scenario.E005 run "$tmp/coins17.json" --episodes 1; then
  grep -qF "$tmp/coins17.json: agent \"a\" has more than 16 coins" "$tmp/err" || fail "17 coins: no file: $(cat "$tmp/err")"
  grep -qF "<input>" "$tmp/err" && fail "17 coins: <input> in $(cat "$tmp/err")"
fi

echo "$failures failure(s)"
[ "$failures" -eq 0 ]
