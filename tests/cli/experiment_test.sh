#!/usr/bin/env bash
# pshield experiment end to end on tiny runs: the CSV schemas and row
# counts, determinism (same seed, any --jobs: the same bytes; another seed:
# other bytes), the cumulative regret on a hand-made CSV (and an input
# mutant it must notice), the plotting script's independent regret check
# (and a corrupted regret.csv it must refuse), emitted jobs merged into the
# same files as one run, and bad arguments (exit 2 with an id).
# Usage: experiment_test.sh PSHIELD_BINARY SOURCE_DIR [table1|sweep|fleet|all]
set -u
bin=$1
src=$2
part=${3:-all}
. "$(dirname "${BASH_SOURCE[0]}")/../lib/harness.sh"
data=$src/tests/data/experiment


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

rows() { echo $(($(wc -l <"$1") - 1)); }

py=/usr/bin/python3
[ -x "$py" ] || py=$(command -v python3)

if [ "$part" = table1 ] || [ "$part" = all ]; then
# --- table1: schema and row counts ---------------------------------------
t1_header='scenario,method,k,episode,seed,return,steps,finished,success,collisions,interventions,activations,t_pre_s,t_dep_s'
run 0 experiment table1 --episodes 2 --no-optimal -o "$tmp/t1" --quiet
[ "$(head -1 "$tmp/t1/table1.csv")" = "$t1_header" ] || fail "table1.csv header: $(head -1 "$tmp/t1/table1.csv")"
[ "$(rows "$tmp/t1/table1.csv")" -eq 30 ] || fail "table1.csv: $(rows "$tmp/t1/table1.csv") rows, expected 3 x 5 x 2"
[ ! -s "$tmp/out" ] && [ ! -s "$tmp/err" ] || fail "table1 --quiet printed something"
for m in iql mis dynaq dmps ours; do
  [ "$(grep -c "^exp2-symmetric,$m," "$tmp/t1/table1.csv")" -eq 2 ] || fail "table1.csv lacks exp2 rows of $m"
done
grep -q '^exp1-narrow-corridor,ours,"(7,4)",' "$tmp/t1/table1.csv" || fail "exp1 Ours is not at (7, 4)"
grep -q '^exp3-crowded-passage,ours,"(7,2)",' "$tmp/t1/table1.csv" || fail "exp3 Ours is not at (7, 2)"
grep -q '^exp1-narrow-corridor,mis,1,0,1,-400,inf,0,0,' "$tmp/t1/table1.csv" || fail "MIS on exp1 should be stuck (steps inf)"
grep -q '| exp2-symmetric | ours | (7,2) / (7,2) |' "$tmp/t1/table1.md" || fail "table1.md lacks the paper beside Ours"
grep -q '328.5' "$tmp/t1/table1.md" || fail "table1.md lacks the paper's 328.5"
"$py" - "$tmp/t1/table1.json" <<'EOF' || fail "table1.json schema"
import json, sys
j = json.load(open(sys.argv[1]))
assert j["format"] == "pshield-experiment-table1/1", j["format"]
assert len(j["rows"]) == 15, len(j["rows"])
keys = {"scenario", "method", "k", "episodes", "t_pre_s", "t_dep_s", "mean_return", "mean_steps", "finished",
        "success", "collisions", "interventions", "activations", "optimum", "return_gap", "steps_gap", "paper"}
for r in j["rows"]:
    assert set(r) == keys, set(r) ^ keys
    assert r["paper"] is not None and r["episodes"] == 2
    assert r["optimum"] is None  # --no-optimal
mis = [r for r in j["rows"] if r["method"] == "mis"]
assert all(r["mean_steps"] is None and r["paper"]["steps"] == "inf" for r in mis)
EOF

# the yardstick on exp1 (fast): the gap of Ours is known, the search is exact
run 0 experiment table1 --episodes 2 --scenarios exp1 -o "$tmp/t1opt" --quiet
"$py" - "$tmp/t1opt/table1.json" <<'EOF' || fail "table1 gaps on exp1"
import json, sys
j = json.load(open(sys.argv[1]))
assert j["optimum"][0]["status"] == "solved" and j["optimum"][0]["makespan"] == 13, j["optimum"]
for r in j["rows"]:
    assert abs(r["optimum"]["best_return"] - r["mean_return"] - r["return_gap"]) < 1e-9, r
    if r["mean_steps"] is not None:
        assert abs(r["mean_steps"] - 13 - r["steps_gap"]) < 1e-9, r
    assert r["return_gap"] >= -1e-9, r  # nobody beats the optimum
EOF

# --- table1: determinism --------------------------------------------------
run 0 experiment table1 --episodes 2 --scenarios exp1,exp2 --no-optimal --no-timings --jobs 1 -o "$tmp/d1" --quiet
run 0 experiment table1 --episodes 2 --scenarios exp1,exp2 --no-optimal --no-timings --jobs 2 -o "$tmp/d2" --quiet
cmp -s "$tmp/d1/table1.csv" "$tmp/d2/table1.csv" || fail "table1.csv differs between --jobs 1 and 2"
run 0 experiment table1 --episodes 2 --scenarios exp1,exp2 --no-optimal --no-timings --jobs 2 --seed 5 -o "$tmp/d3" --quiet
cmp -s "$tmp/d1/table1.csv" "$tmp/d3/table1.csv" && fail "table1.csv is the same for seeds 1 and 5 (the check cannot fail)"
if "$py" -c 'import matplotlib' 2>/dev/null; then
  run 0 experiment plot "$tmp/t1" --quiet && [ -s "$tmp/t1/table1-return.svg" ] || fail "plot of table1"
fi
fi

if [ "$part" = sweep ] || [ "$part" = all ]; then
# --- sweep: schema, row counts, determinism --------------------------------
sw_header='sweep,family,config,instance,instance_seed,size,agents,density,sensing,rule,parked,protocol,actions,method,k_stat,k_dyna,seed,lower_bound,return,steps,finished,success,interventions,activations,collisions,t_pre_s,t_dep_s'
small=(--vary all --inits 2 --agents 2,4 --densities 0,0.2 --k-dyna 1,3 --ranges 2,4)
run 0 experiment sweep "${small[@]}" -o "$tmp/s1" --jobs 1 --no-timings
[ ! -s "$tmp/err" ] || fail "sweep printed on stderr when piped: $(head -c 200 "$tmp/err")"
grep -q 'Cumulative regret' "$tmp/out" || fail "sweep prints no report"
[ "$(head -1 "$tmp/s1/sweep.csv")" = "$sw_header" ] || fail "sweep.csv header: $(head -1 "$tmp/s1/sweep.csv")"
# agents 2 x 2 x 4 methods, density 2 x 2 x 4, k-dyna (2 + 2) x 2 x 2, sensing 2 x 2 x 2 x 4
[ "$(rows "$tmp/s1/sweep.csv")" -eq 80 ] || fail "sweep.csv: $(rows "$tmp/s1/sweep.csv") rows, expected 80"
[ "$(grep -c '^k-dyna,obstacles,0.20,' "$tmp/s1/sweep.csv")" -eq 4 ] || fail "k-dyna rows at density 0.20"
[ "$(head -1 "$tmp/s1/regret.csv")" = 'sweep,family,method,k_dyna,regret,configurations,best_in' ] ||
  fail "regret.csv header"
grep -q '^k-dyna,all,ours,3,' "$tmp/s1/regret.csv" || fail "regret.csv lacks k-dyna all for k_dyna 3"
"$py" - "$tmp/s1/sweep.csv" <<'EOF' || fail "sweep.csv values"
import csv, sys
rows = list(csv.DictReader(open(sys.argv[1])))
for r in rows:
    assert r["finished"] in ("0", "1") and (r["steps"] == "inf") == (r["finished"] == "0"), r
    assert 0 <= float(r["success"]) <= 1 and r["t_dep_s"] == "" and r["t_pre_s"] == "", r
    assert int(r["lower_bound"]) > 0, r  # every start reaches its goal
    if r["method"] != "iql":
        assert r["collisions"] == "0", r  # shielded
EOF
run 0 experiment sweep "${small[@]}" -o "$tmp/s2" --jobs 2 --no-timings --quiet
for f in sweep.csv regret.csv sweep.md; do
  cmp -s "$tmp/s1/$f" "$tmp/s2/$f" || fail "$f differs between --jobs 1 and 2"
done
run 0 experiment sweep "${small[@]}" -o "$tmp/s3" --jobs 2 --no-timings --quiet --seed 2
cmp -s "$tmp/s1/sweep.csv" "$tmp/s3/sweep.csv" && fail "sweep.csv is the same for seeds 1 and 2 (the check cannot fail)"

# --- regret on a hand-made CSV ---------------------------------------------
run 0 experiment regret "$data/regret_hand.csv" && cmp -s "$tmp/out" "$data/regret_hand.expected.csv" ||
  fail "regret of regret_hand.csv: $(cat "$tmp/out")"
# an input mutant (one success changed) must change the result
run 0 experiment regret "$data/regret_mutant.csv" && cmp -s "$tmp/out" "$data/regret_hand.expected.csv" &&
  fail "the regret of a mutated CSV equals the original's"
run 2 experiment regret "$data/regret_missing_config.csv" && grep -q 'pshield.experiment.E002' "$tmp/err" ||
  fail "a variant without a configuration: $(cat "$tmp/err")"

# --- the plots, and their independent regret check -------------------------
if "$py" -c 'import matplotlib' 2>/dev/null; then
  run 0 experiment plot "$tmp/s1" --quiet
  for f in success-agents success-density success-sensing regret; do
    [ -s "$tmp/s1/$f.svg" ] && [ -s "$tmp/s1/$f.png" ] || fail "plot did not write $f.svg and $f.png"
  done
  # a corrupted regret.csv must be refused by the script's own computation
  sed '2s/,[0-9.]*,\([0-9]*\),\([0-9]*\)$/,9.500000,\1,\2/' "$tmp/s1/regret.csv" >"$tmp/regret.bad"
  cp "$tmp/regret.bad" "$tmp/s1/regret.csv"
  run 1 experiment plot "$tmp/s1" --quiet && grep -q 'regret mismatch' "$tmp/err" ||
    fail "plot accepted a corrupted regret.csv"
else
  echo "SKIP: the plot checks (python3-matplotlib is not installed; scripts/install-deps.sh installs it)"
fi

# --- emitted jobs, merged: the same files as one run ------------------------
run 0 experiment sweep "${small[@]}" --no-timings --emit-jobs "$tmp/jobs.txt" --parts 3 -o "$tmp/parts"
[ "$(wc -l <"$tmp/jobs.txt")" -eq 3 ] || fail "--emit-jobs --parts 3 wrote $(wc -l <"$tmp/jobs.txt") lines"
# GNU parallel (Debian's parallel; scripts/install-deps.sh installs it) runs them.
if command -v parallel >/dev/null; then
  parallel --will-cite -j 2 <"$tmp/jobs.txt" || fail "the emitted jobs failed under GNU parallel"
else
  fail "GNU parallel is not installed (scripts/install-deps.sh installs it)"
fi
run 0 experiment merge "$tmp/parts" -o "$tmp/merged" --quiet
for f in sweep.csv regret.csv sweep.md; do
  cmp -s "$tmp/s2/$f" "$tmp/merged/$f" || fail "merged $f differs from one run's"
done
rm -rf "$tmp/parts/part-00001"
run 2 experiment merge "$tmp/parts" -o "$tmp/merged2" --quiet && grep -q 'pshield.experiment.E002' "$tmp/err" ||
  fail "merge with a part missing: $(cat "$tmp/err")"

fi

if [ "$part" = fleet ] || [ "$part" = all ]; then
# --- fleet: schema, row counts, determinism, the lower bound ---------------
fl_header='map,scen,agents,sensing,max_steps,rule,parked,protocol,actions,method,k_stat,k_dyna,episode,seed,sum_of_shortest_paths,return,steps,finished,success,arrived,sealed,sum_of_steps,interventions,activations,collisions,t_pre_s,t_dep_s'
maps=$src/data/movingai
fl=(experiment fleet --map "$maps/random-32-32-10.map" --scen "$maps/random-32-32-10-random-1.scen" --agents 4,8
  --methods ours,mis,greedy --episodes 2 --max-steps 300 --no-timings)
run 0 "${fl[@]}" -o "$tmp/f1" --jobs 1
grep -q '^| 8 | ours |' "$tmp/out" || fail "fleet prints no report: $(head -c 300 "$tmp/out")"
[ "$(head -1 "$tmp/f1/fleet.csv")" = "$fl_header" ] || fail "fleet.csv header: $(head -1 "$tmp/f1/fleet.csv")"
[ "$(rows "$tmp/f1/fleet.csv")" -eq 12 ] || fail "fleet.csv: $(rows "$tmp/f1/fleet.csv") rows, expected 2 x 3 x 2"
cat >"$tmp/check_fleet.py" <<'EOF'
import csv, sys
rows = list(csv.DictReader(open(sys.argv[1])))
for r in rows:
    n, arrived, sealed = int(r["agents"]), int(r["arrived"]), int(r["sealed"])
    assert 0 <= arrived <= n and abs(float(r["success"]) - arrived / n) < 1e-9, r
    assert 0 <= sealed <= n - arrived, r  # only agents that did not arrive can be sealed off
    assert (r["steps"] == "inf") == (r["finished"] == "0") == (arrived < n), r
    assert r["collisions"] == "0", r  # every method here is shielded
    lb, total = int(r["sum_of_shortest_paths"]), int(r["sum_of_steps"])
    # no policy beats the sum of shortest paths; an agent that never arrives counts every step
    assert total >= lb > 0, r
    if arrived < n:
        assert total >= (n - arrived) * int(r["max_steps"]), r
assert any(r["method"] == "ours" and r["finished"] == "1" for r in rows), "Ours finished no fleet"
EOF
"$py" "$tmp/check_fleet.py" "$tmp/f1/fleet.csv" || fail "fleet.csv values"
# a mutant: one sum of steps below the sum of shortest paths must be refused
awk -F, -v OFS=, 'NR == 2 { $22 = 1 } { print }' "$tmp/f1/fleet.csv" >"$tmp/fleet.bad.csv"
"$py" "$tmp/check_fleet.py" "$tmp/fleet.bad.csv" 2>/dev/null && fail "the fleet.csv check accepted a mutant"
# and one agent sealed off beyond those that did not arrive
awk -F, -v OFS=, 'NR == 2 { $21 = $3 - $20 + 1 } { print }' "$tmp/f1/fleet.csv" >"$tmp/fleet.bad2.csv"
"$py" "$tmp/check_fleet.py" "$tmp/fleet.bad2.csv" 2>/dev/null && fail "the fleet.csv check accepted a sealed-off mutant"
run 0 "${fl[@]}" -o "$tmp/f2" --jobs 2 --quiet
cmp -s "$tmp/f1/fleet.csv" "$tmp/f2/fleet.csv" || fail "fleet.csv differs between --jobs 1 and 2"
cmp -s "$tmp/f1/fleet.md" "$tmp/f2/fleet.md" || fail "fleet.md differs between --jobs 1 and 2"
# without --scen the agents are random, drawn with --seed: another seed, other agents
run 0 experiment fleet --map "$maps/random-32-32-10.map" --agents 6 --methods ours --no-timings -o "$tmp/f3" --quiet
run 0 experiment fleet --map "$maps/random-32-32-10.map" --agents 6 --methods ours --no-timings -o "$tmp/f4" --quiet --seed 2
cmp -s "$tmp/f3/fleet.csv" "$tmp/f4/fleet.csv" && fail "fleet.csv is the same for seeds 1 and 2 (the check cannot fail)"
# --no-passage-first: Ours without its passage rank, said in the report's
# command; on den312d's 100 agents of seed 40 the rank decides whether every
# agent arrives (tests/runtime: Coordination.TheAgentsInAPassageGoFirst)
pf=(experiment fleet --map "$maps/den312d.map" --agents 100 --seed 40 --methods ours --no-timings --quiet)
run 0 "${pf[@]}" -o "$tmp/f6"
run 0 "${pf[@]}" -o "$tmp/f6n" --no-passage-first
grep -q -- '--no-passage-first' "$tmp/f6n/fleet.md" || fail "fleet.md does not give --no-passage-first"
grep -q -- '--no-passage-first' "$tmp/f6/fleet.md" && fail "fleet.md gives --no-passage-first, which was not set"
cmp -s "$tmp/f6/fleet.csv" "$tmp/f6n/fleet.csv" && fail "fleet.csv is the same with and without --no-passage-first"
run 0 experiment fleet --map "$maps/random-32-32-10.map" --agents 6 --methods ours --no-timings -o "$tmp/f7" --quiet \
  --protocol paper
grep -q -- '--protocol paper' "$tmp/f7/fleet.md" || fail "fleet.md does not give --protocol paper"
# --draws 2: the rows of --seed 1 then those of --seed 2, and a report over
# both. --max-steps 20 leaves agents out, so that the ratio of the sums, the
# first draw's ratio and the mean of the two ratios differ (the check below
# asserts they do, so it can tell them apart)
dr=(experiment fleet --map "$maps/random-32-32-10.map" --agents 6 --methods ours --no-timings --max-steps 20 --quiet)
run 0 "${dr[@]}" -o "$tmp/f5" --draws 2
run 0 "${dr[@]}" -o "$tmp/f5a" --seed 1
run 0 "${dr[@]}" -o "$tmp/f5b" --seed 2
cat "$tmp/f5a/fleet.csv" <(tail -n +2 "$tmp/f5b/fleet.csv") >"$tmp/f34.csv"
cmp -s "$tmp/f5/fleet.csv" "$tmp/f34.csv" || fail "fleet --draws 2 is not --seed 1 and --seed 2: $(head -c 600 "$tmp/f5/fleet.csv")"
grep -q -- '--draws 2' "$tmp/f5/fleet.md" || fail "fleet.md does not give --draws"
# draws run in parallel (one per thread): the same bytes on one thread
run 0 "${dr[@]}" -o "$tmp/f5j" --draws 2 --jobs 1
cmp -s "$tmp/f5/fleet.csv" "$tmp/f5j/fleet.csv" && cmp -s "$tmp/f5/fleet.md" "$tmp/f5j/fleet.md" ||
  fail "fleet --draws 2 differs between --jobs 1 and the default"
cat >"$tmp/check_draws.py" <<'EOF'
import csv, sys
rows = list(csv.DictReader(open(sys.argv[1])))
assert len(rows) == 2 and rows[0]["scen"] == "random:1" and rows[1]["scen"] == "random:2", rows
steps = [int(r["sum_of_steps"]) for r in rows]
lb = [int(r["sum_of_shortest_paths"]) for r in rows]
sums = f"{sum(steps) / sum(lb):.2f}"
first = f"{steps[0] / lb[0]:.2f}"
mean = f"{(steps[0] / lb[0] + steps[1] / lb[1]) / 2:.2f}"
assert len({sums, first, mean}) == 3, (sums, first, mean)  # the data tells the three apart
cells = [c.strip() for c in next(l for l in open(sys.argv[2]) if l.startswith("| 6 | ours |")).split("|")]
assert cells[8] == sums, (cells, sums)  # x shortest: the ratio of the sums
# sum of steps (lower bound): the means per episode
assert cells[7] == f"{sum(steps) / 2:,.0f} ({sum(lb) / 2:,.0f})", (cells, steps, lb)
EOF
"$py" "$tmp/check_draws.py" "$tmp/f5/fleet.csv" "$tmp/f5/fleet.md" || fail "fleet --draws 2 report"
# mutants: the first draw's ratio, and the mean of the two ratios, in the report's place
for bad in first mean; do
  want=$("$py" -c 'import csv,sys; r=list(csv.DictReader(open(sys.argv[1]))); s=[int(x["sum_of_steps"]) for x in r]; l=[int(x["sum_of_shortest_paths"]) for x in r]; print(f"{s[0]/l[0]:.2f}" if sys.argv[2]=="first" else f"{(s[0]/l[0]+s[1]/l[1])/2:.2f}")' "$tmp/f5/fleet.csv" "$bad")
  sed "s/^\(| 6 | ours |[^|]*|[^|]*|[^|]*|[^|]*|[^|]*|\) [0-9.]* |/\1 $want |/" "$tmp/f5/fleet.md" >"$tmp/fleet.bad.md"
  cmp -s "$tmp/f5/fleet.md" "$tmp/fleet.bad.md" && fail "the $bad mutant did not change fleet.md"
  "$py" "$tmp/check_draws.py" "$tmp/f5/fleet.csv" "$tmp/fleet.bad.md" 2>/dev/null && fail "the --draws check accepted the $bad mutant"
done
run 2 experiment fleet --map "$maps/random-32-32-10.map" --scen "$maps/random-32-32-10-random-1.scen" --agents 4 --draws 2 \
  --methods ours --no-timings -o "$tmp/f6" --quiet
grep -q 'pshield.experiment.E001' "$tmp/err" && grep -q -- '--draws' "$tmp/err" || fail "--draws with --scen: $(head -c 300 "$tmp/err")"
run 2 experiment fleet --map "$maps/random-32-32-10.map" --agents 4 --draws 0 --methods ours -o "$tmp/f7" --quiet
if "$py" -c 'import matplotlib' 2>/dev/null; then
  run 0 experiment plot "$tmp/f1" --quiet && [ -s "$tmp/f1/fleet.svg" ] && [ -s "$tmp/f1/fleet.png" ] ||
    fail "plot did not draw fleet.svg and fleet.png"
fi
# run --map: the same fleet without a scenario file
run 0 run --map "$maps/random-32-32-10.map" --scen "$maps/random-32-32-10-random-1.scen" --agents 8 --episodes 1 \
  --max-steps 300 --json
"$py" -c 'import json,sys; d=json.load(open(sys.argv[1])); assert d["scenario"]=="random-32-32-10-8" and len(d["episodes"])==1, d' "$tmp/out" ||
  fail "run --map --json: $(head -c 300 "$tmp/out")"
# sealed off: on maze-32-32-2 with 60 agents (seed 3) an agent parks where it
# cuts off a part of the maze, and the agents behind it never arrive. The
# count run reports is recomputed here from the trace and the map alone (a
# breadth-first search that treats the parked agents as walls).
run 0 run --map "$maps/maze-32-32-2.map" --agents 60 --seed 3 --episodes 1 --trace "$tmp/maze.trace.json" --json
cp "$tmp/out" "$tmp/maze.run.json"
run 0 scen-gen "$maps/maze-32-32-2.map" -n 60 --seed 3 -o "$tmp/maze.scen"
cat >"$tmp/check_sealed.py" <<'EOF'
import collections, json, sys
run, trace = json.load(open(sys.argv[1])), json.load(open(sys.argv[2]))
lines = open(sys.argv[3]).read().split("\n")
h, w = int(lines[1].split()[1]), int(lines[2].split()[1])
grid = lines[4:4 + h]
agents = [l.split("\t") for l in open(sys.argv[4]).read().split("\n")[1:] if l]
goal = [(int(a[6]), int(a[7])) for a in agents]
final = [tuple(p) for p in trace["final_positions"]]
parked = {final[i] for i in range(len(final)) if final[i] == goal[i]}
def home(i):
    seen, frontier = {final[i]}, collections.deque([final[i]])
    while frontier:
        x, y = frontier.popleft()
        if (x, y) == goal[i]:
            return True
        for c in ((x + 1, y), (x - 1, y), (x, y + 1), (x, y - 1)):
            if 0 <= c[0] < w and 0 <= c[1] < h and grid[c[1]][c[0]] == "." and c not in parked and c not in seen:
                seen.add(c)
                frontier.append(c)
    return False
sealed = {trace["agents"][i] for i in range(len(final)) if final[i] != goal[i] and not home(i)}
assert sealed, "no agent sealed off: the case tests nothing"
assert run["episodes"][0]["sealed"] == len(sealed), (run["episodes"][0]["sealed"], len(sealed))
flags = {a["name"]: a["sealed"] for a in run["stuck"]["agents"]}
assert {n for n, f in flags.items() if f} == sealed, flags
EOF
"$py" "$tmp/check_sealed.py" "$tmp/maze.run.json" "$tmp/maze.trace.json" "$maps/maze-32-32-2.map" "$tmp/maze.scen" ||
  fail "run: the agents sealed off do not match the trace"
# a mutant: one more agent marked sealed off must be refused
"$py" - "$tmp/maze.run.json" <<'EOF'
import json, sys
r = json.load(open(sys.argv[1]))
next(a for a in r["stuck"]["agents"] if not a["sealed"])["sealed"] = True
r["episodes"][0]["sealed"] += 1
json.dump(r, open(sys.argv[1] + ".bad", "w"))
EOF
"$py" "$tmp/check_sealed.py" "$tmp/maze.run.json.bad" "$tmp/maze.trace.json" "$maps/maze-32-32-2.map" "$tmp/maze.scen" \
  2>/dev/null && fail "the sealed-off check accepted a mutant"
id=pshield.scenario.E021
run 2 run --map "$maps/random-32-32-10.map" --scen "$maps/random-32-32-10-random-1.scen" --agents 100000 &&
  grep -q "$id.*random-32-32-10-random-1.scen" "$tmp/err" || fail "run --agents beyond the .scen: $(cat "$tmp/err")"
id=pshield.map.E006
run 2 run --map "$tmp/no-such.map" --agents 3 && grep -q "$id" "$tmp/err" || fail "run --map missing: $(cat "$tmp/err")"
run 2 run --map "$maps/random-32-32-10.map" || fail "run --map without --agents"
run 2 run --agents 3 || fail "run --agents without --map"
run 2 run "$src/examples/exp1-narrow-corridor.json" --map "$maps/random-32-32-10.map" --agents 3 ||
  fail "run with a scenario and --map"
fi

# --- bad arguments: exit 2 with an id ---------------------------------------
bad() {
  if run 2 experiment "$@"; then
    grep -q "$id" "$tmp/err" || fail "experiment $*: stderr lacks $id: $(cat "$tmp/err")"
  fi
}
id=pshield.experiment.E001
bad sweep --vary nothing -o "$tmp/x"
bad sweep --vary agents --inits 0 -o "$tmp/x"
bad sweep --vary agents --inits abc -o "$tmp/x"
bad sweep --vary agents --methods ours,magic -o "$tmp/x"
bad sweep --vary density --densities 0.1,,0.2 -o "$tmp/x"
bad sweep --vary density --densities 0.9 -o "$tmp/x"
bad sweep --vary agents --agents 80 -o "$tmp/x"
bad sweep --vary agents --rule sideways -o "$tmp/x"
bad sweep --vary agents --actions jump -o "$tmp/x"
bad sweep --vary agents --protocol telepathy -o "$tmp/x"
bad sweep --vary agents --tasks 5 -o "$tmp/x"
bad table1 --episodes 0 -o "$tmp/x"
bad table1 --scenarios exp9 -o "$tmp/x"
bad table1 --parked floating -o "$tmp/x"
: >"$tmp/file"
bad table1 --episodes 1 -o "$tmp/file/sub"
bad fleet --map "$src/data/movingai/random-32-32-10.map" --agents 0 -o "$tmp/x"
bad fleet --map "$src/data/movingai/random-32-32-10.map" --agents 4 --methods ours,iql -o "$tmp/x"
bad fleet --map "$src/data/movingai/random-32-32-10.map" --agents 4 --pretrain guess -o "$tmp/x"
id=pshield.experiment.E002
printf 'sweep,family\nk-dyna\n' >"$tmp/short.csv"
bad regret "$tmp/short.csv"
id=pshield.io.E001
bad regret "$tmp/no-such.csv"
bad plot "$tmp/no-such-dir"
run 2 experiment || fail "experiment without a subcommand"

if [ "$failures" -gt 0 ]; then
  echo "$failures failure(s)"
  exit 1
fi
echo "all experiment checks passed"
