#!/usr/bin/env bash
# End-to-end tests of the pshield executable: exit codes, error ids, output
# modes. Usage: cli_test.sh PSHIELD_BINARY SOURCE_DIR
set -u
bin=$1
src=$2
. "$(dirname "${BASH_SOURCE[0]}")/../lib/harness.sh"

py=/usr/bin/python3
[ -x "$py" ] || py=$(command -v python3)


# run EXPECTED_RC ARGS...: runs pshield, keeps stdout/stderr in $tmp/out, $tmp/err
run() {
  local want=$1
  shift
  "$bin" "$@" >"$tmp/out" 2>"$tmp/err"
  local rc=$?
  if [ "$rc" -ne "$want" ]; then
    fail "pshield $* exited $rc, expected $want; stderr: $(head -c 400 "$tmp/err")"
    return 1
  fi
  return 0
}

# --version and --help everywhere
run 0 --version && grep -q '^pshield [0-9]\+\.[0-9]\+\.[0-9]\+$' "$tmp/out" || fail "--version output: $(cat "$tmp/out")"
run 0 --help && grep -q 'validate' "$tmp/out" || fail "--help lists no subcommands"
for sub in validate show scen-gen certify check-cert explain export run train render rasterize optimal; do
  run 0 "$sub" --help && grep -qi 'usage' "$tmp/out" || fail "$sub --help prints no usage"
done
run 2 no-such-command && grep -q '^pshield.cli.E001: unknown subcommand "no-such-command" (pshield --help' "$tmp/err" ||
  fail "an unknown subcommand: $(cat "$tmp/err")"
# a typo gets the nearest subcommand, by edit distance; nothing far is suggested
run 2 certfy x && grep -q '^pshield.cli.E001: unknown subcommand "certfy"; did you mean "certify"?' "$tmp/err" ||
  fail "certfy: $(cat "$tmp/err")"
run 2 chek-cert a b && grep -q 'did you mean "check-cert"?' "$tmp/err" || fail "chek-cert: $(cat "$tmp/err")"
run 2 expain a && grep -q 'did you mean "explain"?' "$tmp/err" || fail "expain: $(cat "$tmp/err")"
run 2 xyzzy && grep -q 'did you mean' "$tmp/err" && fail "xyzzy is near no subcommand: $(cat "$tmp/err")"
run 2 "$(printf 'cert\033[31mify')" && grep -q $'\033' "$tmp/err" && fail "a control character echoed raw"
run 2 --no-such-option
run 2

# validate: good files
run 0 validate "$src"/examples/exp1-narrow-corridor.json "$src"/examples/exp2-symmetric.json \
  "$src"/examples/exp3-crowded-passage.json && grep -c '^ok ' "$tmp/out" | grep -qx 3 || fail "validate prints one ok per file"
run 0 validate --quiet "$src"/examples/exp1-narrow-corridor.json && [ ! -s "$tmp/out" ] || fail "--quiet still prints"

# validate: every bad input gets exit 2 and its id
count=0
while IFS=$'\t' read -r file id where; do
  case "$file" in '#'*|'') continue ;; esac
  count=$((count + 1))
  if run 2 validate "$src/tests/data/bad/$file"; then
    grep -qF "$id" "$tmp/err" || fail "$file: stderr lacks $id: $(cat "$tmp/err")"
    grep -qF "$where" "$tmp/err" || fail "$file: stderr lacks location $where: $(cat "$tmp/err")"
  fi
done <"$src/tests/data/bad/manifest.tsv"
[ "$count" -ge 25 ] || fail "only $count bad inputs"

# a missing file is bad input with an id, not a crash
run 2 validate "$tmp/does-not-exist.json" && grep -q 'pshield.io.E001' "$tmp/err" || fail "missing file: $(cat "$tmp/err")"
# one bad file among good ones fails the run
run 2 validate "$src"/examples/exp1-narrow-corridor.json "$src"/tests/data/bad/agent_on_wall.json

# validate --json: one object, one entry per file, machine-readable error
run 2 validate --json "$src"/examples/exp1-narrow-corridor.json "$src"/tests/data/bad/agent_on_wall.json
"$py" - "$tmp/out" <<'PY' || fail "validate --json output"
import json, sys
r = json.load(open(sys.argv[1]))
assert [f["valid"] for f in r["files"]] == [True, False], r
e = r["files"][1]["error"]
assert e["id"] == "pshield.scenario.E012" and e["pointer"] == "/agents/0/start", e
PY

# show: plain when piped, colour on request, agents where the file says
run 0 show "$src"/examples/exp1-narrow-corridor.json
if grep -q $'\x1b' "$tmp/out"; then fail "show writes ANSI codes into a pipe"; fi
sed -n 3p "$tmp/out" | grep -qx '#A..#...#' || fail "show: row 1 is $(sed -n 3p "$tmp/out")"
run 0 show --color always "$src"/examples/exp1-narrow-corridor.json && grep -q $'\x1b\\[' "$tmp/out" || fail "show --color always has no colour"
run 2 show "$src"/tests/data/bad/goal_unreachable.json && grep -q 'pshield.scenario.E015' "$tmp/err" || fail "show of a bad file"

# certify: exit 0 certified, 1 violated (the certificate holds the trace), 2 bad input, 3 limits
run 0 certify "$src"/examples/exp1-narrow-corridor.json -o "$tmp/exp1.cert" --quiet
"$py" - "$tmp/exp1.cert" <<'PY' || fail "certify: certificate content"
import json, sys
c = json.load(open(sys.argv[1]))
assert c["format"] == "pshield-certificate/1" and c["verdict"] == "certified", c["verdict"]
assert len(c["scenario"]["sha256"]) == 64 and c["semantics"]["id"] == "pshield/1"
PY
run 0 check-cert "$tmp/exp1.cert" "$src"/examples/exp1-narrow-corridor.json
# the performance evidence: Ours reaches both goals; an edited figure is caught
"$py" - "$tmp/exp1.cert" "$tmp/perf-edited.cert" <<'PY' || fail "certify: no performance evidence"
import json, sys
c = json.load(open(sys.argv[1]))
p = c["performance"]
assert p["method"] == "ours" and len(p["episodes"]) == 3 and p["collisions"] == 0 and p["mean_success"] == 1.0, p
p["episodes"][1]["steps"] += 1
json.dump(c, open(sys.argv[2], "w"))
PY
run 1 check-cert "$tmp/perf-edited.cert" "$src"/examples/exp1-narrow-corridor.json && grep -q 'performance evidence' "$tmp/err" ||
  fail "check-cert accepted edited performance evidence: $(cat "$tmp/err")"
bad="$src/tests/data/good/blind_agents_two_apart_collide.json"
run 1 certify "$bad" -o "$tmp/bad.cert" --quiet
"$py" - "$tmp/bad.cert" <<'PY' || fail "certify: counterexample content"
import json, sys
c = json.load(open(sys.argv[1]))
assert c["verdict"] == "violated"
steps = c["counterexample"]["steps"]
assert steps[0]["positions"] == [[1, 1], [3, 1]] and steps[0]["actions"] == ["right", "left"], steps
assert c["counterexample"]["violation"]["kind"] == "vertex_conflict"
PY
run 0 check-cert "$tmp/bad.cert" "$bad"
# without -o the certificate goes to stdout
run 1 certify "$bad" --quiet && "$py" -c 'import json,sys; json.load(open(sys.argv[1]))' "$tmp/out" || fail "certify to stdout"
# certify for people: verdict, property, method and why, states and
# transitions, time, memory, and a violation's counterexample step by step
run 1 certify "$bad" -o "$tmp/bad2.cert"
for want in '^VIOLATED: in scenario "blind-agents-two-apart-collide"' '^  property  ' 'no_vertex_conflict: no two agents' \
  '^  method  *exhaustive: auto tried the compositional check first; it was inconclusive' \
  '1 state and 4 transitions' '^  cost  *[0-9.]* [mun]*s, peak memory [0-9.]* [KMG]iB$' '^    step 0: a \[1, 1\], b \[3, 1\]$' \
  '^      a proposes right; b proposes left$' '^      -> breaks no_vertex_conflict at \[2, 1\]: agents "a" and "b" are both on \[2, 1\]$' \
  'shield rule  *paper' 'finished  *an agent that is done stays (on_done stay) and forbids only its cell (parked static)' \
  'agents  *2 agents, 4-connected, sensing range 1 (a, b)'; do
  grep -q -- "$want" "$tmp/out" || fail "certify output lacks /$want/: $(cat "$tmp/out")"
done
grep -q '1 states\|1 transitions\|e-0[0-9]' "$tmp/out" && fail "certify output: plural or exponent noise: $(cat "$tmp/out")"
run 0 certify "$src"/examples/exp1-narrow-corridor.json --method exhaustive --performance-episodes 0 -o "$tmp/e1.cert"
grep -q '1,806 states and 26,000 transitions' "$tmp/out" && grep -q 'method  *exhaustive: asked for (--method exhaustive)' "$tmp/out" ||
  fail "certify exhaustive output: $(cat "$tmp/out")"
run 0 certify "$src"/examples/exp2-symmetric.json --performance-episodes 0 -o "$tmp/e2.cert"
grep -q 'compositional: auto tries the compositional check first, and its premises held' "$tmp/out" ||
  fail "certify: auto does not say why compositional: $(cat "$tmp/out")"
# the certificate's reals carry no float noise
"$py" "$src"/tests/lib/float_noise.py "$tmp/exp1.cert" || fail "certificate reals with float noise"
# on a terminal, the exhaustive check draws a bar over the index space (script gives a pseudo-terminal)
if command -v script >/dev/null; then
  script -qec "'$bin' certify '$src/examples/exp1-narrow-corridor.json' --method exhaustive --performance-episodes 0 -o '$tmp/tty.cert'" /dev/null >"$tmp/tty" 2>&1
  tr '\r' '\n' <"$tmp/tty" | grep -q 'certify: level 0, frontier 1, \[\.*\] 1/1,849 states, [0-9,.]* states/s' ||
    fail "certify on a terminal draws no bar over the index space: $(tr '\r' '\n' <"$tmp/tty" | head -3)"
fi
# explain: any certificate in plain words, exit by its verdict; bad input exit 2 with an id, never echoed
run 1 explain "$tmp/bad.cert" && grep -q '^VIOLATED' "$tmp/out" && grep -q -- '-> breaks no_vertex_conflict' "$tmp/out" ||
  fail "explain of a violated certificate: $(cat "$tmp/out")"
run 0 explain "$tmp/exp1.cert" && grep -q '^CERTIFIED' "$tmp/out" && grep -q 'performance  *3 seeded episodes of ours' "$tmp/out" ||
  fail "explain of a certified certificate: $(cat "$tmp/out")"
run 0 explain "$tmp/e1.cert" && grep -q "agents  *each agent's declared motion model" "$tmp/out" ||
  fail "explain: no motion assumption: $(cat "$tmp/out")"
run 3 certify "$bad" --method compositional --performance-episodes 0 -o "$tmp/inc.cert" --quiet
run 3 explain "$tmp/inc.cert" && grep -q '^INCONCLUSIVE: nothing was proved' "$tmp/out" && grep -q 'to decide' "$tmp/out" ||
  fail "explain of an inconclusive certificate: $(cat "$tmp/out")"
run 1 explain "$tmp/bad.cert" --json
"$py" - "$tmp/out" <<'PY' || fail "explain --json"
import json, sys
r = json.load(open(sys.argv[1]))
assert r["verdict"] == "violated" and r["method"] == "exhaustive" and r["violation"]["kind"] == "vertex_conflict", r
assert r["assumptions"]["rule"] == "paper" and r["stats"]["states"] == 1, r
PY
run 0 explain "$tmp/e2.cert" --quiet && [ ! -s "$tmp/out" ] || fail "explain --quiet prints"
"$py" - "$tmp/e1.cert" "$tmp/secret.cert" <<'PY'
import json, sys
c = json.load(open(sys.argv[1]))
c["stats"]["states"] = "SECRET-CONTENT-\u001b[31m"
json.dump(c, open(sys.argv[2], "w"))
PY
run 2 explain "$tmp/secret.cert" && grep -q '^pshield.cert.E001: .*secret.cert: /stats/states: expected an integer' "$tmp/err" ||
  fail "explain: a malformed field: $(cat "$tmp/err")"
grep -q 'SECRET' "$tmp/err" "$tmp/out" && fail "explain echoed the file's content"
echo '[1, 2]' >"$tmp/junk.cert"
run 2 explain "$tmp/junk.cert" && grep -q 'pshield.cert.E001' "$tmp/err" || fail "explain: a JSON array"
run 2 explain "$tmp" && grep -q 'pshield.io.E002' "$tmp/err" || fail "explain: a directory"
run 2 explain "$tmp/no-such.cert" && grep -q 'pshield.io.E001' "$tmp/err" || fail "explain: a missing file"
run 2 explain
# a tampered certificate, or one for another scenario, is rejected with exit 1
sed 's/"verdict": "violated"/"verdict": "certified"/' "$tmp/bad.cert" >"$tmp/tampered.cert"
run 1 check-cert "$tmp/tampered.cert" "$bad"
run 1 check-cert "$tmp/exp1.cert" "$src"/examples/exp2-symmetric.json && grep -q 'digest' "$tmp/err" || fail "stale certificate not named"
# a malformed certificate is bad input
echo '[1, 2]' >"$tmp/junk.cert"
run 2 check-cert "$tmp/junk.cert" "$bad" && grep -q 'pshield.cert.E001' "$tmp/err" || fail "malformed certificate id"
# the state budget: exit 3 with advice, never an out-of-memory kill
run 3 certify "$src"/examples/exp2-symmetric.json --method exhaustive --max-states 1000 && grep -q 'pshield.verify.E001' "$tmp/err" || fail "budget id"
grep -q 'compositional' "$tmp/err" || fail "budget message gives no advice"
# auto falls back to the compositional proof when the joint space is too big
run 0 certify "$src"/examples/exp3-crowded-passage.json --quiet -o "$tmp/exp3.cert"
grep -q '"method": "compositional"' "$tmp/exp3.cert" || fail "exp3 was not certified compositionally"
run 0 check-cert "$tmp/exp3.cert" "$src"/examples/exp3-crowded-passage.json
# --parked: static (the default) vs mobile changes what is reachable; the
# option is recorded, part of the digest, and checked by check-cert
parked="$src/tests/data/good/goal_beside_parked_agent.json"
run 0 certify "$parked" --method exhaustive -o "$tmp/ps.cert" --quiet --performance-episodes 0
run 0 certify "$parked" --method exhaustive --parked mobile -o "$tmp/pm.cert" --quiet --performance-episodes 0
run 0 certify "$parked" --method exhaustive --parked static -o "$tmp/ps2.cert" --quiet --performance-episodes 0
"$py" - "$tmp/ps.cert" "$tmp/pm.cert" "$tmp/ps2.cert" <<'PY' || fail "certify --parked: certificate content"
import json, sys
s, m, s2 = (json.load(open(f)) for f in sys.argv[1:])
assert s["semantics"]["options"]["parked"] == "static", s["semantics"]
assert m["semantics"]["options"]["parked"] == "mobile", m["semantics"]
assert s["stats"]["states"] == 7 and m["stats"]["states"] == 3, (s["stats"]["states"], m["stats"]["states"])
assert s["scenario"]["sha256"] != m["scenario"]["sha256"]
assert s2["scenario"]["sha256"] == s["scenario"]["sha256"]
PY
run 0 check-cert "$tmp/ps.cert" "$parked"
run 0 check-cert "$tmp/pm.cert" "$parked" --parked mobile
# a mobile certificate is not one for the scenario as written (digest), and an
# edited option is caught even when the digest is consistent
run 1 check-cert "$tmp/pm.cert" "$parked" && grep -q 'digest' "$tmp/err" || fail "check-cert: mobile cert for a static scenario"
"$py" - "$tmp/ps.cert" "$tmp/ps-edited.cert" <<'PY'
import json, sys
c = json.load(open(sys.argv[1]))
c["semantics"]["options"]["parked"] = "mobile"
json.dump(c, open(sys.argv[2], "w"))
PY
run 1 check-cert "$tmp/ps-edited.cert" "$parked" && grep -q 'parked mobile' "$tmp/err" ||
  fail "check-cert accepted an edited parked option: $(cat "$tmp/err")"
sed 's/"parked": "static"/"parked": "frozen"/' "$tmp/ps.cert" >"$tmp/ps-junk.cert"
run 2 check-cert "$tmp/ps-junk.cert" "$parked" && grep -q 'pshield.cert.E001' "$tmp/err" || fail "check-cert: bad parked value"
run 2 certify "$parked" --parked frozen
run 0 certify --help && grep -q -- '--parked' "$tmp/out" || fail "certify --help lacks --parked"
for sub in run export check-cert; do
  run 0 "$sub" --help && grep -q -- '--parked' "$tmp/out" || fail "$sub --help lacks --parked"
done
run 0 export "$parked" --format promela -o "$tmp/ps.pml" --quiet
run 0 export "$parked" --format promela --parked mobile -o "$tmp/pm.pml" --quiet
grep -q 'parked once done' "$tmp/ps.pml" || fail "promela export (static) does not model parked neighbours"
if grep -q 'parked once done' "$tmp/pm.pml"; then fail "promela export (mobile) models parked neighbours"; fi
run 0 run "$parked" --method random --episodes 1 --json
"$py" -c 'import json,sys; r=json.load(open(sys.argv[1])); assert r["mean"]["success"] == 1.0, r' "$tmp/out" ||
  fail "run: the visitor does not reach the goal beside the parked agent: $(head -c 300 "$tmp/out")"
run 0 run "$parked" --method random --episodes 1 --json --parked mobile
"$py" -c 'import json,sys; r=json.load(open(sys.argv[1])); assert r["mean"]["success"] < 1.0, r' "$tmp/out" ||
  fail "run --parked mobile: the goal beside the parked agent should be unreachable: $(head -c 300 "$tmp/out")"

# --rule: precedence (the bay corridor's own) vs paper; recorded, in the
# digest, checked by check-cert, and written into the Promela model
bay="$src/tests/data/good/bay_corridor_precedence.json"
run 0 certify "$bay" --method exhaustive -o "$tmp/rp.cert" --quiet --performance-episodes 0
run 0 certify "$bay" --method exhaustive --rule paper -o "$tmp/rq.cert" --quiet --performance-episodes 0
run 0 certify "$bay" --method exhaustive --rule precedence -o "$tmp/rp2.cert" --quiet --performance-episodes 0
"$py" - "$tmp/rp.cert" "$tmp/rq.cert" "$tmp/rp2.cert" <<'PY' || fail "certify --rule: certificate content"
import json, sys
p, q, p2 = (json.load(open(f)) for f in sys.argv[1:])
assert p["semantics"]["options"]["rule"] == "precedence", p["semantics"]
assert q["semantics"]["options"]["rule"] == "paper", q["semantics"]
assert p["verdict"] == "certified" and q["verdict"] == "certified"
assert p["stats"]["states"] > q["stats"]["states"], (p["stats"]["states"], q["stats"]["states"])
assert p["scenario"]["sha256"] != q["scenario"]["sha256"]
assert p2["scenario"]["sha256"] == p["scenario"]["sha256"]
PY
run 0 check-cert "$tmp/rp.cert" "$bay"
run 0 check-cert "$tmp/rq.cert" "$bay" --rule paper
run 1 check-cert "$tmp/rq.cert" "$bay" && grep -q 'digest' "$tmp/err" || fail "check-cert: paper cert for a precedence scenario"
"$py" - "$tmp/rp.cert" "$tmp/rp-edited.cert" <<'PY'
import json, sys
c = json.load(open(sys.argv[1]))
c["semantics"]["options"]["rule"] = "paper"
json.dump(c, open(sys.argv[2], "w"))
PY
run 1 check-cert "$tmp/rp-edited.cert" "$bay" && grep -q 'rule paper' "$tmp/err" ||
  fail "check-cert accepted an edited rule option: $(cat "$tmp/err")"
sed 's/"rule": "precedence"/"rule": "polite"/' "$tmp/rp.cert" >"$tmp/rp-junk.cert"
run 2 check-cert "$tmp/rp-junk.cert" "$bay" && grep -q 'pshield.cert.E001' "$tmp/err" || fail "check-cert: bad rule value"
run 2 certify "$bay" --rule polite
for sub in certify run export check-cert; do
  run 0 "$sub" --help && grep -q -- '--rule' "$tmp/out" || fail "$sub --help lacks --rule"
done
run 0 export "$bay" --format promela -o "$tmp/rp.pml" --quiet
run 0 export "$bay" --format promela --rule paper -o "$tmp/rq.pml" --quiet
grep -q 'RANK(' "$tmp/rp.pml" || fail "promela export (precedence) does not model the rank"
if grep -q 'RANK(' "$tmp/rq.pml"; then fail "promela export (paper) models the rank"; fi
run 0 run "$bay" --method random --episodes 1 --json
run 0 run "$bay" --method random --episodes 1 --json --rule paper
"$py" -c 'import json,sys; r=json.load(open(sys.argv[1])); assert r["mean"]["success"] < 1.0, r' "$tmp/out" ||
  fail "run --rule paper: the bay corridor should not be passable: $(head -c 300 "$tmp/out")"

# export: the joint graph of a small instance, and a refusal for a big one
run 0 export "$bad" --format graphml -o "$tmp/g.graphml" --quiet && grep -q '<graphml' "$tmp/g.graphml" || fail "graphml export"
run 0 export "$bad" --format dot && grep -q '^digraph' "$tmp/out" || fail "dot export"
run 3 export "$src"/examples/exp2-symmetric.json --format dot --max-states 100 && grep -q 'pshield.verify.E001' "$tmp/err" || fail "graph export budget"
run 0 export "$bad" --format promela -o "$tmp/m.pml" --quiet && grep -q 'assert' "$tmp/m.pml" || fail "promela export"
run 2 export "$bad" --format xml

# run: ours by default; a stuck run says who never arrived and where
run 0 run "$src"/examples/exp1-narrow-corridor.json --episodes 1 --json
grep -q '"method": "ours"' "$tmp/out" || fail "run: the default method is not ours"
run 0 run "$src"/examples/exp2-symmetric.json --method mis --episodes 2
grep -q 'finished  *0 of 2 episodes: in 2 episodes some agents never reached their goals within max_steps 200' "$tmp/out" ||
  fail "run: a stuck run does not say that agents never arrived: $(cat "$tmp/out")"
grep -q 'stuck  *seed 1: 4 agents never reached their goals; west at \[5, 6\] (goal \[11, 6\])' "$tmp/out" ||
  fail "run: a stuck run does not say who never arrived and where: $(cat "$tmp/out")"
grep -q '^  1  *-800  *capped 200  *0/4  *0  *784 ' "$tmp/out" || fail "run: the row of a stuck episode: $(cat "$tmp/out")"
run 0 run "$src"/examples/exp1-narrow-corridor.json --episodes 2
grep -q 'stuck\|never reached\|capped' "$tmp/out" && fail "run: a finished run reports unfinished episodes"
# counts are integers, means of reals without float noise, nouns agree with their numbers
grep -q '^    finished  *2 of 2 episodes: every agent reached its goal$' "$tmp/out" || fail "run: finished line: $(cat "$tmp/out")"
grep -q '^    steps  *13 (min 13, median 13, max 13, sd 0)$' "$tmp/out" || fail "run: steps spread: $(cat "$tmp/out")"
grep -q '^    collisions  *0$' "$tmp/out" || fail "run: collisions is not an integer count: $(cat "$tmp/out")"
grep -q '^    protocol  *[0-9,]* activations\? (' "$tmp/out" || fail "run: protocol activations: $(cat "$tmp/out")"
grep -q '^    interventions  *[0-9,]* (' "$tmp/out" || fail "run: interventions: $(cat "$tmp/out")"
grep -q '[0-9]\.[0-9]\{5,\}\|0\.00\b\|e-0' "$tmp/out" && fail "run: float noise or a count as a real: $(cat "$tmp/out")"
run 0 run "$src"/examples/exp1-narrow-corridor.json --episodes 1
grep -q ', 1 episode, seed 1$' "$tmp/out" || fail "run: '1 episode' in the singular: $(head -1 "$tmp/out")"
run 0 run "$src"/examples/exp2-symmetric.json --method mis --episodes 2 --json
"$py" - "$tmp/out" <<'PY' || fail "run --json: finished, spread and stuck"
import json, sys
r = json.load(open(sys.argv[1]))
assert r["finished"] == 0 and r["spread"]["steps"] is None, r
assert r["spread"]["return"] == {"min": -800, "median": -800, "max": -800, "sd": 0}, r["spread"]
assert r["stuck"]["seed"] == 1 and r["stuck"]["agents"][0] == {"name": "west", "at": [5, 6], "goal": [11, 6], "sealed": False}, r["stuck"]
assert r["mean"]["interventions"] > 0 and r["mean"]["protocol_activations"] == 0, r["mean"]
PY
"$py" "$src"/tests/lib/float_noise.py "$tmp/out" || fail "run --json: reals with float noise"

# run: a summary per episode and the means; --json is one object; same seed, same trace
run 0 run "$src"/examples/exp1-narrow-corridor.json --method mis --episodes 2 --json
"$py" - "$tmp/out" <<'PY' || fail "run --json"
import json, sys
r = json.load(open(sys.argv[1]))
assert r["method"] == "mis" and len(r["episodes"]) == 2
assert all(e["collisions"] == 0 for e in r["episodes"])
assert r["mean"]["t_pre_s"] > 0 and "t_dep_s" in r["mean"]
PY
run 0 run "$src"/examples/exp2-symmetric.json --method random --seed 4 --episodes 1 --trace "$tmp/t1.json" --quiet
run 0 run "$src"/examples/exp2-symmetric.json --method random --seed 4 --episodes 1 --trace "$tmp/t2.json" --quiet
cmp -s "$tmp/t1.json" "$tmp/t2.json" || fail "run: same seed, different traces"
grep -q '"format": "pshield-trace/1"' "$tmp/t1.json" || fail "run: trace format"
# train and run every method; Ours reaches both goals of exp1, MIS none;
# IQL is reported unshielded
run 0 train "$src"/examples/exp1-narrow-corridor.json -o "$tmp/p.json" --seed 3 --quiet
run 0 train "$src"/examples/exp1-narrow-corridor.json -o "$tmp/p2.json" --seed 3 --quiet
"$py" -c 'import json,sys; a,b=(json.load(open(f)) for f in sys.argv[1:]); assert a["agents"]==b["agents"]' "$tmp/p.json" "$tmp/p2.json" ||
  fail "train: same seed, different policy tables"
run 0 train "$src"/examples/exp1-narrow-corridor.json -o "$tmp/px.json" --pretrain exact --json
grep -q '"t_pre_s"' "$tmp/out" || fail "train --json"
run 0 train "$src"/examples/exp1-narrow-corridor.json -o "$tmp/iql.json" --method iql --episodes 500 --quiet
for m in ours mis dynaq dmps; do
  run 0 run "$src"/examples/exp1-narrow-corridor.json --method $m --policy "$tmp/p.json" --episodes 3 --json
  "$py" - "$tmp/out" $m <<'PY' || fail "run --method $m"
import json, sys
r = json.load(open(sys.argv[1]))
assert r["method"] == sys.argv[2] and r["shielded"] is True
assert all(e["collisions"] == 0 for e in r["episodes"])
if sys.argv[2] == "ours":
    assert all(e["success"] == 1.0 for e in r["episodes"]), r
if sys.argv[2] == "mis":
    assert all(e["steps"] is None for e in r["episodes"]), r
PY
done
run 0 run "$src"/examples/exp1-narrow-corridor.json --method ours --exact --policy "$tmp/px.json" --json
run 0 run "$src"/examples/exp1-narrow-corridor.json --method iql --policy "$tmp/iql.json" --episodes 2 --json
"$py" -c 'import json,sys; r=json.load(open(sys.argv[1])); assert r["shielded"] is False' "$tmp/out" || fail "iql not marked unshielded"
run 0 run "$src"/examples/exp2-symmetric.json --method ours --seed 9 --trace "$tmp/o1.json" --quiet
run 0 run "$src"/examples/exp2-symmetric.json --method ours --seed 9 --threads 2 --trace "$tmp/o2.json" --quiet
cmp -s "$tmp/o1.json" "$tmp/o2.json" || fail "run ours: threads or reruns change the trace"
grep -q '"protocol_activation"' "$tmp/o1.json" || fail "run ours: no protocol activation traced on exp2"
# --actions with_stay: a fifth column, and a policy belongs to one action set
run 0 train "$src"/examples/exp1-narrow-corridor.json -o "$tmp/ps.json" --actions with_stay --seed 3 --quiet
"$py" -c 'import json,sys; p=json.load(open(sys.argv[1])); assert all(a["table"]["actions"] == 5 for a in p["agents"]), p["agents"][0]["table"]' "$tmp/ps.json" ||
  fail "train --actions with_stay: not five columns"
run 0 run "$src"/examples/exp1-narrow-corridor.json --policy "$tmp/ps.json" --actions with_stay --episodes 3 --json
"$py" -c 'import json,sys; r=json.load(open(sys.argv[1])); assert all(e["success"] == 1.0 and e["collisions"] == 0 for e in r["episodes"]), r' "$tmp/out" ||
  fail "run --actions with_stay"
run 2 run "$src"/examples/exp1-narrow-corridor.json --policy "$tmp/ps.json" && grep -q 'pshield.policy.E002' "$tmp/err" ||
  fail "a with_stay policy run under the paper's action set: $(cat "$tmp/err")"
run 0 optimal "$src"/examples/exp1-narrow-corridor.json --actions with_stay --json
# bad policies: another scenario, another method, a broken or edited file
run 2 run "$src"/examples/exp2-symmetric.json --method ours --policy "$tmp/p.json" && grep -q 'pshield.policy.E002' "$tmp/err" ||
  fail "policy for another scenario: $(cat "$tmp/err")"
run 2 run "$src"/examples/exp1-narrow-corridor.json --method mis --policy "$tmp/iql.json" && grep -q 'pshield.policy.E002' "$tmp/err" ||
  fail "iql policy run as mis"
echo '{"format": "pshield-policy/1"' >"$tmp/broken.json"
run 2 run "$src"/examples/exp1-narrow-corridor.json --method ours --policy "$tmp/broken.json" && grep -q 'pshield.json.E001' "$tmp/err" ||
  fail "truncated policy: $(cat "$tmp/err")"
"$py" - "$tmp/p.json" "$tmp/edited.json" <<'PY'
import json, sys
p = json.load(open(sys.argv[1]))
p["agents"][0]["table"]["q_f32_base64"] = p["agents"][0]["table"]["q_f32_base64"][:-8]
json.dump(p, open(sys.argv[2], "w"))
PY
run 2 run "$src"/examples/exp1-narrow-corridor.json --method ours --policy "$tmp/edited.json" &&
  grep -q 'pshield.policy.E001' "$tmp/err" && grep -q '/agents/0/table/q_f32_base64' "$tmp/err" || fail "edited policy: $(cat "$tmp/err")"
"$py" - "$tmp/p.json" "$tmp/extra.json" <<'PY'
import json, sys
p = json.load(open(sys.argv[1])); p["tables"] = 1
json.dump(p, open(sys.argv[2], "w"))
PY
run 2 run "$src"/examples/exp1-narrow-corridor.json --method ours --policy "$tmp/extra.json" && grep -q '/tables' "$tmp/err" ||
  fail "unknown policy field"

# floor plans: rasterise the warehouse, load it as a scenario's map, certify it; bad plans exit 2
run 0 rasterize "$src"/examples/floorplans/warehouse.json -o "$tmp/w.map" --json
"$py" -c 'import json,sys; r=json.load(open(sys.argv[1])); assert (r["width"], r["height"], r["free"]) == (28, 18, 294), r' "$tmp/out" ||
  fail "rasterize summary: $(cat "$tmp/out")"
run 0 validate "$tmp/w.map"
run 0 validate "$src"/examples/warehouse.json
run 0 certify "$src"/examples/warehouse.json --quiet --performance-episodes 1 -o "$tmp/w.cert"
echo '{"format": "pshield-floorplan/1", "cell_size": 1, "robot_radius": 0.2, "boundary": [[0, 0], [4, 4], [4, 0], [0, 4]]}' >"$tmp/bow.json"
run 2 rasterize "$tmp/bow.json" -o "$tmp/bow.map" && grep -q 'pshield.floorplan.E002' "$tmp/err" && grep -q '/boundary' "$tmp/err" ||
  fail "self-crossing floor plan: $(cat "$tmp/err")"
echo '{"format": "pshield-floorplan/1", "cell_size": 1, "robot_radius": 0.2, "boundary": [[0, 0], [4, 0], [4, 4]], "doors": []}' >"$tmp/door.json"
run 2 rasterize "$tmp/door.json" && grep -q 'pshield.floorplan.E001' "$tmp/err" || fail "unknown floor plan field"
run 2 rasterize "$tmp/none.json" && grep -q 'pshield.io.E001' "$tmp/err" || fail "missing floor plan"

# --json: one object on stdout for every command that reports; --json without -o is refused
run 0 certify "$src"/examples/exp1-narrow-corridor.json --json -o "$tmp/j.cert"
"$py" -c 'import json,sys; r=json.load(open(sys.argv[1])); assert r["verdict"]=="certified" and r["performance"]["collisions"]==0' "$tmp/out" ||
  fail "certify --json: $(cat "$tmp/out")"
run 0 check-cert "$tmp/j.cert" "$src"/examples/exp1-narrow-corridor.json --json
"$py" -c 'import json,sys; r=json.load(open(sys.argv[1])); assert r["ok"] is True and r["problems"]==[]' "$tmp/out" || fail "check-cert --json"
run 1 check-cert "$tmp/perf-edited.cert" "$src"/examples/exp1-narrow-corridor.json --json
"$py" -c 'import json,sys; r=json.load(open(sys.argv[1])); assert r["ok"] is False and r["problems"]' "$tmp/out" || fail "check-cert --json, bad"
run 0 render "$src"/examples/exp1-narrow-corridor.json -o "$tmp/j.svg" --json
"$py" -c 'import json,sys; r=json.load(open(sys.argv[1])); assert r["bytes"] > 0' "$tmp/out" || fail "render --json"
run 0 export "$src"/examples/exp1-narrow-corridor.json --format promela -o "$tmp/j.pml" --json
"$py" -c 'import json,sys; r=json.load(open(sys.argv[1])); assert r["format"]=="promela"' "$tmp/out" || fail "export --json"
for sub in certify export rasterize; do
  case $sub in
    certify) args=("$src"/examples/exp1-narrow-corridor.json) ;;
    export) args=("$src"/examples/exp1-narrow-corridor.json --format dot) ;;
    rasterize) args=("$src"/examples/floorplans/warehouse.json) ;;
  esac
  run 2 "$sub" "${args[@]}" --json && grep -q 'requires' "$tmp/err" || fail "$sub --json without -o: $(cat "$tmp/err")"
done
# progress: a bar with the rate and the time left on a terminal, nothing when piped
if command -v script >/dev/null; then
  script -qc "$bin train $src/examples/exp3-crowded-passage.json -o $tmp/pp.json --method iql --episodes 3000" "$tmp/tty" >/dev/null
  tr '\r' '\n' <"$tmp/tty" | grep -aq 'episodes/s.*left' || fail "train shows no progress bar on a terminal"
fi
run 0 train "$src"/examples/exp3-crowded-passage.json -o "$tmp/pp.json" --method iql --episodes 3000
! grep -q $'\r' "$tmp/err" || fail "train draws progress into a pipe"

# optimal: the best any policy reaches under the shield; 3 when --max-states is hit, 2 on bad input
run 0 optimal "$src"/examples/exp1-narrow-corridor.json --json
"$py" - "$tmp/out" <<'PY' || fail "optimal --json figures"
import json, sys
r = json.load(open(sys.argv[1]))
assert r["status"] == "solved" and r["makespan"] == 13, r
assert r["best_return"] == 177.0 and r["best_return_steps"] == 13 and r["best_return_finished"], r
assert len(r["plans"]["fastest"]["actions"]) == 13 and r["plans"]["fastest"]["finished"], r["plans"]
PY
run 0 optimal "$src"/examples/exp1-narrow-corridor.json && grep -q 'best makespan *13 steps' "$tmp/out" ||
  fail "optimal summary: $(cat "$tmp/out")"
run 0 optimal "$src"/examples/exp1-narrow-corridor.json --quiet && [ ! -s "$tmp/out" ] || fail "optimal --quiet prints"
run 3 optimal "$src"/examples/exp1-narrow-corridor.json --max-states 10 && grep -q 'pshield.verify.E001' "$tmp/err" ||
  fail "optimal limit: $(cat "$tmp/err")"
run 2 optimal "$src"/tests/data/bad/agent_on_wall.json && grep -q 'pshield.scenario.E012' "$tmp/err" || fail "optimal bad input"
run 2 optimal "$src"/examples/exp1-narrow-corridor.json --compare ours,nonsense
run 0 optimal "$src"/examples/exp1-narrow-corridor.json --compare ours,greedy --episodes 2 --json
"$py" - "$tmp/out" <<'PY' || fail "optimal --compare --json"
import json, sys
r = json.load(open(sys.argv[1]))
assert [m["method"] for m in r["compare"]] == ["ours", "greedy"], r["compare"]
for m in r["compare"]:
    assert m["episodes"] == 2 and m["return_gap"] >= -1e-9, m  # nobody beats the optimum
PY

# every certificate written above matches the certificate schema
"$py" "$src/tests/schema/check_certificates.py" "$src" "$tmp/exp1.cert" "$tmp/bad.cert" "$tmp/exp3.cert" "$tmp/w.cert" ||
  fail "certificates do not match docs/formats/certificate.schema.json"
# threads give the same figures
run 0 certify "$src"/examples/exp1-narrow-corridor.json --method exhaustive --initial all --threads 2 -o "$tmp/t2.cert" --quiet
run 0 certify "$src"/examples/exp1-narrow-corridor.json --method exhaustive --initial all --threads 1 -o "$tmp/t1.cert" --quiet
"$py" - "$tmp/t1.cert" "$tmp/t2.cert" <<'PY' || fail "threads change the figures"
import json, sys
a, b = (json.load(open(f))["stats"] for f in sys.argv[1:])
assert (a["states"], a["transitions"], a["level_sizes"]) == (b["states"], b["transitions"], b["level_sizes"])
PY

# MovingAI examples and scen-gen: the maps ship in data/movingai and are
# found through PSHIELD_MAP_PATH, as users find them
map_dir=${PSHIELD_MAP_PATH:-}
[ -f "${map_dir%%:*}/Berlin_1_256.map" ] || fail "Berlin_1_256.map is not on PSHIELD_MAP_PATH (${PSHIELD_MAP_PATH:-unset})"
run 0 validate "$src"/examples/movingai/*.json
run 0 scen-gen Berlin_1_256.map -n 50 --seed 5 -o "$tmp/a.scen"
run 0 scen-gen Berlin_1_256.map -n 50 --seed 5 -o "$tmp/b.scen"
cmp -s "$tmp/a.scen" "$tmp/b.scen" || fail "scen-gen is not deterministic in its seed"
[ "$(grep -vc '^version' "$tmp/a.scen")" -eq 50 ] || fail "scen-gen wrote the wrong number of agents"
run 0 validate "$tmp/a.scen"
# --well-formed: other goals than without it on a maze (random goals cut it),
# the same starts, the same file for the same seed, and the JSON says so
run 0 scen-gen maze-32-32-2.map -n 60 --seed 3 -o "$tmp/m.scen"
run 0 scen-gen maze-32-32-2.map -n 60 --seed 3 --well-formed -o "$tmp/w1.scen"
run 0 scen-gen maze-32-32-2.map -n 60 --seed 3 --well-formed -o "$tmp/w2.scen" --json
cmp -s "$tmp/w1.scen" "$tmp/w2.scen" || fail "scen-gen --well-formed is not deterministic in its seed"
cmp -s "$tmp/m.scen" "$tmp/w1.scen" && fail "scen-gen --well-formed drew the same goals as without it"
[ "$(cut -f5,6 "$tmp/m.scen")" = "$(cut -f5,6 "$tmp/w1.scen")" ] || fail "scen-gen --well-formed changed the starts"
grep -q '"well_formed": true' "$tmp/out" || fail "scen-gen --json: no well_formed: $(cat "$tmp/out")"
run 2 scen-gen maze-32-32-2.map -n 600 --well-formed -o "$tmp/w3.scen" && grep -q 'well-formed goals do not fit' "$tmp/err" ||
  fail "scen-gen --well-formed with too many agents: $(cat "$tmp/err")"
run 0 certify "$src"/examples/movingai/berlin-200.json --quiet --performance-episodes 0 -o "$tmp/berlin.cert"
grep -q '"verdict": "certified"' "$tmp/berlin.cert" || fail "berlin-200 not certified"

echo "cli tests: $failures failures"
[ "$failures" -eq 0 ]
