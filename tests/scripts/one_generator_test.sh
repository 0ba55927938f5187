#!/usr/bin/env bash
# scripts/check-one-generator.py: the tool's sources draw random numbers only
# through models/rng.hpp, and the check notices each kind of draw that does
# not (mutants injected into a scratch tree).
set -u
src=$1
py=/usr/bin/python3
[ -x "$py" ] || py=$(command -v python3)
check=$src/scripts/check-one-generator.py
. "$(dirname "${BASH_SOURCE[0]}")/../lib/harness.sh"
out=$("$py" "$check" "$src") || fail "the sources draw outside models/rng.hpp: $out"
mkdir -p "$tmp/runtime/src" "$tmp/tests"
echo 'std::mt19937_64 rng(1); // fine in a test' >"$tmp/tests/t.cpp"
"$py" "$check" "$tmp" >/dev/null || fail "a clean tree (draws in tests/ only) was refused"
for line in 'std::mt19937_64 rng(seed);' 'std::uniform_int_distribution<int> d(0, 3);' 'int k = rand();' \
  'std::random_device dev;' '#include <random>' 'std::shuffle(v.begin(), v.end(), g);'; do
  printf '%s\n' "$line" >"$tmp/runtime/src/bad.cpp"
  "$py" "$check" "$tmp" | grep -q 'runtime/src/bad.cpp:1' || fail "the check missed: $line"
done
printf '// std::mt19937 in a comment\nint x = 0;\n' >"$tmp/runtime/src/bad.cpp"
"$py" "$check" "$tmp" >/dev/null || fail "a comment was taken for a draw"
[ "$failures" -eq 0 ] || exit 1
echo "one generator: all checks passed"
