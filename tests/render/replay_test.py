#!/usr/bin/env python3
"""The replay page in a real browser: headless Chromium opens the page that
`pshield render -o page.html` writes at #t=T, and the DOM it dumps must put
every agent where the trace says at step T (data-x/data-y and the transform
that draws it), list each agent's proposal and action, highlight shield
interventions and protocol activations, and play a counterexample the same
way. A deliberately broken variant of the page (its frames off by one) must
fail the same check, so the check is known to see a misplaced agent. Saves a
screenshot of the page.

Usage: replay_test.py PSHIELD SOURCE_DIR SCREENSHOT.png
Exit 0 pass, 1 fail, 77 skipped (no chromium).
"""
import concurrent.futures
import html.parser
import json
import os
import re
import shutil
import subprocess
import sys
import tempfile

SKIP = 77


def find_chromium():
    for name in ("chromium", "chromium-browser", "google-chrome"):
        path = shutil.which(name)
        if path:
            return path
    return None


class Dom(html.parser.HTMLParser):
    """Attributes of every element with an id, the text of a few, and the
    cells of the agents table, from a dumped DOM."""

    def __init__(self):
        super().__init__()
        self.by_id = {}
        self.text = {}
        self.rows = {}
        self.events = []
        self._text_of = []
        self._row = None
        self._cell = None

    def handle_starttag(self, tag, attrs):
        a = dict(attrs)
        if "id" in a:
            self.by_id[a["id"]] = a
        if a.get("id") in ("step", "last-step", "verdict"):
            self._text_of.append([a["id"], ""])
        if tag == "tr" and a.get("id", "").startswith("row-"):
            self._row = a["id"]
            self.rows[self._row] = {"class": a.get("class", ""), "cells": []}
        if tag == "td" and self._row:
            self._cell = ""
        if tag == "li" and "event" in a.get("class", ""):
            self.events.append({"kind": a.get("data-kind"), "agent": a.get("data-agent")})

    def handle_endtag(self, tag):
        if tag == "span" and self._text_of:
            key, value = self._text_of.pop()
            self.text[key] = value
        if tag == "td" and self._row is not None and self._cell is not None:
            self.rows[self._row]["cells"].append(self._cell.strip())
            self._cell = None
        if tag == "tr":
            self._row = None

    def handle_data(self, data):
        for entry in self._text_of:
            entry[1] += data
        if self._cell is not None:
            self._cell += data


def problems_at(dom_text, frame, t, agent_names, highlights):
    """What the dumped DOM gets wrong about frame t (an empty list: nothing).
    frame: positions, and proposals/actions when the frame has them;
    highlights: {class: agents whose row and triangle must carry it}."""
    dom = Dom()
    dom.feed(dom_text)
    out = []
    if dom.text.get("step", "").strip() != str(t):
        out.append(f"#step shows {dom.text.get('step')!r}, not {t}")
    if dom.by_id.get("slider", {}).get("value") != str(t):
        out.append(f"#slider value is {dom.by_id.get('slider', {}).get('value')!r}, not {t}")
    for i, (x, y) in enumerate(frame["positions"]):
        g = dom.by_id.get(f"agent-{i}")
        if g is None:
            out.append(f"no #agent-{i}")
            continue
        if (g.get("data-x"), g.get("data-y")) != (str(x), str(y)):
            out.append(f"#agent-{i} ({agent_names[i]}) has data-x/y {g.get('data-x')},{g.get('data-y')}, "
                       f"the trace says [{x}, {y}] at step {t}")
        if re.sub(r"\s+", " ", g.get("transform", "")) != f"translate({x} {y})":
            out.append(f"#agent-{i} is drawn at {g.get('transform')!r}, not translate({x} {y})")
        row = dom.rows.get(f"row-{i}")
        if row is None or len(row["cells"]) != 4:
            out.append(f"#row-{i} is missing or malformed: {row}")
            continue
        if row["cells"][1] != f"[{x}, {y}]":
            out.append(f"#row-{i} shows cell {row['cells'][1]!r}, not [{x}, {y}]")
        if "proposals" in frame:
            want = [frame["proposals"][i], frame["actions"][i]]
            if row["cells"][2:] != want:
                out.append(f"#row-{i} shows proposal/action {row['cells'][2:]}, the trace says {want}")
        for cls, who in highlights.items():
            if i in who and (cls not in row["class"].split() or cls not in g.get("class", "").split()):
                out.append(f"agent {i} is not highlighted {cls} at step {t}")
    return out, dom


def main():
    if len(sys.argv) != 4:
        print(__doc__)
        return 1
    pshield, src, screenshot = sys.argv[1:]
    browser = find_chromium()
    if browser is None:
        print("SKIP: chromium is not installed (apt-get install chromium); the replay page was not opened")
        return SKIP
    tmp = tempfile.mkdtemp(prefix="pshield-replay-")
    try:
        return run(pshield, src, screenshot, browser, tmp)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


def run(pshield, src, screenshot, browser, tmp):
    failures = []
    exp1 = os.path.join(src, "examples", "exp1-narrow-corridor.json")
    blind = os.path.join(src, "tests", "data", "good", "blind_agents_two_apart_collide.json")

    def sh(*args, ok=(0,)):
        r = subprocess.run([pshield, *args, "--quiet"], capture_output=True, text=True)
        if r.returncode not in ok:
            raise SystemExit(f"FAIL: pshield {' '.join(args)} exited {r.returncode}: {r.stderr}")

    trace_file = os.path.join(tmp, "t.json")
    # The paper's protocol and r_shield: its nominal branch proposes moves the shield then
    # holds, so its trace has steps with both highlights (the default
    # protocol proposes only moves the shield allows, so it has none).
    sh("run", exp1, "--method", "ours", "--protocol", "paper", "--r-shield", "collision",
       "--episodes", "1", "--seed", "1", "--trace", trace_file)
    trace = json.load(open(trace_file))
    steps = trace["steps"]
    # A step where the shield intervenes, the conflict protocol is active and
    # somebody moves next: the broken page (one frame late) then differs in a
    # position.
    moves = [t for t in range(len(steps) - 1) if steps[t]["positions"] != steps[t + 1]["positions"]]
    kinds_at = lambda t: {e["kind"] for e in steps[t]["events"]}  # noqa: E731
    both = [t for t in moves if {"shield_intervention", "protocol_activation"} <= kinds_at(t)]
    if not both:
        raise SystemExit("FAIL: the Ours trace of exp1 (seed 1) has no step with a shield intervention and a "
                         "protocol activation")
    t = both[0]
    page = os.path.join(tmp, "page.html")
    sh("render", exp1, "--trace", trace_file, "-o", page)

    cert = os.path.join(tmp, "bad.cert")
    sh("certify", blind, "-o", cert, ok=(1,))
    blind_trace = os.path.join(tmp, "blind.json")
    sh("run", blind, "--method", "greedy", "--episodes", "1", "--trace", blind_trace)
    cex_page = os.path.join(tmp, "cex.html")
    sh("render", blind, "--trace", blind_trace, "--cert", cert, "-o", cex_page)
    cex = json.load(open(cert))["counterexample"]

    # The broken variant: the same page with its frames one step late.
    html = open(page).read()
    m = re.search(r'(<script type="application/json" id="replay-data">)(.*?)(</script>)', html, re.S)
    data = json.loads(m.group(2))
    frames = data["sources"]["trace"]["frames"]
    data["sources"]["trace"]["frames"] = frames[1:] + frames[-1:]
    broken = os.path.join(tmp, "broken.html")
    with open(broken, "w") as f:
        f.write(html[:m.start(2)] + json.dumps(data) + html[m.end(2):])

    def chromium(n, *args):
        profile = os.path.join(tmp, f"profile-{n}")
        cmd = [browser, "--headless", "--no-sandbox", "--disable-gpu", f"--user-data-dir={profile}",
               "--disable-extensions", "--no-first-run", "--disable-background-networking", "--disable-sync",
               "--disable-dev-shm-usage",
               "--disable-component-update", "--mute-audio", "--enable-logging=stderr", "--v=0", *args]
        return subprocess.run(cmd, capture_output=True, text=True, timeout=90)

    url = lambda path, frag: "file://" + path + "#" + frag  # noqa: E731
    with concurrent.futures.ThreadPoolExecutor(max_workers=2) as pool:
        # The good page gives the DOM and the screenshot in one run.
        good_job = pool.submit(chromium, 0, "--hide-scrollbars", "--window-size=900,560",
                               f"--screenshot={screenshot}", "--dump-dom", url(page, f"t={t}"))
        broken_job = pool.submit(chromium, 1, "--dump-dom", url(broken, f"t={t}"))
        cex_job = pool.submit(chromium, 2, "--dump-dom", url(cex_page, "source=counterexample&t=1"))
        good, bad, cex_run = good_job.result(), broken_job.result(), cex_job.result()

    highlights = {kind: {trace["agents"].index(e["agent"]) for e in steps[t]["events"] if e["kind"] == event}
                  for kind, event in (("intervened", "shield_intervention"), ("protocol", "protocol_activation"))}
    frame = steps[t]
    got, dom = problems_at(good.stdout, frame, t, trace["agents"], highlights)
    for p in got:
        failures.append(f"page at #t={t}: {p}")
    kinds = [e["kind"] for e in dom.events]
    if "protocol_activation" not in kinds or "shield_intervention" not in kinds:
        failures.append(f"#events at step {t} lists {kinds}, without the intervention and the protocol activation")
    for line in good.stderr.splitlines():
        if "CONSOLE" in line and ("Uncaught" in line or "Error" in line):
            failures.append(f"the page logs an error: {line}")
    if not good.stdout.strip():
        failures.append(f"chromium dumped nothing (exit {good.returncode}): {good.stderr[-600:]}")

    caught, _ = problems_at(bad.stdout, frame, t, trace["agents"], {})
    if not any("data-x/y" in p for p in caught):
        failures.append("the broken page (frames one step late) passed the position check: it cannot see a "
                        f"misplaced agent ({caught})")
    else:
        print("broken page rejected as it must be:\n  " + "\n  ".join(caught))

    got, dom = problems_at(cex_run.stdout, cex["steps"][1], 1, ["a", "b"], {})
    for p in got:
        failures.append(f"counterexample at #t=1: {p}")
    if dom.by_id.get("violation", {}).get("class", "").split().count("now") != 1:
        failures.append(f"the violation cell is not marked at the violating step: {dom.by_id.get('violation')}")
    if dom.text.get("last-step", "").strip() != str(len(cex["steps"]) - 1):
        failures.append(f"the counterexample has {dom.text.get('last-step')!r} as its last step")
    if "hidden" in dom.by_id.get("counterexample", {}).get("class", ""):
        failures.append("the counterexample overlay is hidden while it plays")

    try:
        head = open(screenshot, "rb").read(24)
        if head[:8] != b"\x89PNG\r\n\x1a\n":
            failures.append(f"the screenshot {screenshot} is not a PNG")
        else:
            print(f"screenshot: {screenshot} ({os.path.getsize(screenshot)} bytes)")
    except OSError as e:
        failures.append(f"no screenshot ({e}); chromium: {good.stderr[-400:]}")

    for f in failures:
        print("FAIL:", f)
    print(f"replay page: {1 if not failures else 0} passed, {1 if failures else 0} failed (step {t}, "
          f"{len(trace['agents'])} agents, {len(steps)} steps)")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
