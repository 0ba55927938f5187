#!/usr/bin/env python3
"""The replay page in a real browser: headless Chromium opens the page that
`pshield render -o page.html` writes at #t=T, and the DOM it dumps must put
every agent where the trace says at step T (data-x/data-y and the transform
that draws it), list each agent's proposal and action, highlight shield
interventions and protocol activations, and play a counterexample the same
way. A deliberately broken variant of the page (its frames off by one) must
fail the same check, so the check is known to see a misplaced agent. Saves a
screenshot of the page.

The interactive parts are driven by a probe page that holds the replay page
in an iframe and clicks, presses keys and resizes it, recording what the page
shows (PROBE_JS): selecting an agent (on the map, on its cell, in the table,
in the never-arrived list; again or Escape to clear) must highlight that
agent alone and follow it across steps; the event buttons and n / p must
land on the steps with events that the trace JSON has; the never-arrived
list must match the trace's final positions against the goals (a stuck run
of exp2 and a finished one of exp1); the map must fit the viewport (Berlin,
256x256, and a 7x2 map) on load and after a resize. Each of those checks
must also fail on a mutant of the page's script (MUTANTS), so none of them
passes whatever the page does.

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
import time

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


# Runs in the probe page: the replay page is the iframe #f. It writes what it
# saw as JSON into <pre id="probe">. PLAN (set by the test) names the agents
# and steps to use.
PROBE_JS = r"""
(function () {
  const w = window, d = document, R = w.pshieldReplay;
  const n = d.querySelectorAll('#agents-table tbody tr').length;
  const cls = (id) => { const el = d.getElementById(id); return el ? el.getAttribute('class') || '' : null; };
  const click = (el, x, y) => el.dispatchEvent(new w.MouseEvent('click', { bubbles: true, cancelable: true,
    clientX: x || 0, clientY: y || 0, view: w }));
  const key = (k) => d.dispatchEvent(new w.KeyboardEvent('keydown', { key: k, bubbles: true, cancelable: true }));
  let resizes = 0;
  w.addEventListener('resize', () => { resizes += 1; });
  const frame = () => new Promise((r) => requestAnimationFrame(() => requestAnimationFrame(r)));
  const box = () => {
    const r = d.getElementById('map').getBoundingClientRect();
    return { left: r.left, top: r.top, right: r.right, bottom: r.bottom, width: r.width,
      height: r.height, vw: d.documentElement.clientWidth, vh: d.documentElement.clientHeight, resizes };
  };
  const snap = (what) => {
    const ring = d.getElementById('selection-ring');
    const s = {
      what, t: R.t, selected: d.body.getAttribute('data-selected'),
      agents: [], ring: ring ? { x: ring.getAttribute('data-x'), y: ring.getAttribute('data-y'),
        cls: ring.getAttribute('class') || '' } : null,
      text: d.getElementById('selection-text').textContent, hidden: d.getElementById('selection').hidden,
      nav: d.getElementById('event-nav').textContent, nav_step: d.getElementById('event-nav').getAttribute('data-step'),
      next_disabled: d.getElementById('next-event').disabled, prev_disabled: d.getElementById('prev-event').disabled,
    };
    for (let j = 0; j < n; ++j) {
      const b = d.querySelector('#row-' + j + ' .select-agent');
      s.agents.push({ agent: cls('agent-' + j), path: cls('path-' + j), goal: cls('goal-' + j),
        start: cls('start-' + j), row: cls('row-' + j),
        pressed: b ? b.getAttribute('aria-pressed') : null, button: b ? b.tagName + ':' + b.tabIndex : null });
    }
    return s;
  };
  // What the page shows after load and after each interaction of plan.parts.
  async function interact(plan) {
    const out = {};
    const part = (name) => plan.parts.includes(name);
    if (part('arrivals')) {
      // The never-arrived list, and a click on its first entry.
      out.arrivals = { title: d.getElementById('never-arrived-title').textContent, items: [] };
      for (const li of d.querySelectorAll('#never-arrived li')) {
        const a = {};
        for (const k of ['class', 'data-agent', 'data-x', 'data-y', 'data-goal-x', 'data-goal-y']) a[k] = li.getAttribute(k);
        a.text = li.textContent;
        out.arrivals.items.push(a);
      }
      const first = d.querySelector('#never-arrived li.never-arrived .select-agent');
      if (first) {
        click(first);
        out.arrivals.clicked = snap('never-arrived click');
        key('Escape');
      }
    }
    if (!part('interaction')) return out;
    // Selection: click agent K's triangle, step forward, click it again;
    // M's name in the table, Escape; M's cell on the map; K's goal.
    const K = plan.K, M = plan.M;
    out.sel = [];
    R.goto(0);
    click(d.querySelector('#agent-' + K + ' .agent-shape'));
    out.sel.push(snap('click agent K on the map'));
    for (let k = 0; k < plan.T2; ++k) click(d.getElementById('forward'));
    out.sel.push(snap('T2 forward clicks'));
    click(d.querySelector('#agent-' + K + ' .agent-shape'));
    out.sel.push(snap('click agent K again'));
    click(d.querySelector('#row-' + M + ' .select-agent'));
    out.sel.push(snap('click M in the table'));
    key('Escape');
    out.sel.push(snap('Escape'));
    const map = d.getElementById('map');
    const g = d.getElementById('agent-' + M);
    const pt = new w.DOMPoint(Number(g.getAttribute('data-x')) + 0.5, Number(g.getAttribute('data-y')) + 0.5)
      .matrixTransform(map.getScreenCTM());
    click(d.getElementById('floor'), pt.x, pt.y);
    out.sel.push(snap("click M's cell"));
    key('Escape');
    click(d.getElementById('goal-' + K));
    out.sel.push(snap("click K's goal"));
    key('Escape');
    // Events: #next-event from step 0 until it is disabled, then p twice;
    // n from step 0; then only the kind plan.kind.
    R.goto(0);
    out.next = [];
    for (let k = 0; k < 1000 && !d.getElementById('next-event').disabled; ++k) {
      click(d.getElementById('next-event'));
      out.next.push(snap('next-event'));
    }
    out.prev = [];
    for (let k = 0; k < 2; ++k) { key('p'); out.prev.push(snap('p')); }
    R.goto(0);
    key('n');
    out.key_n = snap('n');
    const sel = d.getElementById('event-kind');
    sel.value = plan.kind;
    sel.dispatchEvent(new w.Event('change', { bubbles: true }));
    R.goto(0);
    out.kind = [];
    for (let k = 0; k < 1000 && !d.getElementById('next-event').disabled; ++k) {
      click(d.getElementById('next-event'));
      out.kind.push(snap('next-event, one kind'));
    }
    return out;
  }
  // For real input (the DevTools Input domain): focus agent i's name
  // button; the client point of agent i's cell centre.
  const focusName = (i) => { const b = d.querySelector('#row-' + i + ' .select-agent'); b.focus(); return d.activeElement === b; };
  const cellPoint = (i) => {
    const g = d.getElementById('agent-' + i);
    const p = new w.DOMPoint(Number(g.getAttribute('data-x')) + 0.5, Number(g.getAttribute('data-y')) + 0.5)
      .matrixTransform(d.getElementById('map').getScreenCTM());
    return [p.x, p.y];
  };
  const reset = () => {
    if (d.activeElement) d.activeElement.blur();
    const kind = d.getElementById('event-kind');
    kind.value = '';
    kind.dispatchEvent(new w.Event('change', { bubbles: true }));
    R.select(null);
    R.goto(0);
    return R.t;
  };
  w.__probe = { box: async () => { await frame(); return box(); }, interact, snap, focusName, cellPoint, reset,
    settle: async () => { await frame(); return true; } };
})();
"""


class Cdp:
    """Chromium driven over --remote-debugging-pipe (the DevTools protocol,
    JSON messages ended by NUL on file descriptors 3 and 4): a page whose
    viewport size the test sets, so that the page sees real resize events."""

    def __init__(self, browser, profile):
        to_chrome_r, self._to_chrome = os.pipe()
        self._from_chrome, from_chrome_w = os.pipe()

        def fds():  # in the child: the pipe ends on 3 and 4 (they may be 3 or 4 already)
            r, w = os.dup(to_chrome_r), os.dup(from_chrome_w)
            os.dup2(r, 3)
            os.dup2(w, 4)

        self.proc = subprocess.Popen(
            [browser, "--headless", "--no-sandbox", "--disable-gpu", "--remote-debugging-pipe",
             f"--user-data-dir={profile}", "--disable-extensions", "--no-first-run", "--disable-background-networking",
             "--disable-sync", "--disable-dev-shm-usage", "--disable-component-update", "--mute-audio",
             "about:blank"],
            stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, close_fds=False,
            preexec_fn=fds)
        os.close(to_chrome_r)
        os.close(from_chrome_w)
        self._buf = b""
        self._id = 0
        self.events = []
        targets = self.call("Target.getTargets")["targetInfos"]
        page = next(t for t in targets if t["type"] == "page")
        self.session = self.call("Target.attachToTarget", targetId=page["targetId"], flatten=True)["sessionId"]

    def _read(self, deadline):
        import select
        while b"\0" not in self._buf:
            left = deadline - time.monotonic()
            if left <= 0 or not select.select([self._from_chrome], [], [], left)[0]:
                raise TimeoutError("chromium did not answer")
            chunk = os.read(self._from_chrome, 1 << 20)
            if not chunk:
                raise EOFError("chromium closed the pipe")
            self._buf += chunk
        msg, self._buf = self._buf.split(b"\0", 1)
        return json.loads(msg)

    def call(self, method, session=None, timeout=60, **params):
        self._id += 1
        msg = {"id": self._id, "method": method, "params": params}
        if session:
            msg["sessionId"] = session
        os.write(self._to_chrome, json.dumps(msg).encode() + b"\0")
        deadline = time.monotonic() + timeout
        while True:
            m = self._read(deadline)
            if m.get("id") == self._id:
                if "error" in m:
                    raise RuntimeError(f"{method}: {m['error']}")
                return m.get("result", {})
            self.events.append(m)

    def page(self, method, **params):
        return self.call(method, session=self.session, **params)

    def wait_event(self, name, timeout=60):
        deadline = time.monotonic() + timeout
        while True:
            for k, m in enumerate(self.events):
                if m.get("method") == name:
                    del self.events[k]
                    return m
            self.events.append(self._read(deadline))

    def evaluate(self, expression):
        r = self.page("Runtime.evaluate", expression=expression, awaitPromise=True, returnByValue=True)
        if "exceptionDetails" in r:
            raise RuntimeError(f"the page threw: {r['exceptionDetails']}")
        return r["result"].get("value")

    def viewport(self, width, height):
        self.page("Emulation.setDeviceMetricsOverride", width=width, height=height, deviceScaleFactor=1, mobile=False)

    def close(self):
        try:
            self.call("Browser.close", timeout=10)
        except Exception:
            pass
        try:
            self.proc.wait(timeout=10)
        except subprocess.TimeoutExpired:
            self.proc.kill()
            self.proc.wait()
        os.close(self._to_chrome)
        os.close(self._from_chrome)


KEYS = {"Enter": ("Enter", 13, "\r"), "Escape": ("Escape", 27, ""), "n": ("KeyN", 78, "n")}


def real_input(cdp, plan):
    """Real key presses and mouse clicks: Enter on agent M's focused name,
    Escape, n from step 0, a click on agent K's cell and another."""
    def key(k):
        code, vk, text = KEYS[k]
        for kind in ("keyDown", "keyUp"):
            cdp.page("Input.dispatchKeyEvent", type=kind, key=k, code=code, windowsVirtualKeyCode=vk,
                     nativeVirtualKeyCode=vk, **({"text": text} if text and kind == "keyDown" else {}))
        cdp.evaluate("__probe.settle()")

    def mouse(x, y):
        for kind in ("mousePressed", "mouseReleased"):
            cdp.page("Input.dispatchMouseEvent", type=kind, x=x, y=y, button="left", clickCount=1)
        cdp.evaluate("__probe.settle()")

    out = []
    cdp.evaluate("__probe.reset()")
    focused = cdp.evaluate(f"__probe.focusName({plan['M']})")
    key("Enter")
    out.append(dict(cdp.evaluate("__probe.snap('Enter on M')"), focused=focused))
    key("Escape")
    out.append(cdp.evaluate("__probe.snap('Escape key')"))
    cdp.evaluate("__probe.reset()")
    key("n")
    out.append(cdp.evaluate("__probe.snap('n key')"))
    cdp.evaluate("__probe.reset()")
    x, y = cdp.evaluate(f"__probe.cellPoint({plan['K']})")
    mouse(x, y)
    out.append(cdp.evaluate("__probe.snap('mouse on K')"))
    mouse(x, y)
    out.append(cdp.evaluate("__probe.snap('mouse on K again')"))
    return out


def probe(browser, profile, page, size, resize, plan):
    """Open the page at size, measure the map, resize, measure, size back,
    then interact; what the page showed, or {'error': ...}."""
    cdp = None
    try:
        cdp = Cdp(browser, profile)
        cdp.page("Page.enable")
        cdp.page("Runtime.enable")
        cdp.viewport(*size)
        cdp.page("Page.navigate", url="file://" + page)
        cdp.wait_event("Page.loadEventFired")
        cdp.evaluate(PROBE_JS)
        out = {"fit": [cdp.evaluate("__probe.box()")]}
        cdp.viewport(*resize)
        out["fit"].append(cdp.evaluate("__probe.box()"))
        out["resize_seen"] = out["fit"][1]["resizes"] > out["fit"][0]["resizes"]
        cdp.viewport(*size)
        cdp.evaluate("__probe.box()")
        out.update(cdp.evaluate(f"__probe.interact({json.dumps(plan)})"))
        if "interaction" in plan["parts"]:
            out["input"] = real_input(cdp, plan)
        thrown = [m["params"]["exceptionDetails"] for m in cdp.events if m.get("method") == "Runtime.exceptionThrown"]
        if thrown:
            out["error"] = f"the page threw: {thrown[0].get('exception', {}).get('description', thrown[0])}"
        return out
    except Exception as e:  # noqa: BLE001 (reported as a failure)
        return {"error": f"{type(e).__name__}: {e}"}
    finally:
        if cdp is not None:
            cdp.close()


# Mutants of the page's script: (name, the feature whose check must fail, the
# text replaced (must occur exactly once), its replacement).
MUTANTS = [
    ("selection highlights the next agent", "selection",
     "const on = j === selected;", "const on = j === (selected + 1) % data.agents.length;"),
    ("the selection does not follow the steps", "selection",
     "    follow(f);\n    updateEventButtons();", "    updateEventButtons();"),
    ("the keys swallow Enter on a button", "input",
     "else if (onButton && (ev.key === ' ' || ev.key === 'Enter')) return;",
     "else if (onButton && (ev.key === ' ' || ev.key === 'Enter')) { ev.preventDefault(); return; }"),
    ("the n key is not bound", "input", "ev.key === 'n' || ev.key === 'N'", "ev.key === 'N'"),
    ("the map ignores clicks", "input", "map.addEventListener('click', (ev) => {",
     "map.addEventListener('dblclick', (ev) => {"),
    ("next/previous event lands one step late", "events", "    goto(k);\n    eventNav", "    goto(k + 1);\n    eventNav"),
    ("the event kind filter is ignored", "events", "const want = kind === '' ? -1 :", "const want = -1 || "),
    ("never-arrived looks at the first frame", "arrivals", "const last = fr.length - 1;", "const last = 0;"),
    ("the map is not fitted on load", "fit", "  fit();\n  window.addEventListener", "  window.addEventListener"),
    ("the map is not fitted on resize", "fit", "window.addEventListener('resize', fit);", ""),
]


def mutate(html, old, new):
    start = html.index("<script>\n")
    script = html[start:]
    if script.count(old) != 1:
        raise SystemExit(f"FAIL: the mutant's text {old!r} occurs {script.count(old)} times in the page's script "
                         "(update MUTANTS in replay_test.py)")
    return html[:start] + script.replace(old, new)


def at_step(trace, t):
    steps = trace["steps"]
    return steps[t]["positions"] if t < len(steps) else trace["final_positions"]


def check_selection(out, trace, plan):
    """Selecting agent K highlights it alone, follows it, clears; M from the
    table and from its cell, K from its goal; the controls are buttons."""
    p = []
    n = len(trace["agents"])
    K, M, T2 = plan["K"], plan["M"], plan["T2"]
    sel = out.get("sel", [])
    if len(sel) != 7:
        return [f"the selection probe did not finish: {out.get('error')}"]

    def only(s, who, t):
        q = []
        if s["t"] != t:
            q.append(f"{s['what']}: at step {s['t']}, not {t}")
        if s["selected"] != (None if who is None else str(who)):
            q.append(f"{s['what']}: body data-selected is {s['selected']!r}, not {who}")
        for j, a in enumerate(s["agents"]):
            for part in ("agent", "path", "goal", "start", "row"):
                if a[part] is None:
                    if part != "start":
                        q.append(f"{s['what']}: no #{part}-{j}")
                    continue
                c = a[part].split()
                if ("selected" in c) != (j == who):
                    q.append(f"{s['what']}: #{part}-{j} class {a[part]!r} (selected: agent {who})")
                if part != "row" and ("dimmed" in c) != (who is not None and j != who):
                    q.append(f"{s['what']}: #{part}-{j} class {a[part]!r} (dimmed: all but agent {who})")
            if a["pressed"] != ("true" if j == who else "false"):
                q.append(f"{s['what']}: #row-{j}'s button aria-pressed={a['pressed']!r}")
            if not (a["button"] or "").startswith("BUTTON:0"):
                q.append(f"#row-{j}'s name is not a focusable button ({a['button']})")
        if who is not None:
            x, y = at_step(trace, t)[who]
            if s["ring"] is None or (s["ring"]["x"], s["ring"]["y"]) != (str(x), str(y)):
                q.append(f"{s['what']}: the selection ring is at {s['ring']}, agent {who} stands at [{x}, {y}]")
            want = f"{trace['agents'][who]} at step {t}: [{x}, {y}]"
            if s["hidden"] or want not in s["text"]:
                q.append(f"{s['what']}: #selection says {s['text']!r} (hidden: {s['hidden']}), not {want!r}")
        elif not s["hidden"] or (s["ring"] is not None and "hidden" not in s["ring"]["cls"].split()):
            q.append(f"{s['what']}: the selection box or ring still shows")
        return q

    p += only(sel[0], K, 0)
    p += only(sel[1], K, T2)
    p += only(sel[2], None, T2)
    p += only(sel[3], M, T2)
    p += only(sel[4], None, T2)
    p += only(sel[5], M, T2)
    p += only(sel[6], K, T2)
    if n < 2:
        p.append("the selection check needs two agents")
    return p


def check_input(out, trace, plan):
    """Real input: Enter on a focused name selects it, Escape clears, n
    jumps to the first event, a mouse click on an agent selects it and a
    second one clears."""
    p = []
    s = out.get("input", [])
    if len(s) != 5:
        return [f"the real-input probe did not finish: {out.get('error')}"]
    steps = trace["steps"]
    first = next((t for t in range(1, len(steps)) if steps[t]["events"]), None)
    if not s[0]["focused"]:
        p.append(f"agent {plan['M']}'s name button cannot take the keyboard focus")
    for snap_, want in zip(s, (plan["M"], None, None, plan["K"], None)):
        if snap_["selected"] != (None if want is None else str(want)):
            p.append(f"{snap_['what']}: data-selected is {snap_['selected']!r}, not {want}")
    if s[2]["t"] != first:
        p.append(f"the n key from step 0 shows step {s[2]['t']}, the first event is at {first}")
    return p


def check_events(out, trace, kind):
    """#next-event visits exactly the steps with events, in order; p goes
    back; n from step 0 lands on the first; one kind only with the filter;
    #event-nav names the step's events."""
    p = []
    steps = trace["steps"]
    want = [t for t in range(len(steps)) if steps[t]["events"] and t > 0]
    got = [s["t"] for s in out.get("next", [])]
    if got != want:
        p.append(f"#next-event from step 0 visits {got}, the trace has events at {want}")
    for s in out.get("next", []):
        t = s["t"]
        if t >= len(steps):
            continue
        if s["nav_step"] != str(t) or not s["nav"].startswith(f"Step {t}: "):
            p.append(f"#event-nav says {s['nav']!r} (data-step {s['nav_step']!r}) at step {t}")
        for e in steps[t]["events"]:
            if e["kind"].replace("_", " ") not in s["nav"]:
                p.append(f"#event-nav at step {t} does not name {e['kind']}: {s['nav']!r}")
    if out.get("next") and not out["next"][-1]["next_disabled"]:
        p.append("#next-event is still enabled after the last event")
    back = [s["t"] for s in out.get("prev", [])]
    if want and back != want[-3:-1][::-1]:
        p.append(f"p twice from step {want[-1]} goes to {back}, not {want[-3:-1][::-1]}")
    if want and out.get("key_n", {}).get("t") != want[0]:
        p.append(f"n from step 0 goes to {out.get('key_n', {}).get('t')}, not {want[0]}")
    want_kind = [t for t in range(len(steps)) if t > 0 and any(e["kind"] == kind for e in steps[t]["events"])]
    got_kind = [s["t"] for s in out.get("kind", [])]
    if got_kind != want_kind:
        p.append(f"#next-event with #event-kind {kind} visits {got_kind}, the trace has {kind} at {want_kind}")
    if not want or not want_kind:
        p.append(f"the trace has no events (or none of kind {kind}) to jump to")
    return p


def check_arrivals(out, trace, scenario_file, stuck):
    """The never-arrived list: the agents not on their goal at the end of the
    trace, where they stood and their goal; 'every agent arrived' when all
    did; the run summary's stuck list says the same; a click selects."""
    p = []
    goals = [a.get("goal") for a in json.load(open(scenario_file))["agents"]]
    final = trace["final_positions"]
    want = [(str(i), str(final[i][0]), str(final[i][1]), str(goals[i][0]), str(goals[i][1]))
            for i in range(len(final)) if final[i] != goals[i]]
    items = out.get("arrivals", {}).get("items", [])
    got = [(a["data-agent"], a["data-x"], a["data-y"], a["data-goal-x"], a["data-goal-y"])
           for a in items if a["class"] == "never-arrived"]
    if got != want:
        p.append(f"#never-arrived lists {got}, the trace ends with {want} (agent, x, y, goal x, goal y) not arrived")
    stuck_want = [] if stuck is None else [(a["name"], a["at"], a["goal"]) for a in stuck["agents"]]
    stuck_got = [(trace["agents"][int(a[0])], [int(a[1]), int(a[2])], [int(a[3]), int(a[4])]) for a in got]
    if stuck_got != stuck_want:
        p.append(f"#never-arrived says {stuck_got}, pshield run --json's stuck says {stuck_want}")
    for a in items:
        if a["class"] == "never-arrived":
            i = int(a["data-agent"])
            text = f"{trace['agents'][i]} at [{a['data-x']}, {a['data-y']}], goal [{a['data-goal-x']}, {a['data-goal-y']}]"
            if a["text"] != text:
                p.append(f"#never-arrived entry reads {a['text']!r}, not {text!r}")
    empty = [a for a in items if a["class"] == "all-arrived"]
    if not want and (len(items) != 1 or len(empty) != 1 or "Every agent arrived" not in empty[0]["text"]):
        p.append(f"every agent arrived, but #never-arrived shows {items}")
    if want:
        clicked = out.get("arrivals", {}).get("clicked")
        if clicked is None or clicked["selected"] != want[0][0]:
            p.append(f"a click on the first never-arrived agent selects {clicked and clicked['selected']!r}, "
                     f"not {want[0][0]}")
    return p


def check_fit(out, natural):
    """The map's box lies in the viewport, keeps the SVG's aspect ratio and
    fills at least half of the limiting side, on load and after a resize."""
    p = []
    fit = out.get("fit", [])
    if len(fit) != 2:
        return [f"the fit probe did not finish: {out.get('error')}"]
    if not out.get("resize_seen"):
        p.append("the page saw no resize event when its iframe was resized")
    for when, b in zip(("on load", "after a resize"), fit):
        if b["left"] < 0 or b["top"] < 0 or b["right"] > b["vw"] + 0.5 or b["bottom"] > b["vh"] + 0.5:
            p.append(f"{when}: the map's box {b['left']:.0f},{b['top']:.0f} to {b['right']:.0f},{b['bottom']:.0f} "
                     f"leaves the {b['vw']}x{b['vh']} viewport")
        ratio = (b["width"] - 2) / max(1e-9, b["height"] - 2)
        if abs(ratio / (natural[0] / natural[1]) - 1) > 0.02:
            p.append(f"{when}: the map is {b['width']:.0f}x{b['height']:.0f}, not in the SVG's aspect ratio "
                     f"{natural[0]}:{natural[1]}")
        if b["width"] < 0.5 * (b["vw"] - 360) and b["height"] < 0.5 * (b["vh"] - 140):
            p.append(f"{when}: the map is only {b['width']:.0f}x{b['height']:.0f} in a {b['vw']}x{b['vh']} viewport")
    return p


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

    # The interactive features: pages, their mutants and the probes.
    exp2 = os.path.join(src, "examples", "exp2-symmetric.json")
    stuck_trace = os.path.join(tmp, "stuck.json")
    stuck_run = subprocess.run([pshield, "run", exp2, "--method", "mis", "--episodes", "1", "--trace", stuck_trace,
                                "--json", "--quiet"], capture_output=True, text=True)
    if stuck_run.returncode != 0:
        raise SystemExit(f"FAIL: pshield run {exp2} --method mis exited {stuck_run.returncode}: {stuck_run.stderr}")
    stuck = json.loads(stuck_run.stdout)["stuck"]
    stuck_page = os.path.join(tmp, "stuck.html")
    sh("render", exp2, "--trace", stuck_trace, "-o", stuck_page)
    finished = json.loads(subprocess.run([pshield, "run", exp1, "--method", "ours", "--protocol", "paper",
                                          "--r-shield", "collision", "--episodes", "1", "--seed", "1", "--json",
                                          "--quiet"], capture_output=True, text=True).stdout)["stuck"]
    berlin = os.path.join(src, "examples", "movingai", "berlin-200.json")
    maps = ["--map-path", os.path.join(src, "data", "movingai")]
    berlin_trace = os.path.join(tmp, "berlin.json")
    sh("run", berlin, *maps, "--method", "greedy", "--episodes", "1", "--trace", berlin_trace)
    berlin_page = os.path.join(tmp, "berlin.html")
    sh("render", berlin, *maps, "--trace", berlin_trace, "-o", berlin_page)
    tiny = os.path.join(tmp, "tiny.json")
    with open(tiny, "w") as f:
        json.dump({"format": "pshield-scenario/1", "name": "tiny-7x2", "map": {"rows": [".......", "......."]},
                   "agents": [{"name": "a", "start": [0, 0], "goal": [6, 0]},
                              {"name": "b", "start": [6, 1], "goal": [0, 1]}]}, f)
    tiny_trace = os.path.join(tmp, "tiny-trace.json")
    tiny_run = subprocess.run([pshield, "run", tiny, "--method", "greedy", "--episodes", "1", "--trace", tiny_trace,
                               "--json", "--quiet"], capture_output=True, text=True)
    if tiny_run.returncode != 0:
        raise SystemExit(f"FAIL: pshield run {tiny} exited {tiny_run.returncode}: {tiny_run.stderr}")
    tiny_page = os.path.join(tmp, "tiny.html")
    sh("render", tiny, "--trace", tiny_trace, "-o", tiny_page)
    stuck_json, berlin_json = json.load(open(stuck_trace)), json.load(open(berlin_trace))
    tiny_json = json.load(open(tiny_trace))
    plan = {"K": 0, "M": 1, "T2": 5, "kind": "goal"}
    if at_step(trace, 0)[0] == at_step(trace, 5)[0]:
        raise SystemExit("FAIL: agent 0 of the exp1 trace does not move by step 5: the selection cannot be seen "
                         "to follow it")
    size, resize = (900, 560), (500, 360)

    def natural(path):
        m = re.search(r'<svg[^>]* id="map" width="(\d+)" height="(\d+)"', open(path).read())
        return int(m.group(1)), int(m.group(2))

    # (name, page, parts, checks: feature -> function(probe output) -> problems)
    pages = {
        "exp1": (page, ["arrivals", "interaction"], {
            "selection": lambda o: check_selection(o, trace, plan),
            "input": lambda o: check_input(o, trace, plan),
            "events": lambda o: check_events(o, trace, plan["kind"]),
            "arrivals": lambda o: check_arrivals(o, trace, exp1, finished),
            "fit": lambda o: check_fit(o, natural(page))}),
        "exp2": (stuck_page, ["arrivals"], {
            "arrivals": lambda o: check_arrivals(o, stuck_json, exp2, stuck),
            "fit": lambda o: check_fit(o, natural(stuck_page))}),
        "berlin": (berlin_page, [], {"fit": lambda o: check_fit(o, natural(berlin_page))}),
        "tiny": (tiny_page, ["arrivals"], {
            "arrivals": lambda o: check_arrivals(o, tiny_json, tiny, json.loads(tiny_run.stdout)["stuck"]),
            "fit": lambda o: check_fit(o, natural(tiny_page))}),
    }
    mutant_pages = {"selection": ["exp1"], "input": ["exp1"], "events": ["exp1"], "arrivals": ["exp1", "exp2"], "fit": ["berlin"]}
    probes = []  # (label, page name, mutant or None, page file, plan)
    for name, (path, parts, _) in pages.items():
        probes.append((name, name, None, path, dict(plan, parts=parts)))
    for k, (what, feature, old, new) in enumerate(MUTANTS):
        for name in mutant_pages[feature]:
            path, parts, _ = pages[name]
            mutant = os.path.join(tmp, f"mutant-{k}-{name}.html")
            with open(mutant, "w") as f:
                f.write(mutate(open(path).read(), old, new))
            probes.append((f"{name}, mutant '{what}'", name, (what, feature), mutant, dict(plan, parts=parts)))

    with concurrent.futures.ThreadPoolExecutor(max_workers=2) as pool:
        # The good page gives the DOM and the screenshot in one run.
        good_job = pool.submit(chromium, 0, "--hide-scrollbars", "--window-size=900,560",
                               f"--screenshot={screenshot}", "--dump-dom", url(page, f"t={t}"))
        broken_job = pool.submit(chromium, 1, "--dump-dom", url(broken, f"t={t}"))
        cex_job = pool.submit(chromium, 2, "--dump-dom", url(cex_page, "source=counterexample&t=1"))
        probe_jobs = [pool.submit(probe, browser, os.path.join(tmp, f"profile-probe-{k}"), p[3], size, resize, p[4])
                      for k, p in enumerate(probes)]
        good, bad, cex_run = good_job.result(), broken_job.result(), cex_job.result()
        probe_runs = [job.result() for job in probe_jobs]

    features_checked = 0
    for (label, name, mutant, _, _), out in zip(probes, probe_runs):
        checks = pages[name][2]
        if mutant is None:
            if out.get("error"):
                failures.append(f"{label}: the probe failed: {out['error']}")
            for feature, check in checks.items():
                features_checked += 1
                for p in check(out):
                    failures.append(f"{label}, {feature}: {p}")
        else:
            what, feature = mutant
            caught = checks[feature](out)
            if out.get("error"):
                failures.append(f"{label}: the probe failed, so the mutant proves nothing: {out['error']}")
            elif not caught:
                failures.append(f"{label}: the {feature} check passed a page whose script is broken ({what})")
            else:
                print(f"{label}: {feature} check fails as it must: {caught[0]}")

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
          f"{len(trace['agents'])} agents, {len(steps)} steps; {features_checked} feature checks on "
          f"{len(pages)} pages, {len(probes) - len(pages)} mutant pages)")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
