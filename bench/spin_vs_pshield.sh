#!/usr/bin/env bash
# pshield's exhaustive check against SPIN on the same shielded system, side by
# side: bench/empty-8-8-3agents.json (the 8x8 empty map, 3 agents, sensing
# range 2) with W_0 = every safe joint state (initial "all"). Times
# `pshield certify --method exhaustive` against SPIN on the model that
# `pshield export --format promela` writes (spin -a and gcc reported apart
# from pan's search), checks that both give the same verdict, and prints the
# states each counts and the ratio of the times.
# Usage: bench/spin_vs_pshield.sh [PSHIELD_BINARY] [SCENARIO]   (needs spin, gcc)
set -eu
here=$(cd "$(dirname "$0")" && pwd)
bin=${1:-$here/../build/cli/pshield}
scen=${2:-$here/empty-8-8-3agents.json}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

now() { date +%s.%N; }
secs() { python3 -c "print(f'{$2 - $1:.3f}')"; }

echo "scenario: $scen, initial all"
echo "pshield: $("$bin" --version); $(spin -V | head -n 1); $(gcc --version | head -n 1)"

# pshield
t0=$(now)
set +e
"$bin" certify "$scen" --method exhaustive --initial all -o "$tmp/cert.json" 2>"$tmp/certify.err"
ps_rc=$?
set -e
t1=$(now)
ps_secs=$(secs "$t0" "$t1")
read -r ps_verdict ps_states ps_transitions ps_inner ps_depth < <(python3 -c '
import json, sys
c = json.load(open(sys.argv[1]))
s = c["stats"]
print(c["verdict"], s["states"], s["transitions"], "%.3f" % s["seconds"], s["depth"])' "$tmp/cert.json")
[ "$ps_rc" -le 1 ] || { cat "$tmp/certify.err"; exit 2; }

# SPIN: generate, compile, search
"$bin" export "$scen" --format promela --initial all -o "$tmp/model.pml" --quiet
cd "$tmp"
t0=$(now)
spin -a model.pml >spin.log
t1=$(now)
gcc -O2 -DSAFETY -o pan pan.c
t2=$(now)
depth=2000000
while :; do
  t3=$(now)
  ./pan -m"$depth" -w24 >pan.log 2>&1 || true
  t4=$(now)
  grep -q 'max search depth too small' pan.log || break
  depth=$((depth * 4))
done
spin_secs=$(secs "$t0" "$t1")
gcc_secs=$(secs "$t1" "$t2")
pan_secs=$(secs "$t3" "$t4")
errors=$(sed -n 's/.*errors: \([0-9][0-9]*\).*/\1/p' pan.log | head -n 1)
sp_states=$(awk '/states, stored/ {print $1; exit}' pan.log)
sp_transitions=$(awk '/transitions \(= stored\+matched\)/ {print $1; exit}' pan.log)
sp_atomic=$(awk '/atomic steps/ {print $1; exit}' pan.log)
sp_mem=$(awk '/total actual memory usage/ {print $1; exit}' pan.log)
sp_depth=$(sed -n 's/.*depth reached \([0-9]*\).*/\1/p' pan.log)
sp_vector=$(sed -n 's/^State-vector \([0-9]*\) byte.*/\1/p' pan.log)
sp_verdict=$([ "$errors" = 0 ] && echo certified || echo violated)
ps_mem=$(python3 -c 'import json, sys; print("%.1f" % (json.load(open(sys.argv[1]))["stats"]["peak_memory_bytes"] / 2**20))' \
  "$tmp/cert.json")

printf '\n%-28s %14s %14s\n' "" pshield SPIN
printf '%-28s %14s %14s\n' verdict "$ps_verdict" "$sp_verdict"
printf '%-28s %14s %14s\n' "states" "$ps_states" "$sp_states"
printf '%-28s %14s %14s\n' "transitions" "$ps_transitions" "$sp_transitions"
printf '%-28s %14s %14s\n' "pan atomic steps" "" "$sp_atomic"
printf '%-28s %14s %14s\n' "depth (BFS levels, DFS)" "$ps_depth" "$sp_depth"
printf '%-28s %14s %14s\n' "state vector (bytes)" "" "$sp_vector"
printf '%-28s %14s %14s\n' "memory (MiB)" "$ps_mem" "$sp_mem"
printf '%-28s %14s %14s\n' "spin -a (s)" "" "$spin_secs"
printf '%-28s %14s %14s\n' "gcc pan.c (s)" "" "$gcc_secs"
printf '%-28s %14s %14s\n' "search (s)" "$ps_inner" "$pan_secs"
printf '%-28s %14s %14s\n' "whole run, wall (s)" "$ps_secs" \
  "$(python3 -c "print(f'{$spin_secs + $gcc_secs + $pan_secs:.3f}')")"
echo
echo "pan stores init's own states too: its initial state and, for initial all, the dead end of the"
echo "discarded choices of positions, so SPIN's count is pshield's + 2 here: $sp_states = $ps_states + $((sp_states - ps_states))"
python3 -c "
ps, pan, tot = $ps_inner, $pan_secs, $spin_secs + $gcc_secs + $pan_secs
print(f'ratio SPIN / pshield: search {pan / ps:.1f}x; with spin -a and gcc {tot / $ps_secs:.1f}x (pshield whole run)')"
if [ "$ps_verdict" != "$sp_verdict" ]; then
  echo "MISMATCH: pshield says $ps_verdict, SPIN says $sp_verdict"
  exit 1
fi
