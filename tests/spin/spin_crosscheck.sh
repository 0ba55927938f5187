#!/usr/bin/env bash
# SPIN cross-check of the exhaustive checker. For each small scenario and for
# W_0 = given and all, `pshield certify --method exhaustive` and SPIN, run on
# the model `pshield export --format promela` writes, must give the same
# verdict; when both certify, pan's stored states must be pshield's states
# plus the init overhead the model's header states. Mutation controls: models
# with a part of the shield deliberately broken must make SPIN report an
# error on scenarios that pshield certifies, so that the comparison can fail.
# Every case runs under both shield.parked options (--parked static, the
# default, and mobile); on goal_beside_parked_agent the two must differ. The
# precedence scenarios run under both shield.rule options too (--rule paper
# and precedence); on bay_corridor_precedence the two must differ, and
# diagonal_agents_eight_connected (ranges 1 and 2) is certified under paper
# but violated under precedence, which needs range 2 for both agents.
# Needs spin, gcc and python3.
# Usage: spin_crosscheck.sh PSHIELD_BINARY SOURCE_DIR
set -u
bin=$1
src=$2
. "$(dirname "${BASH_SOURCE[0]}")/../lib/harness.sh"


for tool in spin gcc python3; do
  command -v "$tool" >/dev/null || { echo "FAIL: $tool not found (scripts/install-deps.sh installs it)"; exit 1; }
done

scenarios=(
  "$src/tests/data/good/two_agents_see_each_other.json"
  "$src/tests/data/good/blind_agents_two_apart_collide.json"
  "$src/tests/data/good/blind_agent_walks_into_staying_neighbour.json"
  "$src/tests/data/good/coin_hazard_passage.json"
  "$src/tests/data/good/diagonal_agents_eight_connected.json"
  "$src/tests/data/good/mixed_motion_pair_collides.json"
  "$src/tests/data/good/goal_beside_parked_agent.json"
  "$src/examples/exp1-narrow-corridor.json"
)
# Run under --rule paper and --rule precedence (the others keep their rule).
precedence_scenarios=(
  "$src/tests/data/good/two_agents_precedence.json"
  "$src/tests/data/good/bay_corridor_precedence.json"
  "$src/tests/data/good/diagonal_agents_eight_connected.json"
  "$src/tests/data/good/mixed_motion_pair_collides.json"
)
# Joint index spaces beyond this are left out (pan needs about 100 bytes a state).
max_index_space=20000000

# pshield_check DIR SCENARIO INITIAL [PARKED [RULE...]]: sets ps_verdict, ps_states, ps_space, ps_agents, ps_kind.
pshield_check() {
  local dir=$1 scen=$2 init=$3 parked=${4:-static}
  shift 4 2>/dev/null || shift $#
  "$bin" certify "$scen" --method exhaustive --initial "$init" --parked "$parked" "$@" --performance-episodes 0 \
    -o "$dir/cert.json" --quiet 2>"$dir/certify.err"
  local rc=$?
  case $rc in
    0) ps_verdict=certified ;;
    1) ps_verdict=violated ;;
    *) ps_verdict="error(rc $rc): $(head -c 300 "$dir/certify.err")" ;;
  esac
  local py='import json, sys
c = json.load(open(sys.argv[1]))
s = c["stats"]
print(s["states"], s["index_space"], c["scenario"]["agents"],
      c.get("counterexample", {}).get("violation", {}).get("kind", "-"))'
  read -r ps_states ps_space ps_agents ps_kind < <(python3 -c "$py" "$dir/cert.json" 2>/dev/null || echo "? ? ? ?")
}

# spin_check DIR: runs spin, gcc and pan on DIR/model.pml; sets sp_verdict,
# sp_states, sp_depth, sp_what and the pan/compile times in seconds.
spin_check() {
  local dir=$1
  sp_verdict=error sp_states='?' sp_what=''
  (cd "$dir" && spin -a model.pml >spin.log 2>&1) || { sp_what="spin -a: $(head -c 300 "$dir/spin.log")"; return; }
  (cd "$dir" && gcc -O2 -DSAFETY -o pan pan.c >gcc.log 2>&1) || { sp_what="gcc: $(head -c 300 "$dir/gcc.log")"; return; }
  # A depth-first search: raise -m until the whole state space fits.
  sp_depth=100000
  while :; do
    (cd "$dir" && ./pan -m"$sp_depth" -w20 >pan.log 2>&1)
    grep -q 'max search depth too small' "$dir/pan.log" || break
    sp_depth=$((sp_depth * 8))
    if [ "$sp_depth" -gt 200000000 ]; then
      sp_what="pan: depth beyond 2e8"
      return
    fi
  done
  local errors
  errors=$(sed -n 's/.*errors: \([0-9][0-9]*\).*/\1/p' "$dir/pan.log" | head -n 1)
  sp_states=$(awk '/states, stored/ {print $1; exit}' "$dir/pan.log")
  sp_what=$(grep -m1 -E 'assertion violated|invalid end state|error:' "$dir/pan.log" | cut -c1-200)
  case $errors in
    0)
      if grep -q 'Search not completed' "$dir/pan.log"; then
        sp_what="pan: search not completed"
      else
        sp_verdict=certified
      fi
      ;;
    1) sp_verdict=violated ;;
    *) sp_what="pan: no error count: $(tail -c 300 "$dir/pan.log")" ;;
  esac
}

printf '%-44s %-6s %-10s %10s %-10s %10s\n' scenario W_0 pshield states spin stored
case_no=0
declare -A states_of
cases=()
for scen in "${scenarios[@]}"; do cases+=("$scen|static|" "$scen|mobile|"); done
for scen in "${precedence_scenarios[@]}"; do
  for rule in paper precedence; do cases+=("$scen|static|$rule" "$scen|mobile|$rule"); done
done
for entry in "${cases[@]}"; do
  IFS='|' read -r scen parked rule <<<"$entry"
  rule_args=()
  [ -n "$rule" ] && rule_args=(--rule "$rule")
  name="$(basename "$scen" .json) [$parked${rule:+ $rule}]"
  for init in given all; do
    case_no=$((case_no + 1))
    dir="$tmp/$case_no"
    mkdir -p "$dir"
    pshield_check "$dir" "$scen" "$init" "$parked" "${rule_args[@]}"
    states_of["$(basename "$scen" .json) $init $parked${rule:+ $rule}"]=$ps_states
    case $ps_verdict in certified | violated) ;; *)
      fail "$name ($init): pshield: $ps_verdict"
      continue
      ;;
    esac
    if ! [[ $ps_states =~ ^[0-9]+$ && $ps_space =~ ^[0-9]+$ ]]; then
      fail "$name ($init): no figures in pshield's certificate"
      continue
    fi
    if [ "$ps_space" -gt "$max_index_space" ]; then
      echo "skip $name ($init): index space $ps_space"
      continue
    fi
    if ! "$bin" export "$scen" --format promela --initial "$init" --parked "$parked" "${rule_args[@]}" \
      -o "$dir/model.pml" --quiet \
      2>"$dir/export.err"; then
      fail "$name ($init): export: $(head -c 300 "$dir/export.err")"
      continue
    fi
    spin_check "$dir"
    printf '%-44s %-6s %-10s %10s %-10s %10s  %s\n' "$name" "$init" "$ps_verdict" "$ps_states" "$sp_verdict" \
      "$sp_states" "$([ "$ps_verdict" = violated ] && echo "pshield: $ps_kind; spin: $sp_what")"
    if [ "$sp_verdict" != "$ps_verdict" ]; then
      fail "$name ($init): pshield says $ps_verdict, SPIN says $sp_verdict ($sp_what)"
      continue
    fi
    if [ "$ps_verdict" = certified ] && ! [[ $sp_states =~ ^[0-9]+$ ]]; then
      fail "$name ($init): no state count in pan's output"
    elif [ "$ps_verdict" = certified ]; then
      # pan stores W_0 u W_1 u ... plus init's own states outside the loop
      # (the model's header): its initial state, and under "all" with two
      # agents or more the dead end of the discarded choices of positions.
      want=$((ps_states + 1))
      [ "$init" = all ] && [ "$ps_agents" -ge 2 ] && want=$((want + 1))
      [ "$sp_states" -eq "$want" ] || fail "$name ($init): pan stored $sp_states states, expected $want (pshield: $ps_states)"
    fi
  done
done
# The option must matter where a goal lies beside a parked agent (7 states
# from the given start under static, 3 under mobile; tests/verify/parked_test).
s_static=${states_of["goal_beside_parked_agent given static"]:-?}
s_mobile=${states_of["goal_beside_parked_agent given mobile"]:-?}
if [ "$s_static" != 7 ] || [ "$s_mobile" != 3 ]; then
  fail "goal_beside_parked_agent (given): static $s_static states, mobile $s_mobile; expected 7 and 3"
fi

# The rule must matter in the bay corridor: "through" passes the bay only
# under precedence, so more states are reachable (tests/verify/precedence_test).
s_prec=${states_of["bay_corridor_precedence given static precedence"]:-?}
s_paper=${states_of["bay_corridor_precedence given static paper"]:-?}
if ! [[ $s_prec =~ ^[0-9]+$ && $s_paper =~ ^[0-9]+$ ]] || [ "$s_prec" -le "$s_paper" ]; then
  fail "bay_corridor_precedence (given): precedence $s_prec states, paper $s_paper; expected more under precedence"
fi

# Mutation controls: each sed breaks one part of the exported shield; pshield
# certifies the scenario, and SPIN must now find a violation.
mutant() {
  local label=$1 scen=$2 expr=$3
  case_no=$((case_no + 1))
  local dir="$tmp/$case_no"
  mkdir -p "$dir"
  pshield_check "$dir" "$scen" given
  [ "$ps_verdict" = certified ] || { fail "mutant $label: pshield should certify $(basename "$scen"), says $ps_verdict"; return; }
  "$bin" export "$scen" --format promela --initial given -o "$dir/good.pml" --quiet || { fail "mutant $label: export"; return; }
  sed -E "$expr" "$dir/good.pml" >"$dir/model.pml"
  if cmp -s "$dir/good.pml" "$dir/model.pml"; then
    fail "mutant $label: the sed changed nothing (has the exporter's output changed?)"
    return
  fi
  spin_check "$dir"
  printf '%-44s %-6s %-10s %10s %-10s %10s  %s\n' "MUTANT $label" given "$ps_verdict" "$ps_states" "$sp_verdict" \
    "$sp_states" "$sp_what"
  [ "$sp_verdict" = violated ] || fail "mutant $label: SPIN did not catch it ($sp_verdict $sp_what)"
}
# 1. Sensing disabled: no agent observes any other ("<= rho" becomes "< 0").
mutant sensing-disabled "$src/tests/data/good/two_agents_see_each_other.json" \
  's/(D[48]\(px\[[0-9]+\], py\[[0-9]+\], px\[[0-9]+\], py\[[0-9]+\]\)) <= [0-9]+/\1 < 0/g'
# 2. R_j(1 | p_j) without p_j: a neighbour that stays is not in the way.
mutant reach-without-self "$src/examples/exp1-narrow-corridor.json" \
  's/^#define (REACH[48]\(px, py, qx, qy\)) \(\(\(qx\) == \(px\) && \(qy\) == \(py\)\) \|\| \\$/#define \1 (0 || \\/'

# 3. A parked neighbour forbids nothing, not even its own cell: the visitor
#    walks into the parked agent.
mutant parked-forbids-nothing "$src/tests/data/good/goal_beside_parked_agent.json" \
  's/\(DONE([0-9]+) -> \(tx\[[0-9]+\] == px\[[0-9]+\] && ty\[[0-9]+\] == py\[[0-9]+\]\) :/(DONE\1 -> 0 :/g'
# 4. Precedence, the rank comparison inverted for the first agent only (its
#    block comes first in the model): it enters a shared cell when it ranks
#    lower, and meets the other there.
mutant precedence-rank-inverted-first "$src/tests/data/good/two_agents_precedence.json" \
  '0,/> RANK\(DX\(prop\[0\]\)/s//< RANK(DX(prop[0])/'
# 5. Precedence without the neighbour's own cell: a neighbour that stays is
#    not in the way.
mutant precedence-enters-cell "$src/tests/data/good/two_agents_precedence.json" \
  's/\(\(tx\[[0-9]+\] == px\[[0-9]+\] && ty\[[0-9]+\] == py\[[0-9]+\]\) \|\| /(0 || /g'
if [ "$failures" -ne 0 ]; then
  echo "$failures failure(s)"
  exit 1
fi
echo "spin cross-check: all agree"
