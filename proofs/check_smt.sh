#!/usr/bin/env bash
# Runs z3 on one query of proofs/smt and checks its answer.
# Usage: check_smt.sh [--expect auto|unsat|sat] [--timeout SECONDS] Z3 FILE
#
# auto (the default) decides by name: a file whose name contains "_negative_"
# is a negative control and must answer sat followed by a model (a line with
# define-fun); every other file states a lemma's negation and must answer
# exactly unsat. A lemma file must also hold one block between
# "; BEGIN NEGATED LEMMA" and "; END NEGATED LEMMA"; with that block removed
# the query must be sat, so that the unsat does not come from inconsistent
# premises. Anything else fails: unknown, timeout, an (error ...) line, a
# non-zero exit of z3, missing output. Exit 0 pass, 1 fail, 2 usage.
set -u

expect=auto
timeout_s=60
while [ $# -gt 2 ]; do
  case $1 in
    --expect) expect=$2; shift 2 ;;
    --timeout) timeout_s=$2; shift 2 ;;
    *) break ;;
  esac
done
if [ $# -ne 2 ] || [[ ! $expect =~ ^(auto|unsat|sat)$ ]] || [[ ! $timeout_s =~ ^[1-9][0-9]*$ ]]; then
  echo "usage: check_smt.sh [--expect auto|unsat|sat] [--timeout SECONDS] Z3 FILE" >&2
  exit 2
fi
z3=$1
file=$2
name=$(basename "$file")

fail() {
  echo "check_smt: $name: FAIL: $*" >&2
  exit 1
}

[ -r "$file" ] || fail "cannot read $file"
if [ "$expect" = auto ]; then
  case $name in
    *_negative_*) expect=sat ;;
    *) expect=unsat ;;
  esac
fi

# run_z3 QUERY WHAT: runs z3, leaves its output in $out and the wall time in $secs.
run_z3() {
  local start end rc
  start=$EPOCHREALTIME
  # z3's own -T timeout answers "timeout"; timeout(1) is the backstop.
  out=$(timeout -k 5 "$((timeout_s + 5))" "$z3" -smt2 -T:"$timeout_s" "$1" 2>&1)
  rc=$?
  end=$EPOCHREALTIME
  secs=$(awk -v a="$start" -v b="$end" 'BEGIN { printf "%.3f", b - a }')
  if [ "$rc" -eq 124 ] || [ "$rc" -eq 137 ]; then fail "$2: timeout after ${timeout_s} s"; fi
  local first=${out%%$'\n'*}
  if [ "$first" = timeout ]; then fail "$2: timeout after ${timeout_s} s"; fi
  if grep -q '(error' <<<"$out"; then fail "$2: z3 reported an error: $(grep -m1 '(error' <<<"$out")"; fi
  if [ "$rc" -ne 0 ]; then fail "$2: z3 exited with status $rc: $(head -c 300 <<<"$out")"; fi
  if [ -z "$out" ]; then fail "$2: z3 printed nothing"; fi
  if [ "$first" = unknown ]; then fail "$2: z3 answered unknown"; fi
}

run_z3 "$file" query
first=${out%%$'\n'*}
if [ "$expect" = unsat ]; then
  [ "$first" = unsat ] || fail "query: expected unsat, got '$first'"
  [ "$out" = unsat ] || fail "query: unexpected output after unsat: $(tail -n +2 <<<"$out" | head -c 300)"
  main_secs=$secs
  begins=$(grep -c '^; BEGIN NEGATED LEMMA$' "$file")
  ends=$(grep -c '^; END NEGATED LEMMA$' "$file")
  if [ "$begins" -ne 1 ] || [ "$ends" -ne 1 ]; then
    fail "needs exactly one NEGATED LEMMA block (found $begins BEGIN, $ends END)"
  fi
  tmp=$(mktemp "${TMPDIR:-/tmp}/check_smt.XXXXXX")
  trap 'rm -f "$tmp"' EXIT
  sed '/^; BEGIN NEGATED LEMMA$/,/^; END NEGATED LEMMA$/d' "$file" >"$tmp"
  run_z3 "$tmp" "premises without the negated lemma"
  vfirst=${out%%$'\n'*}
  [ "$vfirst" = sat ] || fail "premises without the negated lemma: expected sat, got '$vfirst' (the lemma would be vacuous)"
  echo "check_smt: $name: unsat in $main_secs s (premises alone: sat in $secs s)"
else
  [ "$first" = sat ] || fail "query: expected sat, got '$first'"
  grep -q 'define-fun' <<<"$out" || fail "query: sat but no model (no define-fun in the output)"
  echo "check_smt: $name: sat with a model in $secs s"
fi
exit 0
