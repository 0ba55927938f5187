#!/bin/bash
# scripts/fetch-maps.sh: fails fast and clearly without network, extracts the
# named maps (and scens) from the benchmark's archives, refuses unknown names
# and bad usage. The archives are faked locally (file:// URL): the test
# machine has no network.
set -u
src=$1
fetch="$src/scripts/fetch-maps.sh"
. "$(dirname "${BASH_SOURCE[0]}")/../lib/harness.sh"

# No server: a clear message, exit 1, and quickly (connection refused on a
# closed local port; the real host fails on DNS or the connect timeout).
start=$(date +%s)
PSHIELD_MOVINGAI_URL=http://127.0.0.1:9/mapf "$fetch" -o "$tmp/none" den520d 2>"$tmp/err"
rc=$?
[ "$rc" -eq 1 ] || fail "unreachable server: exit $rc, expected 1"
grep -q 'could not download' "$tmp/err" || fail "unreachable server: no clear message: $(cat "$tmp/err")"
[ $(($(date +%s) - start)) -lt 30 ] || fail "unreachable server: took more than 30 s"
ls "$tmp/none"/*.map >/dev/null 2>&1 && fail "unreachable server: a map was written"

# A local copy of the archives' layout.
mkdir -p "$tmp/server"
python3 - "$tmp/server" "$src/data/movingai" <<'PY'
import os, sys, zipfile
server, data = sys.argv[1:]
with zipfile.ZipFile(os.path.join(server, "mapf-map.zip"), "w") as z:
    for m in ("room-32-32-4.map", "empty-8-8.map"):
        z.write(os.path.join(data, m), "mapf-map/" + m)
with zipfile.ZipFile(os.path.join(server, "mapf-scen-random.zip"), "w") as z:
    for k in (1, 2):
        z.writestr(f"scen-random/room-32-32-4-random-{k}.scen", "version 1\n0\troom-32-32-4.map\t32\t32\t1\t1\t2\t1\t1\n")
PY
export PSHIELD_MOVINGAI_URL="file://$tmp/server"
"$fetch" -o "$tmp/maps" room-32-32-4.map --scen random >"$tmp/out" 2>"$tmp/err" || fail "fetch: $(cat "$tmp/err")"
cmp -s "$tmp/maps/room-32-32-4.map" "$src/data/movingai/room-32-32-4.map" || fail "room-32-32-4.map not extracted as is"
[ -f "$tmp/maps/room-32-32-4-random-1.scen" ] && [ -f "$tmp/maps/room-32-32-4-random-2.scen" ] || fail "scens not extracted"
"$fetch" -o "$tmp/maps" empty-8-8 >"$tmp/out" 2>"$tmp/err" || fail "fetch without .map: $(cat "$tmp/err")"
[ -f "$tmp/maps/empty-8-8.map" ] || fail "a name without .map was not fetched"

"$fetch" -o "$tmp/maps" empty-8-8 --scen random >/dev/null 2>"$tmp/err"
rc=$?
[ "$rc" -eq 1 ] && grep -q 'not in mapf-scen-random.zip: empty-8-8-random-\*.scen' "$tmp/err" ||
  fail "a map without scens: exit $rc, $(cat "$tmp/err")"

"$fetch" -o "$tmp/maps" no-such-map 2>"$tmp/err"
rc=$?
[ "$rc" -eq 1 ] && grep -q 'not in mapf-map.zip: no-such-map.map' "$tmp/err" || fail "unknown name: exit $rc, $(cat "$tmp/err")"

for bad in "" "--scen odd x" "-x y" "../x"; do
  # shellcheck disable=SC2086
  "$fetch" -o "$tmp/maps" $bad 2>/dev/null
  rc=$?
  [ "$rc" -eq 2 ] || fail "usage '$bad': exit $rc, expected 2"
done

echo "fetch-maps tests: $failures failures"
[ "$failures" -eq 0 ]
