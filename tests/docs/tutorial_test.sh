#!/bin/bash
# Runs every ```sh block of docs/tutorial.md, in order, as written, from a
# scratch copy of the repository's layout, with the built pshield first on
# PATH. The tutorial sets PSHIELD_MAP_PATH itself, to the maps that ship in
# data/movingai, so the caller's value is dropped: the commands must work as a
# new user types them.
set -euo pipefail
pshield=$1
src=$2
unset PSHIELD_MAP_PATH
[ -f "$src/data/movingai/room-32-32-4.map" ] || { echo "FAIL: data/movingai/room-32-32-4.map is missing"; exit 1; }
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
mkdir -p "$work/repo/build/cli"
ln -s "$pshield" "$work/repo/build/cli/pshield"
ln -s "$src/examples" "$work/repo/examples"
ln -s "$src/tests" "$work/repo/tests"
ln -s "$src/data" "$work/repo/data"
script="$work/tutorial.sh"
{
  echo 'set -euo pipefail'
  awk '/^```sh$/{on=1; next} /^```$/{on=0; next} on' "$src/docs/tutorial.md"
} >"$script"
[ "$(grep -c . "$script")" -gt 20 ] || { echo "FAIL: found no commands in docs/tutorial.md"; exit 1; }
cd "$work/repo"
if ! bash "$script" >"$work/out" 2>&1; then
  echo "FAIL: a tutorial command failed:"
  tail -20 "$work/out"
  exit 1
fi
t="$work/repo/tutorial"
for f in room-6.cert room-6.policy.json room-6.trace.json room-6.html room-6.png room-6-vanish.png blind.cert \
  blind.html warehouse.map warehouse.cert warehouse.svg; do
  [ -s "$t/$f" ] || { echo "FAIL: the tutorial did not write $f"; exit 1; }
done
grep -q '"verdict": "certified"' "$t/room-6.cert" || { echo "FAIL: room-6 is not certified"; exit 1; }
grep -q '"verdict": "violated"' "$t/blind.cert" || { echo "FAIL: the blind pair is not violated"; exit 1; }
# What the text claims: with vanish every agent arrives in every episode.
python3 - "$t/room-6-vanish.run.json" <<'PY'
import json, sys
r = json.load(open(sys.argv[1]))
assert all(e["success"] == 1.0 for e in r["episodes"]), [e["success"] for e in r["episodes"]]
PY
# And section 3's: all six home in every episode under either method; under
# --parked mobile Ours still gets all six home and MIS five of six.
cd "$t"
for run in "ours" "mis" "ours --parked mobile" "mis --parked mobile"; do
  # shellcheck disable=SC2086
  PSHIELD_MAP_PATH="$src/data/movingai" "$pshield" run room-6.json --method $run --policy room-6.policy.json --episodes 5 --json >"$work/claim.json"
  python3 - "$work/claim.json" "$run" <<'PY'
import json, sys
r = json.load(open(sys.argv[1]))
want = 5 / 6 if sys.argv[2] == "mis --parked mobile" else 1.0
got = [e["success"] for e in r["episodes"]]
assert all(abs(s - want) < 1e-9 for s in got), (sys.argv[2], got)
PY
done
echo "tutorial: every command ran"
