#!/usr/bin/env bash
# Downloads MovingAI MAPF benchmark maps (and optionally their scenario files)
# by name into a folder. The maps the tests and examples use already ship in
# data/movingai; this is for the rest of the benchmark (data/README.md).
#
# Usage: scripts/fetch-maps.sh [-o DIR] [--scen random|even] NAME...
#   NAME       a map of the MovingAI MAPF set, with or without .map
#   -o DIR     where to put the files (default: ./maps)
#   --scen S   also extract NAME-S-1.scen .. NAME-S-25.scen
# Exit: 0 done, 1 download or extraction failed, 2 bad usage.
set -euo pipefail

base_url=${PSHIELD_MOVINGAI_URL:-https://movingai.com/benchmarks/mapf}
out=maps
scen=""
names=()

usage() {
  sed -n '6,9p' "$0" | sed 's/^# \{0,1\}//' >&2
  exit 2
}

while [ $# -gt 0 ]; do
  case $1 in
    -o) [ $# -ge 2 ] || usage; out=$2; shift 2 ;;
    --scen) [ $# -ge 2 ] || usage; scen=$2; shift 2 ;;
    -h | --help) usage ;;
    -*) echo "fetch-maps: unknown option $1" >&2; usage ;;
    *) names+=("${1%.map}"); shift ;;
  esac
done
[ ${#names[@]} -gt 0 ] || { echo "fetch-maps: name at least one map (e.g. den520d)" >&2; usage; }
case $scen in "" | random | even) ;; *) echo "fetch-maps: --scen is random or even, not '$scen'" >&2; exit 2 ;; esac
for n in "${names[@]}"; do
  case $n in */* | "" | .*) echo "fetch-maps: '$n' is not a map name" >&2; exit 2 ;; esac
done
command -v curl >/dev/null || { echo "fetch-maps: needs curl" >&2; exit 1; }
command -v python3 >/dev/null || { echo "fetch-maps: needs python3 (to unpack the archives)" >&2; exit 1; }

mkdir -p "$out/.cache"

# fetch ARCHIVE: downloads $base_url/ARCHIVE into $out/.cache once.
fetch() {
  local zip="$out/.cache/$1"
  [ -s "$zip" ] && return 0
  echo "fetch-maps: downloading $base_url/$1" >&2
  # A connect timeout so that a machine without network fails fast instead
  # of hanging; a total cap for a stalled transfer.
  if ! curl --fail --silent --show-error --location --connect-timeout 15 --max-time 900 \
    -o "$zip.part" "$base_url/$1"; then
    rm -f "$zip.part"
    echo "fetch-maps: could not download $base_url/$1 (no network access, or the server is unreachable)." >&2
    echo "fetch-maps: the maps the tests and examples need are already in data/movingai." >&2
    exit 1
  fi
  mv "$zip.part" "$zip"
}

# extract ARCHIVE PATTERN...: copies the members whose base name matches a
# pattern into $out, flat; fails naming a pattern that matched nothing.
extract() {
  local zip="$out/.cache/$1"
  shift
  python3 - "$zip" "$out" "$@" <<'PY'
import fnmatch, os, sys, zipfile
zip_path, out, patterns = sys.argv[1], sys.argv[2], sys.argv[3:]
try:
    z = zipfile.ZipFile(zip_path)
except zipfile.BadZipFile:
    sys.exit(f"fetch-maps: {zip_path} is not a zip archive; delete it and try again")
members = [m for m in z.namelist() if not m.endswith("/")]
missing = []
for pat in patterns:
    hits = [m for m in members if fnmatch.fnmatchcase(os.path.basename(m), pat)]
    if not hits:
        missing.append(pat)
    for m in hits:
        dest = os.path.join(out, os.path.basename(m))
        with z.open(m) as src, open(dest, "wb") as dst:
            dst.write(src.read())
        print(dest)
if missing:
    sys.exit("fetch-maps: not in " + os.path.basename(zip_path) + ": " + ", ".join(missing))
PY
}

fetch mapf-map.zip
patterns=()
for n in "${names[@]}"; do patterns+=("$n.map"); done
extract mapf-map.zip "${patterns[@]}"
if [ -n "$scen" ]; then
  fetch "mapf-scen-$scen.zip"
  patterns=()
  for n in "${names[@]}"; do patterns+=("$n-$scen-*.scen"); done
  extract "mapf-scen-$scen.zip" "${patterns[@]}"
fi
echo "fetch-maps: done; use them with PSHIELD_MAP_PATH=$out" >&2
