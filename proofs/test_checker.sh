#!/usr/bin/env bash
# Mutation test of check_smt.sh: the checker must reject every wrong answer,
# and the lemma files must stop being unsat when their sensing condition is
# removed. Usage: test_checker.sh Z3 PROOFS_DIR
set -u
z3=$1
dir=$2
checker=$dir/check_smt.sh
smt=$dir/smt
failures=0
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

# must_fail REASON ARGS...: the checker must exit 1 and say REASON on stderr.
must_fail() {
  local reason=$1
  shift
  bash "$checker" "$@" >"$tmp/out" 2>"$tmp/err"
  local rc=$?
  if [ "$rc" -ne 1 ]; then
    echo "FAIL: check_smt.sh $* exited $rc, expected 1 ($reason)"
    failures=$((failures + 1))
  elif ! grep -q -- "$reason" "$tmp/err"; then
    echo "FAIL: check_smt.sh $* failed, but not with '$reason': $(cat "$tmp/err")"
    failures=$((failures + 1))
  else
    echo "ok: rejected ($reason): $*"
  fi
}

must_pass() {
  if bash "$checker" "$@" >"$tmp/out" 2>"$tmp/err"; then
    echo "ok: accepted: $*"
  else
    echo "FAIL: check_smt.sh $* should pass: $(cat "$tmp/err")"
    failures=$((failures + 1))
  fi
}

# fake_z3 NAME SCRIPT: writes a program that pretends to be z3 (it ignores its
# arguments and runs SCRIPT), to show the checker rejects each bad answer.
fake_z3() {
  printf '#!/usr/bin/env bash\n%s\n' "$2" >"$tmp/$1"
  chmod +x "$tmp/$1"
  echo "$tmp/$1"
}

lemma=$smt/l5_4conn_vertex.smt2
negative=$smt/l5_negative_4conn_rho11.smt2

# The checker is not vacuous: it accepts the right answers.
must_pass "$z3" "$lemma"
must_pass "$z3" "$negative"

# Wrong expectations with the real z3.
must_fail "expected unsat, got 'sat'" --expect unsat "$z3" "$negative"
must_fail "expected sat, got 'unsat'" --expect sat "$z3" "$lemma"
cp "$negative" "$tmp/renamed_lemma.smt2"
must_fail "expected unsat, got 'sat'" "$z3" "$tmp/renamed_lemma.smt2"

# Answers a real z3 can give that are not proofs.
must_fail "answered unknown" "$(fake_z3 unknown 'echo unknown')" "$lemma"
must_fail "timeout" "$(fake_z3 z3timeout 'echo timeout')" "$lemma"
must_fail "timeout" --timeout 1 "$(fake_z3 sleeper 'exec sleep 30')" "$lemma"
must_fail "reported an error" "$(fake_z3 error 'echo unsat; echo "(error \"line 9: oops\")"')" "$lemma"
must_fail "reported an error" "$z3" "$dir/CMakeLists.txt"
must_fail "exited with status 3" "$(fake_z3 crash 'echo unsat; exit 3')" "$lemma"
must_fail "printed nothing" "$(fake_z3 silent 'exit 0')" "$lemma"
must_fail "no model" "$(fake_z3 nomodel 'echo sat')" "$negative"
must_fail "unexpected output after unsat" "$(fake_z3 chatty 'echo unsat; echo sat')" "$lemma"
must_fail "cannot read" "$z3" "$tmp/missing.smt2"

# A lemma whose premises are inconsistent is vacuous and must be rejected.
printf '(declare-const x Int)\n(assert (> x x))\n; BEGIN NEGATED LEMMA\n(assert (= x 0))\n; END NEGATED LEMMA\n(check-sat)\n' \
  >"$tmp/vacuous.smt2"
must_fail "would be vacuous" "$z3" "$tmp/vacuous.smt2"
grep -v 'NEGATED LEMMA' "$lemma" >"$tmp/unmarked.smt2"
must_fail "exactly one NEGATED LEMMA block" "$z3" "$tmp/unmarked.smt2"

# Mutants of the lemmas: without the sensing condition each must become sat.
for f in "$smt"/l5_*.smt2 "$smt"/l4_*.smt2 "$smt"/l7_*.smt2; do
  case $(basename "$f") in *_negative_*) continue ;; esac
  grep -q '; CONDITION$' "$f" || { echo "FAIL: $f has no CONDITION line"; failures=$((failures + 1)); continue; }
  grep -v '; CONDITION$' "$f" >"$tmp/$(basename "$f")"
  must_fail "expected unsat, got 'sat'" "$z3" "$tmp/$(basename "$f")"
done

# Mutant of the monitor: i assumes that the 8-connected j is 4-connected (an
# under-approximating model, for which the compositional check must answer
# "inconclusive"); the lemma must then fail.
sed 's/(legalj (- qx xj) (- qy yj))/(and (move4 (- qx xj) (- qy yj)) (legalj (- qx xj) (- qy yj)))/' \
  "$smt/l5_8conn_vertex.smt2" >"$tmp/l5_8conn_vertex_underapprox.smt2"
if cmp -s "$smt/l5_8conn_vertex.smt2" "$tmp/l5_8conn_vertex_underapprox.smt2"; then
  echo "FAIL: the under-approximation mutant of l5_8conn_vertex did not change the file"
  failures=$((failures + 1))
fi
must_fail "expected unsat, got 'sat'" "$z3" "$tmp/l5_8conn_vertex_underapprox.smt2"

if [ "$failures" -ne 0 ]; then
  echo "$failures check(s) failed"
  exit 1
fi
echo "all checks passed"
