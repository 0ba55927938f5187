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
  let source = Object.keys(data.sources)[0];
  let t = 0;
  let timer = null;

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
    slider.max = String(fr.length - 1);
    slider.value = String(k);
    slider.setAttribute('max', String(fr.length - 1));
    slider.setAttribute('value', String(k));
    setText(stepText, String(k));
    setText(lastText, String(fr.length - 1));
    document.body.setAttribute('data-t', String(k));
    document.body.setAttribute('data-source', source);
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
    goto(0);
    return true;
  }

  byId('play').addEventListener('click', play);
  byId('pause').addEventListener('click', pause);
  byId('back').addEventListener('click', () => { pause(); goto(t - 1); });
  byId('forward').addEventListener('click', () => { pause(); goto(t + 1); });
  slider.addEventListener('input', () => { pause(); goto(slider.value); });
  byId('speed').addEventListener('change', () => { if (timer !== null) play(); });
  if (sourceSelect) sourceSelect.addEventListener('change', () => { pause(); setSource(sourceSelect.value); });
  for (const id of ['show-paths', 'show-heatmap']) {
    const box = byId(id);
    if (box) box.addEventListener('change', showOverlays);
  }
  document.addEventListener('keydown', (ev) => {
    if (ev.target && ev.target.tagName === 'SELECT') return;
    if (ev.key === 'ArrowRight') { pause(); goto(t + 1); ev.preventDefault(); }
    else if (ev.key === 'ArrowLeft') { pause(); goto(t - 1); ev.preventDefault(); }
    else if (ev.key === ' ') { if (timer === null) play(); else pause(); ev.preventDefault(); }
  });

  // #t=5 and #source=counterexample&t=2 choose the frame on load.
  const hash = new URLSearchParams(window.location.hash.replace(/^#/, ''));
  if (hash.has('source')) setSource(hash.get('source'));
  showOverlays();
  goto(hash.has('t') ? hash.get('t') : 0);
  window.addEventListener('hashchange', () => {
    const h = new URLSearchParams(window.location.hash.replace(/^#/, ''));
    if (h.has('source')) setSource(h.get('source'));
    if (h.has('t')) goto(h.get('t'));
  });

  window.pshieldReplay = {
    goto: (k) => { goto(k); return t; },
    play,
    pause,
    setSource,
    get t() { return t; },
    get source() { return source; },
    get frameCount() { return frames().length; },
    sources: Object.keys(data.sources),
  };
})();
