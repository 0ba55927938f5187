# The shared preamble of the project's shell tests, sourced right after
# `set -u`: `failures` counts failed checks, `fail MESSAGE` records one,
# and `$tmp` is a scratch folder removed when the test exits.
failures=0
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $*"; failures=$((failures + 1)); }
