#!/usr/bin/env python3
"""The independent checker (tools/pshield-check.py) against `pshield certify`.

    checker_test.py PSHIELD REPO

1. Agreement: every scenario of the suite small enough for the checker,
   certified exhaustively from both initial sets, under both shield rules and
   both parked rules, is accepted (exit 0); violated ones are among them, so
   counterexamples of every kind certify produces are replayed. Compositional
   certificates of the same scenarios and of larger examples are accepted too.
2. Mutants: forged figures, verdicts, counterexamples and compositional
   pair results and witnesses are rejected (exit 1).
3. Bad input exits 2; an instance beyond --max-states exits 3.
"""

import copy
import glob
import json
import os
import subprocess
import sys
import tempfile

PSHIELD, REPO = sys.argv[1], sys.argv[2]
CHECKER = os.path.join(REPO, "tools", "pshield-check.py")
TMP = tempfile.mkdtemp(prefix="pshield-check-test-")
FAILURES = []

# The suite's scenarios that fit the checker (at most 10^6 joint states). The
# other examples (exp2: 4 agents on 45 cells, about 4 * 10^6 index states;
# exp3, warehouse and the MovingAI fleets: beyond any exhaustive check) are
# left out on purpose, not by a timeout.
SMALL = ([os.path.join(REPO, "examples", "exp1-narrow-corridor.json")]
         + sorted(glob.glob(os.path.join(REPO, "tests", "data", "good", "*.json")))
         + sorted(glob.glob(os.path.join(REPO, "tests", "tools", "data", "*.json"))))
OVERRIDES = [[], ["--rule", "precedence"], ["--parked", "mobile"], ["--rule", "precedence", "--parked", "mobile"]]


def run(cmd):
    p = subprocess.run(cmd, capture_output=True, text=True, timeout=600)
    return p.returncode, (p.stdout + p.stderr).strip()


def certify(scenario, out, *extra, method="exhaustive"):
    """certify's certificate (an inconclusive compositional one exits 3 but is written)."""
    if os.path.exists(out):
        os.remove(out)
    rc, text = run([PSHIELD, "certify", scenario, "-o", out, "--method", method,
                    "--performance-episodes", "0", "-q", *extra])
    if rc not in (0, 1, 3) or not os.path.exists(out):
        sys.exit(f"FATAL: pshield certify {scenario} {' '.join(extra)} exited {rc}: {text}")
    with open(out) as f:
        return json.load(f)


def check(cert, scenario, want, *extra, contains=None, label=""):
    rc, text = run([sys.executable, CHECKER, cert, scenario, *extra])
    ok = rc == want and (contains is None or contains in text)
    if not ok:
        FAILURES.append(f"{label or cert}: exit {rc}, wanted {want}"
                        f"{'' if contains is None else f' with {contains!r}'}: {text}")
    return text


def write(obj, name):
    path = os.path.join(TMP, name)
    with open(path, "w") as f:
        json.dump(obj, f)
    return path


# ---- 1. agreement with certify on every small scenario
kinds, verdicts, n = set(), {"certified": 0, "violated": 0}, 0
for scenario in SMALL:
    for initial in ("given", "all"):
        for extra in OVERRIDES:
            n += 1
            out = os.path.join(TMP, f"agree-{n}.json")
            cert = certify(scenario, out, "--initial", initial, *extra)
            verdicts[cert["verdict"]] += 1
            if "counterexample" in cert:
                kinds.add(cert["counterexample"]["violation"]["kind"])
            check(out, scenario, 0, *extra, label=f"agree {os.path.basename(scenario)} {initial} {extra}")
print(f"agreement: {n} certificates ({verdicts}), counterexample kinds {sorted(kinds)}")
if verdicts["violated"] < 10 or verdicts["certified"] < 10 or not {"blocked_cell", "hazard", "vertex_conflict"} <= kinds:
    FAILURES.append(f"the agreement set is too narrow: {verdicts}, kinds {sorted(kinds)}")

# ... and on every compositional certificate of those and the larger examples
# (berlin-200 is left out for time: about a minute in Python)
COMPOSITIONAL = SMALL + [os.path.join(REPO, "examples", f) for f in (
    "exp2-symmetric.json", "exp3-crowded-passage.json", "exp3-crowded-passage-vanish.json",
    "movingai/room-32-32-4-8.json", "movingai/random-32-32-10-20.json")]
results = {"certified": 0, "inconclusive": 0}
for scenario in COMPOSITIONAL:
    for extra in OVERRIDES:
        n += 1
        out = os.path.join(TMP, f"agree-{n}.json")
        results[certify(scenario, out, *extra, method="compositional")["verdict"]] += 1
        check(out, scenario, 0, *extra, label=f"compositional {os.path.basename(scenario)} {extra}")
print(f"compositional agreement: {results}")
if min(results.values()) < 10:
    FAILURES.append(f"the compositional agreement set is too narrow: {results}")

# ---- 2. mutants: every forged claim is rejected with exit 1
def mutants(scenario, base, edits, extra=()):
    for label, edit in edits:
        cert = copy.deepcopy(base)
        edit(cert)
        text = check(write(cert, "mutant.json"), scenario, 1, *extra, contains="wrong claim", label=f"mutant {label}")
        print(f"mutant {label}: {text}")


def setitem(path, value):
    def edit(cert):
        obj = cert
        for key in path[:-1]:
            obj = obj[key]
        obj[path[-1]] = value(obj[path[-1]]) if callable(value) else value
    return edit


exp1 = os.path.join(REPO, "examples", "exp1-narrow-corridor.json")
good = certify(exp1, os.path.join(TMP, "exp1.json"))
mutants(exp1, good, [
    ("states + 1", setitem(["stats", "states"], lambda v: v + 1)),
    ("states - 1", setitem(["stats", "states"], lambda v: v - 1)),
    ("transitions + 1", setitem(["stats", "transitions"], lambda v: v + 1)),
    ("level size changed", setitem(["stats", "level_sizes", 3], lambda v: v + 1)),
    ("level sizes truncated", setitem(["stats", "level_sizes"], lambda v: v[:-1])),
    ("depth + 1", setitem(["stats", "depth"], lambda v: v + 1)),
    ("index space + 1", setitem(["stats", "index_space"], lambda v: v + 1)),
    ("certified flipped to violated", setitem(["verdict"], "violated")),
])

corners = os.path.join(REPO, "tests", "tools", "data", "corners_file_eight.json")
bad = certify(corners, os.path.join(TMP, "corners.json"))
assert bad["verdict"] == "violated" and len(bad["counterexample"]["steps"]) >= 3, bad["verdict"]
cx = ["counterexample"]
steps = cx + ["steps"]
mutants(corners, bad, [
    ("violated flipped to certified", lambda c: (c.__setitem__("verdict", "certified"), c.pop("counterexample"))),
    ("violated, counterexample removed", lambda c: c.pop("counterexample")),
    ("states - 1 (violated)", setitem(["stats", "states"], lambda v: v - 1)),
    ("step 1 positions edited", setitem(steps + [1, "positions", 0], lambda v: [v[0] + 1, v[1]])),
    ("step 0 not in W_0", setitem(steps + [0, "positions", 1], lambda v: [v[0] - 1, v[1]])),
    ("proposal edited", setitem(steps + [0, "proposals", 0], "right")),
    ("action edited", setitem(steps + [1, "actions", 1], "stay")),
    ("truncated: last step dropped", setitem(steps, lambda v: v[:-1])),
    ("truncated: first step dropped", setitem(steps, lambda v: v[1:])),
    ("clause changed to swap", setitem(cx + ["violation", "kind"], "swap")),
    ("clause changed to blocked_cell", setitem(cx + ["violation", "kind"], "blocked_cell")),
    ("violation step changed", setitem(cx + ["violation", "step"], lambda v: v + 1)),
    ("violation cell changed", setitem(cx + ["violation", "cell"], lambda v: [v[0], v[1] + 1])),
    ("violation agents changed", setitem(cx + ["violation", "agents"], lambda v: v[:1])),
])

hazard_scn = os.path.join(REPO, "tests", "tools", "data", "unshielded_takes_hazard.json")
hazard = certify(hazard_scn, os.path.join(TMP, "hazard.json"))
mutants(hazard_scn, hazard, [
    ("hazard renamed blocked_cell", setitem(cx + ["violation", "kind"], "blocked_cell")),
    ("coin presence edited", setitem(steps + [1, "coins_present", 0], 0)),
])

vanish_scn = os.path.join(REPO, "tests", "tools", "data", "coins_vanish_eight.json")
vanish = certify(vanish_scn, os.path.join(TMP, "vanish.json"), "--initial", "all", "--rule", "precedence")
assert vanish["verdict"] == "violated" and "on_grid" in vanish["counterexample"]["steps"][0]
mutants(vanish_scn, vanish, [
    ("on_grid bit edited", setitem(steps + [1, "on_grid", 0], lambda v: 1 - v)),
    ("on_grid bit edited in W_0", setitem(steps + [0, "on_grid", 2], lambda v: 1 - v)),
], extra=("--rule", "precedence"))

exp3 = os.path.join(REPO, "examples", "exp3-crowded-passage.json")
comp = certify(exp3, os.path.join(TMP, "exp3.json"), method="compositional")
pair = ["compositional", "pairs", 0]
mutants(exp3, comp, [
    ("configurations + 1", setitem(["stats", "configurations"], lambda v: v + 1)),
    ("pair configurations + 1", setitem(pair + ["configurations"], lambda v: v + 1)),
    ("parked configurations - 1", setitem(pair + ["parked_configurations"], lambda v: v - 1)),
    ("pair result flipped", setitem(pair + ["result"], "fails")),
    ("single configurations + 1", setitem(["compositional", "singles", 0, "configurations"], lambda v: v + 1)),
    ("kind range changed", setitem(["compositional", "kinds", 0, "sensing_range"], lambda v: v + 1)),
    ("certified flipped to inconclusive", setitem(["verdict"], "inconclusive")),
])
mixed = os.path.join(REPO, "tests", "data", "good", "mixed_motion_pair_collides.json")
fails = certify(mixed, os.path.join(TMP, "mixed.json"), method="compositional")
assert fails["verdict"] == "inconclusive", fails["verdict"]
witness = pair + ["witness"]
mutants(mixed, fails, [
    ("inconclusive flipped to certified", lambda c: (c.__setitem__("verdict", "certified"),
                                                     c["compositional"].__setitem__("verdict", "certified"))),
    ("failing pair said to hold", setitem(pair + ["result"], "holds")),
    ("witness cells moved", setitem(witness + ["cells", 1], lambda v: [v[0], v[1] + 1])),
    ("witness action changed", setitem(witness + ["actions", 0], "stay")),
    ("witness kind changed", setitem(witness + ["kind"], "swap")),
])

# Three agents entering one cell (semantics.md, "One step", 3): the first pair
# is sent back and the third moves in. A hand-made counterexample ending so is
# accepted, one ending with all three sent back is not, and the C++ replay
# (check-cert, which also wants its own choice of counterexample) agrees.
three = os.path.join(REPO, "tests", "tools", "data", "three_blind_agents_one_cell.json")
base = certify(three, os.path.join(TMP, "three.json"))
for final, want in (([[0, 1], [1, 0], [1, 1]], 0), ([[0, 1], [1, 0], [2, 1]], 1)):
    cert = copy.deepcopy(base)
    cert["counterexample"]["steps"][0]["proposals"] = ["right", "down", "left"]
    cert["counterexample"]["steps"][0]["actions"] = ["right", "down", "left"]
    cert["counterexample"]["steps"][1]["positions"] = final
    path = write(cert, f"three-{want}.json")
    check(path, three, want, label=f"three agents, one cell, ending {final}")
    rc, text = run([PSHIELD, "check-cert", path, three])
    if ("does not lead to the positions" in text) != (want == 1):
        FAILURES.append(f"check-cert replays the three-agent step otherwise: {text}")

# ---- 3. bad input exits 2, beyond the limit exits 3
other = os.path.join(REPO, "tests", "data", "good", "two_agents_see_each_other.json")
good_path = os.path.join(TMP, "exp1.json")
check(os.path.join(TMP, "missing.json"), exp1, 2, contains="cannot read", label="missing certificate")
check(write({}, "empty.json"), exp1, 2, label="empty object")
with open(os.path.join(TMP, "broken.json"), "w") as f:
    f.write('{"format": "pshield-certificate/1",')
check(os.path.join(TMP, "broken.json"), exp1, 2, contains="malformed JSON", label="malformed certificate")
check(good_path, other, 2, contains="pshield.check.E003: ", label="certificate for another scenario")
check(write({**good, "scenario": {**good["scenario"], "sha256": "0" * 64}}, "sha.json"), exp1, 2,
      contains="scenario.sha256", label="digest edited")
check(good_path, exp1, 2, "--rule", "precedence", contains="other options", label="--rule on a paper certificate")
for path in sorted(glob.glob(os.path.join(REPO, "tests", "data", "bad", "*.json"))):
    text = check(good_path, path, 2, label=f"bad scenario {os.path.basename(path)}")
    if "another scenario" in text:
        FAILURES.append(f"bad scenario {os.path.basename(path)} was loaded: {text}")
check(good_path, os.path.join(REPO, "examples", "warehouse.json"), 2, contains="pshield.check.E002", label="floor plan")
check(good_path, exp1, 2, "--max-states", "many", label="bad --max-states")
check(good_path, exp1, 3, "--max-states", "100", contains="--max-states", label="beyond --max-states")
check(os.path.join(TMP, "exp3.json"), exp3, 2, "--parked", "mobile", contains="pshield.check.E003",
      label="compositional, other options")

for failure in FAILURES:
    print("FAIL:", failure)
print(f"{len(FAILURES)} failures")
sys.exit(1 if FAILURES else 0)
