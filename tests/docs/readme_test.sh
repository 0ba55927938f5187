#!/bin/bash
# Runs every command of the README's "Using it" block, in order, as written,
# from a scratch folder laid out like a checkout (build/cli/pshield, examples,
# tests, data, tools), the way a new user would type them. A line whose
# comment starts "# exit N" must exit N (certify of a violated scenario
# exits 1); every other line must exit 0. A file a command reads must have
# been written by an earlier one, or ship with the repository.
# Usage: readme_test.sh PSHIELD_BINARY SOURCE_DIR
set -uo pipefail
pshield=$1
src=$2
unset PSHIELD_MAP_PATH
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
mkdir -p "$work/repo/build/cli"
ln -s "$pshield" "$work/repo/build/cli/pshield"
for d in examples tests data tools; do ln -s "$src/$d" "$work/repo/$d"; done
script="$work/readme.sh"
python3 - "$src/README.md" >"$script" <<'PY' || { echo "FAIL: no 'Using it' block in README.md"; exit 1; }
import re, shlex, sys
text = open(sys.argv[1], encoding="utf-8").read()
m = re.search(r"^## Using it\n(.*?)^## ", text, re.S | re.M)
block = re.search(r"^```sh\n(.*?)^```$", m.group(1), re.S | re.M).group(1)
print("failures=0")
print('__check() { if [ "$1" -ne "$2" ]; then echo "FAIL: exit $1, expected $2: $3"; failures=$((failures + 1)); fi; }')
n = 0
for line in block.splitlines():
    command = line.split("#", 1)[0].strip() if not line.lstrip().startswith("#") else ""
    if not command:
        continue
    want = 0
    comment = line[len(line.split("#", 1)[0]):]
    e = re.match(r"#\s*exit (\d)\b", comment)
    if e:
        want = int(e.group(1))
    n += 1
    print('echo "+ "' + shlex.quote(command))
    print(command)
    print("__check $? %d %s" % (want, shlex.quote(command)))
print('echo "readme: ran %d commands, $failures failed"' % n)
print('[ "$failures" -eq 0 ]')
if n < 30:
    sys.exit(1)
PY
cd "$work/repo"
if ! bash "$script" >"$work/out" 2>&1; then
  grep '^FAIL' "$work/out"
  echo "--- the last lines:"
  tail -20 "$work/out"
  exit 1
fi
tail -1 "$work/out"
# What the comments claim.
grep -q '"verdict": "violated"' bad.cert || { echo "FAIL: bad.cert is not violated"; exit 1; }
grep -q '"verdict": "certified"' exp2.cert || { echo "FAIL: exp2.cert is not certified"; exit 1; }
for f in exp1.trace.json exp1.html exp1.png bad.html warehouse.map warehouse.cert exp1.pml w.dot berlin-1000.scen \
  results/table1.csv results/sweep.csv merged/sweep.csv; do
  [ -e "$f" ] || { echo "FAIL: the README's commands did not write $f"; exit 1; }
done
