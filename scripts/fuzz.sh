#!/usr/bin/env bash
# The fuzz campaign over pshield's readers: one libFuzzer target per file
# format (tests/fuzz/, docs/verification.md "Fuzzing the readers"). Configures
# a separate clang build (build-fuzz: the libraries with coverage feedback,
# AddressSanitizer and UBSan), builds the targets, gathers each one's seeds
# from the repository, and runs the targets one after another for N inputs
# each with -rss_limit_mb=2048 -timeout=10. Prints per target the inputs run,
# the time, the exit status and any file libFuzzer saved (a crash, leak,
# timeout or out-of-memory input), and exits 1 when any target found one.
#
# Usage: scripts/fuzz.sh [--runs N] [--jobs J] [--build-dir DIR] [--self-test] [target...]
#   --runs N       inputs per target (default 1000000)
#   --jobs J       libFuzzer processes per target (default 1; each runs N inputs)
#   --build-dir D  the clang build (default build-fuzz)
#   --self-test    show that the harness can fail: a target made to abort on a
#                  seed (PSHIELD_FUZZ_SELFTEST) must make this script fail,
#                  and the same target without it must pass; exits 0 when both hold
#   --list-seeds T print target T's seed files, one per line, and exit (needs no
#                  clang: the test suite's fuzz.replay.T replays them)
#   target         scenario map scen floorplan trace counterexample policy
#                  certificate explain (default: all)
# Needs clang++ and libFuzzer (Debian 12: clang and libclang-rt-14-dev).
set -uo pipefail

src=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
all_targets=(scenario map scen floorplan trace counterexample policy certificate explain)
runs=1000000
jobs=1
build=$src/build-fuzz
self_test=0
list_seeds=
targets=()
usage() { sed -n '2,/^set -uo/p' "${BASH_SOURCE[0]}" | sed '$d; s/^# \{0,1\}//'; }
while [ $# -gt 0 ]; do
  case $1 in
    --runs) runs=${2:?--runs needs a number}; shift 2 ;;
    --jobs) jobs=${2:?--jobs needs a number}; shift 2 ;;
    --build-dir) build=${2:?--build-dir needs a folder}; shift 2 ;;
    --self-test) self_test=1; shift ;;
    --list-seeds) list_seeds=${2:?--list-seeds needs a target}; shift 2 ;;
    -h | --help) usage; exit 0 ;;
    -*) echo "fuzz.sh: unknown option $1" >&2; usage >&2; exit 2 ;;
    *) targets+=("$1"); shift ;;
  esac
done
case $runs$jobs in *[!0-9]*) echo "fuzz.sh: --runs and --jobs take positive integers" >&2; exit 2 ;; esac
[ ${#targets[@]} -gt 0 ] || targets=("${all_targets[@]}")
for t in "${targets[@]}" ${list_seeds:+"$list_seeds"}; do
  case " ${all_targets[*]} " in *" $t "*) ;; *) echo "fuzz.sh: unknown target $t (one of: ${all_targets[*]})" >&2; exit 2 ;; esac
done
# Seeds: the repository's own files of each kind (small ones only), the bad-
# input corpus, and what pshield writes (tests/fuzz/corpus, tests/fuzz/make_seeds.sh).
small() { for f in "$@"; do [ -f "$f" ] && [ "$(stat -c %s "$f")" -le 8192 ] && printf '%s\n' "$f"; done; }
seed_files() {
  local bad=$src/tests/data/bad corpus=$src/tests/fuzz/corpus
  shopt -s nullglob
  case $1 in
    scenario) small "$src"/examples/*.json "$src"/examples/*/*.json "$src"/tests/data/good/*.json "$bad"/*.json ;;
    map) small "$src"/data/movingai/*.map "$bad"/maps/*.map ;;
    scen) small "$src"/data/movingai/*.scen "$bad"/maps/*.scen "$bad"/scen/*.scen ;;
    floorplan) small "$src"/examples/floorplans/*.json "$bad"/floorplans/*.json ;;
    trace) small "$corpus"/trace/* "$bad"/traces/* ;;
    policy) small "$corpus"/policy/* "$bad"/policies/* ;;
    certificate | counterexample | explain) small "$corpus"/certificate/* "$bad"/certificates/* ;;
  esac
}

if [ -n "$list_seeds" ]; then
  seed_files "$list_seeds"
  exit 0
fi
if ! command -v clang++ >/dev/null; then
  echo "fuzz.sh: clang++ not found; on Debian 12: apt-get install clang libclang-rt-14-dev" >&2
  exit 2
fi

# The build: only what the fuzz targets need (no tests, benchmarks or Python).
launcher=()
if command -v ccache >/dev/null; then launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache); fi
if [ ! -f "$build/build.ninja" ]; then
  cmake -S "$src" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release -DCMAKE_CXX_COMPILER=clang++ -DPSHIELD_FUZZ=ON \
    -DPSHIELD_BUILD_TESTS=OFF -DPSHIELD_BUILD_BENCH=OFF -DPSHIELD_BUILD_PYTHON=OFF "${launcher[@]}" >"$build.cmake.log" 2>&1 ||
    { cat "$build.cmake.log" >&2; echo "fuzz.sh: configuring $build failed" >&2; exit 2; }
fi
ninja -C "$build" $(printf 'pshield_fuzz_%s ' "${targets[@]}") >"$build/fuzz-build.log" 2>&1 ||
  { tail -40 "$build/fuzz-build.log" >&2; echo "fuzz.sh: building the fuzz targets failed" >&2; exit 2; }

# A libFuzzer dictionary for a JSON format, from its seeds: JSON's own
# tokens, every key and every short string value the seeds use.
make_dict() {
  /usr/bin/python3 - "$1" <<'PY'
import json, pathlib, sys
words = {'{', '}', '[', ']', ':', ',', '"', 'true', 'false', 'null', '-1', '0', '1e308', '1.5', '18446744073709551616'}
def walk(v):
    if isinstance(v, dict):
        for k, x in v.items():
            words.add('"%s"' % k)
            walk(x)
    elif isinstance(v, list):
        for x in v:
            walk(x)
    elif isinstance(v, str) and len(v) <= 40:
        words.add(json.dumps(v))
for f in sorted(pathlib.Path(sys.argv[1]).iterdir()):
    try:
        walk(json.loads(f.read_bytes()))
    except (ValueError, UnicodeDecodeError, RecursionError):
        pass
for w in sorted(words):
    print('"' + ''.join(c if c.isprintable() and c not in '"\\' else '\\x%02x' % ord(c) for c in w) + '"')
PY
}

work=$build/fuzz
failed=0
# run_target TARGET RUNS [ENV=VALUE...]: runs one campaign, prints its line, returns its status.
run_target() {
  local t=$1 n=$2
  shift 2
  local bin=$build/tests/fuzz/pshield_fuzz_$t seeds=$work/seeds/$t corpus=$work/corpus/$t findings=$work/findings/$t
  rm -rf "$seeds"
  mkdir -p "$seeds" "$corpus" "$findings"
  seed_files "$t" | while read -r f; do cp "$f" "$seeds/$(basename "$(dirname "$f")")_$(basename "$f")"; done
  local dict=()
  case $t in map | scen) ;; *) make_dict "$seeds" >"$work/$t.dict" && dict=(-dict="$work/$t.dict") ;; esac
  local par=()
  [ "$jobs" -gt 1 ] && par=(-jobs="$jobs" -workers="$jobs")
  local log=$work/$t.log start end rc
  rm -f "$work"/fuzz-*.log
  start=$(date +%s.%N)
  (cd "$work" && env "$@" "$bin" -runs="$n" -rss_limit_mb=2048 -timeout=10 -print_final_stats=1 "${dict[@]}" \
    "${par[@]}" -artifact_prefix="$findings/" "$corpus" "$seeds") >"$log" 2>&1
  rc=$?
  end=$(date +%s.%N)
  local executed
  executed=$(grep -h 'stat::number_of_executed_units' "$log" "$work"/fuzz-*.log 2>/dev/null | awk '{s += $2} END {print s + 0}')
  local found
  found=$(find "$findings" -type f -newer "$log.start" 2>/dev/null | tr '\n' ' ')
  printf '%-15s %10s inputs %8.1f s  exit %-3s %s\n' "$t" "$executed" "$(awk -v a="$start" -v b="$end" 'BEGIN {print b - a}')" "$rc" \
    "${found:+findings: $found}"
  [ "$rc" -eq 0 ] && [ -z "$found" ]
}

if [ "$self_test" -eq 1 ]; then
  work=$build/fuzz-self-test  # its own corpus and logs, apart from a campaign's
  rm -rf "$work"
  mkdir -p "$work"
  # A seed of the scenario target names this scenario; with the marker set
  # the target aborts on it, as a reader with a bug would.
  marker=two-agents-see-each-other
  touch "$work/scenario.log.start"
  if run_target scenario 2000 PSHIELD_FUZZ_SELFTEST="$marker" >"$work/self-test.out"; then
    cat "$work/self-test.out"
    echo "fuzz.sh self-test: FAIL: a target that aborts on a seed passed"
    exit 1
  fi
  cat "$work/self-test.out"
  grep -q 'fuzz self-test: the marker input was read' "$work/scenario.log" ||
    { echo "fuzz.sh self-test: FAIL: the target failed, but not on the marker"; exit 1; }
  rm -rf "$work/findings/scenario"
  touch "$work/scenario.log.start"
  run_target scenario 2000 || { echo "fuzz.sh self-test: FAIL: the unmodified target failed"; exit 1; }
  echo "fuzz.sh self-test: PASS (the marked target failed with a finding, the unmarked one passed)"
  exit 0
fi

mkdir -p "$work"
echo "fuzz.sh: $runs inputs per target, $jobs job(s), build $build"
for t in "${targets[@]}"; do
  touch "$work/$t.log.start"
  run_target "$t" "$runs" || failed=1
done
if [ "$failed" -ne 0 ]; then
  echo "fuzz.sh: findings above; each log is $work/TARGET.log, reproduce with $build/tests/fuzz/pshield_fuzz_TARGET FILE"
  exit 1
fi
echo "fuzz.sh: every target ran clean"
