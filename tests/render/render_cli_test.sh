#!/usr/bin/env bash
# End-to-end tests of pshield render: SVG, PNG and HTML from a real trace and
# certificate, the SVG read back as XML and compared with the trace, and bad
# input (exit 2 with an id naming the file). Usage: render_cli_test.sh PSHIELD SOURCE_DIR
set -u
bin=$1
src=$2
. "$(dirname "${BASH_SOURCE[0]}")/../lib/harness.sh"

py=/usr/bin/python3
[ -x "$py" ] || py=$(command -v python3)


# run EXPECTED_RC ARGS...: runs pshield, keeps stdout/stderr in $tmp/out, $tmp/err
run() {
  local want=$1
  shift
  "$bin" "$@" >"$tmp/out" 2>"$tmp/err"
  local rc=$?
  if [ "$rc" -ne "$want" ]; then
    fail "pshield $* exited $rc, expected $want; stderr: $(head -c 400 "$tmp/err")"
    return 1
  fi
  return 0
}

exp1="$src/examples/exp1-narrow-corridor.json"
blind="$src/tests/data/good/blind_agents_two_apart_collide.json"

run 0 render --help && grep -qi 'usage' "$tmp/out" || fail "render --help prints no usage"
run 0 run "$exp1" --method greedy --episodes 1 --seed 1 --trace "$tmp/t.json" --quiet
run 1 certify "$blind" -o "$tmp/bad.cert" --quiet

# SVG: well-formed XML, one triangle per agent at the trace's first positions,
# each path through the trace's positions, walls exactly the blocked cells
run 0 render "$exp1" --trace "$tmp/t.json" -o "$tmp/exp1.svg" && grep -q "wrote $tmp/exp1.svg" "$tmp/out" ||
  fail "render reports nothing: $(cat "$tmp/out")"
"$py" - "$tmp/exp1.svg" "$tmp/t.json" "$exp1" <<'PY' || fail "exp1.svg does not match the trace"
import json, re, sys
import xml.etree.ElementTree as ET
ns = {"s": "http://www.w3.org/2000/svg"}
root = ET.parse(sys.argv[1]).getroot()
trace = json.load(open(sys.argv[2]))
rows = json.load(open(sys.argv[3]))["map"]["rows"]
agents = root.findall(".//s:g[@class='agent']", ns)
assert len(agents) == len(trace["agents"]) == 2, len(agents)
assert len(root.findall(".//s:polygon[@class='agent-shape']", ns)) == 2
for i, g in enumerate(agents):
    assert [int(g.get("data-x")), int(g.get("data-y"))] == trace["steps"][0]["positions"][i], g.attrib
    pts = [tuple(float(v) for v in p.split(",")) for p in root.find(f".//s:polyline[@id='path-{i}']", ns).get("points").split()]
    cells = [s["positions"][i] for s in trace["steps"]] + [trace["final_positions"][i]]
    want = [(x + 0.5, y + 0.5) for k, (x, y) in enumerate(cells) if k == 0 or cells[k - 1] != [x, y]]
    assert pts == want, (i, pts, want)
walls = set()
for x, y, n in re.findall(r"M(\d+) (\d+)h(\d+)v1h-\3z", root.find(".//s:path[@id='walls']", ns).get("d")):
    walls |= {(int(x) + k, int(y)) for k in range(int(n))}
assert walls == {(x, y) for y, r in enumerate(rows) for x, c in enumerate(r) if c == "#"}, walls
m = root.find(".//s:svg[@id='map']", ns)
assert root.get("id") == "picture" and m.get("width") == "432" and m.get("viewBox") == "0 0 9 9", m.attrib
PY

# a violated certificate: the counterexample, its step numbers and the violation cell
run 0 render "$blind" --cert "$tmp/bad.cert" -o "$tmp/cex.svg" --quiet
"$py" - "$tmp/cex.svg" <<'PY' || fail "cex.svg"
import sys
import xml.etree.ElementTree as ET
ns = {"s": "http://www.w3.org/2000/svg"}
root = ET.parse(sys.argv[1]).getroot()
v = root.find(".//s:g[@id='violation']", ns)
assert (v.get("data-x"), v.get("data-y"), v.get("data-kind")) == ("2", "1", "vertex_conflict"), v.attrib
assert len(root.findall(".//s:polyline[@class='cex-path']", ns)) == 2
assert [t.text for t in root.findall(".//s:text[@class='cex-step']", ns)] == ["0,1", "0,1"]
PY

# heatmaps: visits from the trace, winning from the joint graph
run 0 render "$exp1" --trace "$tmp/t.json" --heatmap visits -o "$tmp/visits.svg" --quiet
"$py" - "$tmp/visits.svg" "$tmp/t.json" <<'PY' || fail "visits heatmap"
import json, sys
import xml.etree.ElementTree as ET
ns = {"s": "http://www.w3.org/2000/svg"}
root = ET.parse(sys.argv[1]).getroot()
trace = json.load(open(sys.argv[2]))
counts = {}
for p in [p for s in trace["steps"] for p in s["positions"]] + trace["final_positions"]:
    counts[tuple(p)] = counts.get(tuple(p), 0) + 1
drawn = {(int(r.get("x")), int(r.get("y"))): int(r.get("data-count")) for r in root.find(".//s:g[@id='heatmap']", ns)}
assert drawn == counts, (drawn, counts)
PY
run 0 run "$src"/examples/exp2-symmetric.json --method mis --episodes 1 --trace "$tmp/mis.json" --quiet
run 0 render "$src"/examples/exp2-symmetric.json --trace "$tmp/mis.json" --heatmap interventions -o "$tmp/iv.svg" --quiet
"$py" - "$tmp/iv.svg" "$tmp/mis.json" <<'PY' || fail "interventions heatmap"
import json, sys
import xml.etree.ElementTree as ET
ns = {"s": "http://www.w3.org/2000/svg"}
root = ET.parse(sys.argv[1]).getroot()
trace = json.load(open(sys.argv[2]))
counts = {}
for e in [e for s in trace["steps"] for e in s["events"] if e["kind"] == "shield_intervention"]:
    counts[tuple(e["cell"])] = counts.get(tuple(e["cell"]), 0) + 1
assert counts, "MIS on exp2 has no interventions"
h = root.find(".//s:g[@id='heatmap']", ns)
assert h.get("data-kind") == "interventions", h.attrib
drawn = {(int(r.get("x")), int(r.get("y"))): int(r.get("data-count")) for r in h}
assert drawn == counts, (drawn, counts)
PY
run 2 render "$exp1" --heatmap interventions -o "$tmp/v.svg" && grep -q 'give --trace' "$tmp/err" ||
  fail "interventions without trace"
run 0 render "$blind" --heatmap winning -o "$tmp/winning.svg" --quiet && grep -q 'data-kind="winning"' "$tmp/winning.svg" ||
  fail "winning heatmap"
run 3 render "$src"/examples/exp2-symmetric.json --heatmap winning --max-states 100 -o "$tmp/w.svg" &&
  grep -q 'pshield.verify.E001' "$tmp/err" || fail "winning heatmap budget: $(cat "$tmp/err")"

# PNG: the magic and the pixel size (and text, the step numbers, through librsvg)
run 0 render "$blind" --cert "$tmp/bad.cert" -o "$tmp/cex.png" --quiet
run 0 render "$exp1" --trace "$tmp/t.json" --cell-px 20 --bare -o "$tmp/exp1.png" --quiet
"$py" - "$tmp/exp1.png" <<'PY' || fail "exp1.png"
import struct, sys
b = open(sys.argv[1], "rb").read()
assert b[:8] == b"\x89PNG\r\n\x1a\n" and b[12:16] == b"IHDR", b[:16]
assert struct.unpack(">II", b[16:24]) == (180, 180), struct.unpack(">II", b[16:24])
PY
# with the axes and legend (the default), the size render reports
run 0 render "$exp1" --trace "$tmp/t.json" --cell-px 20 -o "$tmp/exp1d.png" --json
"$py" - "$tmp/exp1d.png" "$tmp/out" <<'PY' || fail "exp1d.png"
import json, struct, sys
b = open(sys.argv[1], "rb").read()
r = json.load(open(sys.argv[2]))
got = struct.unpack(">II", b[16:24])
assert got == (r["width_px"], r["height_px"]) and got[0] > 180 and got[1] > 180, (got, r)
PY

# pictures people can read: axes, legend, headings, one step, selected agents
run 0 render "$exp1" --trace "$tmp/t.json" --step 6 -o "$tmp/step6.svg" --quiet
"$py" - "$tmp/step6.svg" "$tmp/t.json" <<'PY' || fail "step6.svg"
import json, math, sys
import xml.etree.ElementTree as ET
ns = {"s": "http://www.w3.org/2000/svg"}
root = ET.parse(sys.argv[1]).getroot()
trace = json.load(open(sys.argv[2]))
frames = [s["positions"] for s in trace["steps"]] + [trace["final_positions"]]
m = root.find(".//s:svg[@id='map']", ns)
assert m.get("data-step") == "6", m.attrib
for i, g in enumerate(root.findall(".//s:g[@class='agent']", ns)):
    assert [int(g.get("data-x")), int(g.get("data-y"))] == frames[6][i], (i, g.attrib)
    moves = [(b[0] - a[0], b[1] - a[1]) for a, b in zip((f[i] for f in frames[:6]), (f[i] for f in frames[1:7]))]
    dx, dy = next(d for d in reversed(moves) if d != (0, 0))
    assert abs(float(g.get("data-heading")) - math.degrees(math.atan2(dy, dx))) < 1e-3, (i, g.attrib, dx, dy)
    pts = root.find(f".//s:polyline[@id='path-{i}']", ns).get("points").split()
    cells = [f[i] for f in frames[:7]]
    assert len(pts) == len([c for k, c in enumerate(cells) if k == 0 or cells[k - 1] != c]), (i, pts)
xs = [int(t.text) for t in root.findall(".//s:g[@id='axes']/s:text[@class='axis-x']", ns)]
assert xs == list(range(9)), xs
legend = [t.text for t in root.findall(".//s:g[@id='legend']//s:text", ns)]
assert "red" in legend and "green" in legend and "start" in legend and "goal" in legend, legend
assert [t.text for t in root.findall(".//s:text[@class='agent-label']", ns)] == ["red", "green"]
PY
run 0 render "$exp1" --trace "$tmp/t.json" --agents green -o "$tmp/green.svg" --quiet
"$py" - "$tmp/green.svg" <<'PY' || fail "green.svg"
import sys
import xml.etree.ElementTree as ET
ns = {"s": "http://www.w3.org/2000/svg"}
root = ET.parse(sys.argv[1]).getroot()
assert [p.get("id") for p in root.findall(".//s:polyline[@class='path']", ns)] == ["path-1"]
assert root.find(".//s:g[@id='agent-0']", ns).get("opacity") == "0.35"
assert root.find(".//s:g[@id='agent-1']", ns).get("opacity") is None
assert [t.text for t in root.findall(".//s:text[@class='agent-label']", ns)] == ["green"]
PY
run 0 render "$exp1" --trace "$tmp/t.json" --bare -o "$tmp/bare.svg" --quiet
grep -q '<svg xmlns="http://www.w3.org/2000/svg" id="map"' "$tmp/bare.svg" && ! grep -q 'id="legend"' "$tmp/bare.svg" ||
  fail "--bare draws more than the map"
run 0 render "$exp1" --trace "$tmp/t.json" --heatmap visits -o "$tmp/heat.svg" --quiet
"$py" - "$tmp/heat.svg" <<'PY' || fail "heat legend"
import sys
import xml.etree.ElementTree as ET
ns = {"s": "http://www.w3.org/2000/svg"}
root = ET.parse(sys.argv[1]).getroot()
assert root.find(".//s:g[@id='heat-legend']", ns).get("data-max") == root.find(".//s:g[@id='heatmap']", ns).get("data-max")
PY
run 2 render "$exp1" --trace "$tmp/t.json" --step 999 -o "$tmp/b.svg" && grep -q 'pshield.render.E001' "$tmp/err" &&
  grep -qF "$tmp/b.svg" "$tmp/err" && grep -q 'beyond the last step' "$tmp/err" || fail "--step too far: $(cat "$tmp/err")"
run 2 render "$exp1" --step 1 -o "$tmp/b.svg" && grep -q 'step 0 only' "$tmp/err" || fail "--step without a trace"
run 2 render "$exp1" --agents nobody -o "$tmp/b.svg" && grep -q 'no agent "nobody"' "$tmp/err" ||
  fail "--agents unknown: $(cat "$tmp/err")"

# GIF: one looping frame per step (the trace's steps, the final positions
# included), each the size render reports; fewer with --max-frames
run 0 render "$exp1" --trace "$tmp/t.json" --cell-px 20 --fps 5 -o "$tmp/exp1.gif" --json
"$py" "$src"/tests/render/gif_frames.py "$tmp/exp1.gif" >"$tmp/gif.json" || fail "exp1.gif is not a GIF"
"$py" - "$tmp/gif.json" "$tmp/out" "$tmp/t.json" <<'PY' || fail "exp1.gif: $(cat "$tmp/gif.json" | head -c 300)"
import json, sys
g = json.load(open(sys.argv[1]))
r = json.load(open(sys.argv[2]))
trace = json.load(open(sys.argv[3]))
assert g["loops"], g
assert (g["width"], g["height"]) == (r["width_px"], r["height_px"]), (g["width"], r)
assert len(g["frames"]) == len(trace["steps"]) + 1, (len(g["frames"]), len(trace["steps"]))
assert all((f["width"], f["height"]) == (g["width"], g["height"]) for f in g["frames"])
assert all(f["delay"] == 20 for f in g["frames"][:-1]) and g["frames"][-1]["delay"] >= 150, g["frames"]
PY
run 0 render "$exp1" --trace "$tmp/t.json" --max-frames 3 -o "$tmp/three.gif" --quiet
[ "$("$py" "$src"/tests/render/gif_frames.py "$tmp/three.gif" | "$py" -c 'import json,sys; print(len(json.load(sys.stdin)["frames"]))')" = 3 ] ||
  fail "--max-frames 3"
run 0 render "$blind" --cert "$tmp/bad.cert" -o "$tmp/cex.gif" --quiet || fail "a counterexample as a GIF"
run 2 render "$exp1" -o "$tmp/b.gif" && grep -q 'a GIF animates a trace' "$tmp/err" || fail "GIF without a trace"
run 2 render "$exp1" --trace "$tmp/t.json" --step 2 -o "$tmp/b.gif" && grep -q 'pshield.render.E001' "$tmp/err" ||
  fail "GIF with --step"
printf 'GIF89a\x01\x00' >"$tmp/short.gif"
"$py" "$src"/tests/render/gif_frames.py "$tmp/short.gif" >/dev/null 2>&1 && fail "gif_frames.py reads a broken GIF"

# HTML: one self-contained file with the trace and the counterexample embedded
run 0 render "$blind" --cert "$tmp/bad.cert" -o "$tmp/cex.html" --quiet
run 0 render "$exp1" --trace "$tmp/t.json" -o "$tmp/exp1.html" --quiet
"$py" - "$tmp/exp1.html" "$tmp/t.json" <<'PY' || fail "exp1.html"
import json, re, sys
html = open(sys.argv[1]).read()
trace = json.load(open(sys.argv[2]))
m = re.search(r'<script type="application/json" id="replay-data">(.*?)</script>', html, re.S)
data = json.loads(m.group(1))
frames = data["sources"]["trace"]["frames"]
assert len(frames) == len(trace["steps"]) + 1
for f, s in zip(frames, trace["steps"]):
    assert f["xy"] == [c for p in s["positions"] for c in p]
    assert [data["actions"][int(c)] for c in f["a"]] == s["actions"]
assert not re.search(r'<(link|img|iframe)\b|\bsrc=', html), "the page loads something"
PY

# bad input: exit 2, an id, and the file named
run 2 render "$exp1" -o "$tmp/x.pdf" && grep -q 'pshield.render.E001' "$tmp/err" && grep -qF "x.pdf" "$tmp/err" ||
  fail "unknown extension: $(cat "$tmp/err")"
run 2 render "$exp1" -o "$tmp/noext" && grep -q 'pshield.render.E001' "$tmp/err" || fail "no extension"
run 2 render "$exp1" --heatmap visits -o "$tmp/v.svg" && grep -q 'give --trace' "$tmp/err" || fail "visits without trace"
printf '{"format": "pshield-trace/1", "steps": [' >"$tmp/broken.json"
run 2 render "$exp1" --trace "$tmp/broken.json" -o "$tmp/b.svg" && grep -q 'pshield.json.E001' "$tmp/err" &&
  grep -qF "$tmp/broken.json" "$tmp/err" || fail "malformed trace: $(cat "$tmp/err")"
run 2 render "$blind" --trace "$tmp/t.json" -o "$tmp/b.svg" && grep -q 'pshield.trace.E001' "$tmp/err" &&
  grep -qF "$tmp/t.json: /scenario" "$tmp/err" || fail "trace of another scenario: $(cat "$tmp/err")"
run 2 render "$exp1" --cert "$tmp/broken.json" -o "$tmp/b.svg" && grep -q 'pshield.json.E001' "$tmp/err" ||
  fail "malformed certificate: $(cat "$tmp/err")"
echo '{"format": "pshield-certificate/1"}' >"$tmp/junk.cert"
run 2 render "$exp1" --cert "$tmp/junk.cert" -o "$tmp/b.svg" && grep -q 'pshield.cert.E001' "$tmp/err" &&
  grep -qF "$tmp/junk.cert" "$tmp/err" || fail "certificate without fields: $(cat "$tmp/err")"
run 2 render "$exp1" --trace "$tmp/none.json" -o "$tmp/b.svg" && grep -q 'pshield.io.E001' "$tmp/err" ||
  fail "missing trace: $(cat "$tmp/err")"
row=$(printf '.%.0s' $(seq 40))
echo '{"format": "pshield-scenario/1", "name": "wide", "map": {"rows": ["'"$row"'"]},
  "agents": [{"name": "a", "start": [0, 0], "goal": [39, 0]}]}' >"$tmp/wide.json"
run 2 render "$tmp/wide.json" --cell-px 1000 -o "$tmp/huge.png" && grep -q 'pshield.render.E002' "$tmp/err" ||
  fail "huge PNG: $(cat "$tmp/err")"
[ ! -e "$tmp/x.pdf" ] && [ ! -e "$tmp/b.svg" ] && [ ! -e "$tmp/b.gif" ] || fail "a failed render left a file"

# the large map: walls as runs, a small file, fast (Berlin_1_256.map ships
# in data/movingai; PSHIELD_MAP_PATH finds it)
map_dir=${PSHIELD_MAP_PATH:-}
[ -f "${map_dir%%:*}/Berlin_1_256.map" ] || fail "Berlin_1_256.map is not on PSHIELD_MAP_PATH (${PSHIELD_MAP_PATH:-unset})"
start=$(date +%s%N)
run 0 render "$src"/examples/movingai/berlin-200.json -o "$tmp/berlin.svg" --quiet
run 0 render "$src"/examples/movingai/berlin-200.json -o "$tmp/berlin.png" --quiet
ms=$((($(date +%s%N) - start) / 1000000))
[ "$ms" -lt 4000 ] || fail "berlin-200 SVG and PNG took $ms ms"
size=$(stat -c %s "$tmp/berlin.svg")
[ "$size" -lt 400000 ] || fail "berlin-200.svg has $size bytes"
"$py" -c 'import sys, xml.etree.ElementTree as ET; ET.parse(sys.argv[1])' "$tmp/berlin.svg" || fail "berlin.svg is not XML"
# a large fleet draws less: no paths past 50 agents unless asked, names of the first 12 in the legend only
run 0 run "$src"/examples/movingai/berlin-200.json --episodes 1 --trace "$tmp/b200.json" --quiet
run 0 render "$src"/examples/movingai/berlin-200.json --trace "$tmp/b200.json" -o "$tmp/b200.svg" --quiet
run 0 render "$src"/examples/movingai/berlin-200.json --trace "$tmp/b200.json" --paths all -o "$tmp/b200all.svg" --quiet
[ "$(grep -c 'class="path"' "$tmp/b200.svg")" -eq 0 ] || fail "berlin-200 draws paths by default"
[ "$(grep -c 'class="path"' "$tmp/b200all.svg")" -eq 200 ] || fail "berlin-200 --paths all"
grep -q '+188 more agents' "$tmp/b200.svg" && ! grep -q 'class="agent-label"' "$tmp/b200.svg" ||
  fail "berlin-200 legend or labels"

echo "render cli tests: $failures failures"
[ "$failures" -eq 0 ]
