// pshield replay page: steps through the frames embedded in
// <script id="replay-data">. Inlined into every page that pshield render
// writes; docs/render.md describes the DOM contract the tests rely on.
(function () {
  'use strict';
  const data = JSON.parse(document.getElementById('replay-data').textContent);
  const byId = (id) => document.getElementById(id);
  const agents = data.agents.map((a, i) => byId('agent-' + i));
  const shapes = agents.map((g) => g.querySelector('.agent-shape'));
  const rows = data.agents.map((a, i) => byId('row-' + i));
  const coins = data.coins.map((c, k) => byId('coin-' + k));
  const headingCache = {};
  const angle = {
    right: 0, down_right: 45, down: 90, down_left: 135, left: 180, up_left: 225, up: 270, up_right: 315,
  };
  const slider = byId('slider');
  const stepText = byId('step');
  const lastText = byId('last-step');
  const eventsList = byId('events');
  const sourceSelect = byId('source');
  const paths = byId('paths');
  const cexParts = [byId('counterexample'), byId('counterexample-marks')].filter((el) => el);
  const violation = byId('violation');
  const heatmap = byId('heatmap');
  const map = byId('map');
  const pathEls = data.agents.map((a, i) => byId('path-' + i));
  const goalEls = data.agents.map((a, i) => byId('goal-' + i));
  const startEls = data.agents.map((a, i) => byId('start-' + i));
  const selectButtons = Array.from(document.querySelectorAll('.select-agent'));
  const selectionBox = byId('selection');
  const selectionText = byId('selection-text');
  const tablebox = byId('tablebox');
  const eventKind = byId('event-kind');
  const eventNav = byId('event-nav');
  const nextEventButton = byId('next-event');
  const prevEventButton = byId('prev-event');
  const arrivals = byId('arrivals');
  const arrivalsTitle = byId('never-arrived-title');
  const neverArrived = byId('never-arrived');
  let source = Object.keys(data.sources)[0];
  let t = 0;
  let timer = null;
  let selected = null;  // the selected agent's index, or null
  let ring = null;  // the mark that follows the selected agent on the map

  const frames = () => data.sources[source].frames;
  const actionName = (codes, i) => (codes ? data.actions[codes.charCodeAt(i) - 48] : '');
  // Per frame and agent, the direction of the agent's last move before it
  // (0 = right, as drawn), so that a frame looks the same however it was reached.
  function headings() {
    if (headingCache[source]) return headingCache[source];
    const fr = frames();
    const n = data.agents.length;
    const h = new Int16Array(fr.length * n);
    for (let k = 1; k < fr.length; ++k) {
      for (let i = 0; i < n; ++i) {
        const a = angle[actionName(fr[k - 1].a, i)];
        h[k * n + i] = a !== undefined ? a : h[(k - 1) * n + i];
      }
    }
    headingCache[source] = h;
    return h;
  }
  // A frame in the page's compact form (docs/render.md), spelled out.
  function decode(f) {
    const positions = data.agents.map((a, i) => [f.xy[2 * i], f.xy[2 * i + 1]]);
    const events = (f.e || []).map(([kind, agent, x, y]) => ({
      kind: data.event_kinds[kind],
      agent: agent >= 0 ? agent : undefined,
      cell: x >= 0 ? [x, y] : null,
    }));
    return { positions, p: f.p, a: f.a, events, onGrid: f.g, coins: f.c };
  }
  const cellText = (p) => '[' + p[0] + ', ' + p[1] + ']';
  const setText = (el, text) => { if (el.textContent !== text) el.textContent = text; };

  function showOverlays() {
    const showPaths = byId('show-paths');
    if (paths) paths.classList.toggle('hidden', source !== 'trace' || (showPaths && !showPaths.checked));
    for (const el of cexParts) el.classList.toggle('hidden', source !== 'counterexample');
    const showHeat = byId('show-heatmap');
    if (heatmap) heatmap.classList.toggle('hidden', showHeat ? !showHeat.checked : false);
  }

  function goto(k) {
    const fr = frames();
    k = Math.max(0, Math.min(fr.length - 1, Math.floor(Number(k) || 0)));
    t = k;
    const f = decode(fr[k]);
    const heading = headings();
    const flagged = new Map();  // agent -> set of highlight classes
    const flag = (i, cls) => {
      if (i === undefined) return;
      if (!flagged.has(i)) flagged.set(i, new Set());
      flagged.get(i).add(cls);
    };
    const events = f.events || [];
    for (const e of events) {
      if (e.kind === 'shield_intervention') flag(e.agent, 'intervened');
      if (e.kind === 'protocol_activation') flag(e.agent, 'protocol');
    }
    data.agents.forEach((a, i) => {
      const [x, y] = f.positions[i];
      const g = agents[i];
      g.setAttribute('data-x', String(x));
      g.setAttribute('data-y', String(y));
      g.setAttribute('transform', 'translate(' + x + ' ' + y + ')');
      shapes[i].setAttribute('transform', 'rotate(' + heading[k * data.agents.length + i] + ' 0.5 0.5)');
      const onGrid = !f.onGrid || f.onGrid[i] !== 0;
      const proposal = actionName(f.p, i);
      const action = actionName(f.a, i);
      if (proposal && action && proposal !== action) flag(i, 'intervened');
      const cls = flagged.get(i) || new Set();
      g.classList.toggle('intervened', cls.has('intervened'));
      g.classList.toggle('protocol', cls.has('protocol'));
      g.classList.toggle('offgrid', !onGrid);
      g.setAttribute('data-on-grid', onGrid ? '1' : '0');
      const row = rows[i];
      row.classList.toggle('intervened', cls.has('intervened'));
      row.classList.toggle('protocol', cls.has('protocol'));
      row.classList.toggle('offgrid', !onGrid);
      setText(row.children[1], onGrid ? cellText(f.positions[i]) : 'off the grid');
      setText(row.children[2], proposal || '\u2014');
      setText(row.children[3], action || '\u2014');
    });
    coins.forEach((c, j) => {
      if (c) c.classList.toggle('collected', !!f.coins && f.coins[j] === 0);
    });
    eventsList.textContent = '';
    for (const e of events) {
      const li = document.createElement('li');
      li.className = 'event';
      li.setAttribute('data-kind', e.kind);
      if (e.agent !== undefined) li.setAttribute('data-agent', String(e.agent));
      li.textContent = e.kind.replace(/_/g, ' ') + (e.agent !== undefined ? ': ' + data.agents[e.agent].name : '') +
        (e.cell ? ' at ' + cellText(e.cell) : '');
      eventsList.appendChild(li);
    }
    const v = data.sources[source].violation;
    if (violation) violation.classList.toggle('now', source === 'counterexample' && v && k >= v.step);
    if (v && k === v.step) {
      const li = document.createElement('li');
      li.className = 'event violation';
      li.setAttribute('data-kind', 'violation');
      li.textContent = 'violation (' + v.kind.replace(/_/g, ' ') + '): ' + (v.message || '');
      eventsList.appendChild(li);
    }
    follow(f);
    updateEventButtons();
    slider.max = String(fr.length - 1);
    slider.value = String(k);
    slider.setAttribute('max', String(fr.length - 1));
    slider.setAttribute('value', String(k));
    setText(stepText, String(k));
    setText(lastText, String(fr.length - 1));
    document.body.setAttribute('data-t', String(k));
    document.body.setAttribute('data-source', source);
  }

  // Selection (docs/render.md): the selected agent, its path, goal and row
  // are "selected", every other agent, path and goal "dimmed"; a ring follows
  // it on the map and #selection says where it stands.
  // A click on a selected agent clears the selection.
  const toggle = (i) => select(i === selected ? null : i);

  function select(i) {
    selected = Number.isInteger(i) && i >= 0 && i < data.agents.length ? i : null;
    const any = selected !== null;
    map.classList.toggle('selecting', any);
    data.agents.forEach((a, j) => {
      const on = j === selected;
      for (const el of [agents[j], pathEls[j], goalEls[j], startEls[j]]) {
        if (!el) continue;
        el.classList.toggle('selected', on);
        el.classList.toggle('dimmed', any && !on);
      }
      rows[j].classList.toggle('selected', on);
    });
    for (const b of selectButtons) b.setAttribute('aria-pressed', String(Number(b.dataset.agent) === selected));
    if (any) document.body.setAttribute('data-selected', String(selected));
    else document.body.removeAttribute('data-selected');
    selectionBox.hidden = !any;
    if (any && !ring) {
      ring = document.createElementNS(map.namespaceURI, 'circle');
      ring.setAttribute('id', 'selection-ring');
      ring.setAttribute('cx', '0');
      ring.setAttribute('cy', '0');
      map.appendChild(ring);
    }
    if (ring) ring.classList.toggle('hidden', !any);
    follow(decode(frames()[t]));
    if (any) scrollRowIntoView(rows[selected]);
  }

  function scrollRowIntoView(row) {
    const top = row.offsetTop - row.parentNode.parentNode.tHead.offsetHeight;
    if (top < tablebox.scrollTop) tablebox.scrollTop = top;
    else if (row.offsetTop + row.offsetHeight > tablebox.scrollTop + tablebox.clientHeight) {
      tablebox.scrollTop = row.offsetTop + row.offsetHeight - tablebox.clientHeight;
    }
  }

  function follow(f) {
    if (selected === null) return;
    const i = selected;
    const [x, y] = f.positions[i];
    const onGrid = !f.onGrid || f.onGrid[i] !== 0;
    ring.setAttribute('data-x', String(x));
    ring.setAttribute('data-y', String(y));
    ring.setAttribute('transform', 'translate(' + (x + 0.5) + ' ' + (y + 0.5) + ')');
    ring.classList.toggle('hidden', !onGrid);
    const perCell = map.getBoundingClientRect().width / data.width || 1;
    ring.setAttribute('r', String(Math.max(0.9, 9 / perCell)));
    const a = data.agents[i];
    const task = a.goal ? 'goal ' + cellText(a.goal) : a.collect ? 'collects ' + a.collect : '';
    setText(selectionText, a.name + ' at step ' + t + ': ' + (onGrid ? cellText(f.positions[i]) : 'off the grid') +
      (task ? ', ' + task : '') + (arrived(f, i) ? ', arrived' : ''));
    if (timer !== null) scrollRowIntoView(rows[i]);
  }

  // Whether agent i is done in frame f (docs/semantics.md): off the grid, on
  // its goal, or no coin of its colour left.
  function arrived(f, i) {
    if (f.onGrid && f.onGrid[i] === 0) return true;
    const a = data.agents[i];
    if (a.goal) return f.positions[i][0] === a.goal[0] && f.positions[i][1] === a.goal[1];
    if (a.collect) return !data.coins.some((c, k) => c.color === a.collect && (!f.coins || f.coins[k] !== 0));
    return false;
  }

  function showArrivals() {
    const fr = frames();
    arrivals.hidden = source === 'scenario';
    const last = fr.length - 1;
    const f = decode(fr[last]);
    const missing = data.agents.map((a, i) => i).filter((i) => !arrived(f, i));
    arrivalsTitle.textContent = 'Never arrived (' + missing.length + ' of ' + data.agents.length + ' by step ' +
      last + ')';
    neverArrived.textContent = '';
    if (missing.length === 0) {
      const li = document.createElement('li');
      li.className = 'all-arrived';
      li.textContent = 'Every agent arrived.';
      neverArrived.appendChild(li);
    }
    for (const i of missing) {
      const a = data.agents[i];
      const li = document.createElement('li');
      li.className = 'never-arrived';
      li.setAttribute('data-agent', String(i));
      li.setAttribute('data-x', String(f.positions[i][0]));
      li.setAttribute('data-y', String(f.positions[i][1]));
      if (a.goal) {
        li.setAttribute('data-goal-x', String(a.goal[0]));
        li.setAttribute('data-goal-y', String(a.goal[1]));
      }
      const b = document.createElement('button');
      b.type = 'button';
      b.className = 'select-agent';
      b.setAttribute('data-agent', String(i));
      b.setAttribute('aria-pressed', String(i === selected));
      b.textContent = a.name;
      b.addEventListener('click', () => toggle(i));
      li.appendChild(b);
      li.appendChild(document.createTextNode(' at ' + cellText(f.positions[i]) +
        (a.goal ? ', goal ' + cellText(a.goal) : a.collect ? ', collects ' + a.collect : '')));
      neverArrived.appendChild(li);
    }
    selectButtons.splice(0, selectButtons.length, ...document.querySelectorAll('.select-agent'));
  }

  // Event navigation: the steps of the shown source with an event of the
  // chosen kind (any kind by default); in a counterexample the violating
  // step counts as an event of kind "violation".
  const eventStepCache = {};
  function eventSteps() {
    const kind = eventKind.value;
    const key = source + '\n' + kind;
    if (eventStepCache[key]) return eventStepCache[key];
    const fr = frames();
    const v = data.sources[source].violation;
    const want = kind === '' ? -1 : data.event_kinds.indexOf(kind);
    const steps = [];
    for (let k = 0; k < fr.length; ++k) {
      const e = fr[k].e || [];
      const hit = kind === 'violation' ? false : want === -1 ? e.length > 0 : e.some((ev) => ev[0] === want);
      if (hit || (v && v.step === k && (kind === '' || kind === 'violation'))) steps.push(k);
    }
    eventStepCache[key] = steps;
    return steps;
  }

  function eventSummary(k) {
    const kind = eventKind.value;
    const f = decode(frames()[k]);
    const counts = new Map();
    for (const e of f.events) {
      if (kind !== '' && e.kind !== kind) continue;
      const name = e.kind.replace(/_/g, ' ');
      if (!counts.has(name)) counts.set(name, []);
      if (e.agent !== undefined) counts.get(name).push(data.agents[e.agent].name);
    }
    const v = data.sources[source].violation;
    if (v && v.step === k && (kind === '' || kind === 'violation')) counts.set('violation (' + v.kind.replace(/_/g, ' ') + ')', []);
    const parts = [];
    for (const [name, who] of counts) {
      parts.push(name + (who.length === 0 ? '' : who.length <= 3 ? ': ' + who.join(', ') : ': ' + who.slice(0, 3).join(', ') +
        ' and ' + (who.length - 3) + ' more'));
    }
    return parts.join('; ');
  }

  // The first step after t (forward) or the last before it with an event.
  function eventStep(forward) {
    const steps = eventSteps();
    if (forward) return steps.find((k) => k > t);
    for (let j = steps.length - 1; j >= 0; --j) if (steps[j] < t) return steps[j];
    return undefined;
  }

  function jumpEvent(forward) {
    pause();
    const k = eventStep(forward);
    if (k === undefined) {
      eventNav.textContent = forward ? 'No later event.' : 'No earlier event.';
      eventNav.setAttribute('data-step', '');
      return;
    }
    goto(k);
    eventNav.textContent = 'Step ' + k + ': ' + eventSummary(k);
    eventNav.setAttribute('data-step', String(k));
  }

  function updateEventButtons() {
    nextEventButton.disabled = eventStep(true) === undefined;
    prevEventButton.disabled = eventStep(false) === undefined;
  }

  function pause() {
    if (timer !== null) clearInterval(timer);
    timer = null;
    document.body.removeAttribute('data-playing');
  }

  function play() {
    pause();
    if (t >= frames().length - 1) goto(0);
    const delay = 1000 / Number(byId('speed').value || 4);
    timer = setInterval(() => {
      if (t >= frames().length - 1) pause();
      else goto(t + 1);
    }, delay);
    document.body.setAttribute('data-playing', '1');
  }

  function setSource(name) {
    if (!data.sources[name]) return false;
    source = name;
    if (sourceSelect) sourceSelect.value = name;
    showOverlays();
    showArrivals();
    goto(0);
    return true;
  }

  // The map fits the window: the largest size with the SVG's aspect ratio
  // whose box lies in the viewport below the controls and, when the window is
  // wide enough, beside the side panel.
  const natural = { w: Number(map.getAttribute('width')), h: Number(map.getAttribute('height')) };
  function fit() {
    // Resizing the map can show or hide the page's scroll bar, which changes
    // the width available: settle in a few rounds.
    for (let round = 0; round < 3; ++round) {
      const before = map.parentNode.parentNode.clientWidth;
      fitOnce();
      if (map.parentNode.parentNode.clientWidth === before) break;
    }
    if (selected !== null) follow(decode(frames()[t]));
  }

  function fitOnce() {
    const view = document.documentElement;
    const mapbox = map.parentNode;
    const main = mapbox.parentNode;
    const border = 2 * (parseFloat(getComputedStyle(map).borderLeftWidth) || 0);
    const mainWidth = main.clientWidth;
    const side = 336;  // #side's basis, the gap and a little slack
    const width = (mainWidth - side >= 240 ? mainWidth - side : mainWidth) - border;
    const top = mapbox.getBoundingClientRect().top + window.scrollY;
    const margin = parseFloat(getComputedStyle(document.body).marginBottom) || 0;
    const height = Math.max(60, view.clientHeight - top - margin - border - 2);
    const scale = Math.max(0.01, Math.min(width / natural.w, height / natural.h));
    map.style.width = (natural.w * scale).toFixed(2) + 'px';
    map.style.height = (natural.h * scale).toFixed(2) + 'px';
    map.setAttribute('data-scale', scale.toFixed(4));
  }

  byId('play').addEventListener('click', play);
  byId('pause').addEventListener('click', pause);
  byId('back').addEventListener('click', () => { pause(); goto(t - 1); });
  byId('forward').addEventListener('click', () => { pause(); goto(t + 1); });
  slider.addEventListener('input', () => { pause(); goto(slider.value); });
  byId('speed').addEventListener('change', () => { if (timer !== null) play(); });
  if (sourceSelect) {
    sourceSelect.addEventListener('change', () => {
      pause();
      setSource(sourceSelect.value);
      eventNav.textContent = '';
    });
  }
  byId('next-event').addEventListener('click', () => jumpEvent(true));
  byId('prev-event').addEventListener('click', () => jumpEvent(false));
  for (const kind of data.event_kinds.concat(Object.values(data.sources).some((s) => s.violation) ? ['violation'] : [])) {
    const o = document.createElement('option');
    o.value = kind;
    o.textContent = kind.replace(/_/g, ' ');
    eventKind.appendChild(o);
  }
  eventKind.addEventListener('change', () => { eventNav.textContent = ''; updateEventButtons(); });
  for (const b of selectButtons) b.addEventListener('click', () => toggle(Number(b.dataset.agent)));
  byId('clear-selection').addEventListener('click', () => select(null));
  // A click on the map selects the agent (or goal) drawn there or, failing
  // that, the agent standing on the clicked cell (agents can be tiny on
  // large maps).
  map.addEventListener('click', (ev) => {
    const g = ev.target.closest ? ev.target.closest('.agent, .goal') : null;
    if (g) { toggle(Number(g.getAttribute('data-agent'))); return; }
    const m = map.getScreenCTM();
    if (!m) return;
    const p = new DOMPoint(ev.clientX, ev.clientY).matrixTransform(m.inverse());
    const f = decode(frames()[t]);
    const at = f.positions.findIndex((q, i) => q[0] === Math.floor(p.x) && q[1] === Math.floor(p.y) &&
      (!f.onGrid || f.onGrid[i] !== 0));
    if (at >= 0) toggle(at);
  });
  for (const id of ['show-paths', 'show-heatmap']) {
    const box = byId(id);
    if (box) box.addEventListener('change', showOverlays);
  }
  document.addEventListener('keydown', (ev) => {
    if (ev.target && ev.target.tagName === 'SELECT') return;
    if (ev.ctrlKey || ev.metaKey || ev.altKey) return;
    const onButton = ev.target && ev.target.tagName === 'BUTTON';
    if (ev.key === 'Escape') { if (selected !== null) { select(null); ev.preventDefault(); } }
    else if (ev.key === 'n' || ev.key === 'N') { jumpEvent(true); ev.preventDefault(); }
    else if (ev.key === 'p' || ev.key === 'P') { jumpEvent(false); ev.preventDefault(); }
    else if (onButton && (ev.key === ' ' || ev.key === 'Enter')) return;  // the button's own click
    else if (ev.key === 'ArrowRight') { pause(); goto(t + 1); ev.preventDefault(); }
    else if (ev.key === 'ArrowLeft') { pause(); goto(t - 1); ev.preventDefault(); }
    else if (ev.key === ' ') { if (timer === null) play(); else pause(); ev.preventDefault(); }
  });

  // #t=5 and #source=counterexample&t=2 choose the frame on load.
  const hash = new URLSearchParams(window.location.hash.replace(/^#/, ''));
  if (hash.has('source')) setSource(hash.get('source'));
  showOverlays();
  showArrivals();
  goto(hash.has('t') ? hash.get('t') : 0);
  if (hash.has('agent')) select(Number(hash.get('agent')));
  fit();
  window.addEventListener('resize', fit);
  window.addEventListener('hashchange', () => {
    const h = new URLSearchParams(window.location.hash.replace(/^#/, ''));
    if (h.has('source')) setSource(h.get('source'));
    if (h.has('t')) goto(h.get('t'));
    if (h.has('agent')) select(Number(h.get('agent')));
  });

  window.pshieldReplay = {
    goto: (k) => { goto(k); return t; },
    play,
    pause,
    setSource,
    select: (i) => { select(i); return selected; },
    nextEvent: () => { jumpEvent(true); return t; },
    prevEvent: () => { jumpEvent(false); return t; },
    fit,
    get selected() { return selected; },
    get t() { return t; },
    get source() { return source; },
    get frameCount() { return frames().length; },
    sources: Object.keys(data.sources),
  };
})();
