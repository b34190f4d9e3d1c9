// hsmc report page: reads the JSON in #hsmc-data and draws every tab with
// uPlot. Charts are made when their view is first shown; a controller's
// toggle acts on every chart, histogram and path made or to be made.
(function () {
  'use strict';
  const D = JSON.parse(document.getElementById('hsmc-data').textContent);
  const CTRL = new Map(D.controllers.map((c) => [c.name, c]));
  const hidden = new Set();
  const charts = []; // {u, view, lines: [{controller, role}]}
  const paths = [];
  let syncing = false;

  const el = (tag, attrs, ...kids) => {
    const e = document.createElement(tag);
    for (const [k, v] of Object.entries(attrs || {})) {
      if (k === 'html') e.innerHTML = v;
      else if (k === 'text') e.textContent = v;
      else if (k.startsWith('on')) e.addEventListener(k.slice(2), v);
      else e.setAttribute(k, v);
    }
    for (const k of kids) if (k != null) e.append(k);
    return e;
  };

  function decode(b64) {
    const s = atob(b64);
    const bytes = new Uint8Array(s.length);
    for (let i = 0; i < s.length; i++) bytes[i] = s.charCodeAt(i);
    const f = new Float32Array(bytes.buffer);
    const out = new Array(f.length);
    for (let i = 0; i < f.length; i++) out[i] = Number.isNaN(f[i]) ? null : f[i];
    return out;
  }

  // Readout: six significant digits (the data holds seven).
  const fmt = (v) => (v == null ? '–' : Math.abs(v) >= 1e6 || (v !== 0 && Math.abs(v) < 1e-4) ? v.toExponential(5) : Number(v.toPrecision(6)).toString());

  // Three significant digits, for labels of single values.
  const tick = (v) => (v == null ? '' : Math.abs(v) < 1e-12 ? '0' : Number(v.toPrecision(3)).toString());
  // Axis ticks: as many decimals as the step between ticks needs, so that
  // no two ticks read the same.
  const ticks = (u, splits) => {
    const step = splits.length > 1 ? Math.abs(splits[1] - splits[0]) : 0;
    const big = Math.max(...splits.map((v) => Math.abs(v || 0)));
    if (step > 0 && (step < 1e-6 || big >= 1e6)) return splits.map((v) => (v == null ? '' : v.toExponential(2)));
    const dec = step > 0 ? Math.max(0, Math.ceil(-Math.log10(step) - 1e-9)) : 3;
    return splits.map((v) => (v == null ? '' : v.toFixed(dec)));
  };

  function darker(hex) {
    const n = parseInt(hex.slice(1), 16);
    const c = [(n >> 16) & 255, (n >> 8) & 255, n & 255].map((x) => Math.round(x * 0.55));
    return 'rgb(' + c.join(',') + ')';
  }

  const label = (name) => (CTRL.get(name) || { label: name }).label;
  const colour = (name) => (CTRL.get(name) || { colour: '#777777' }).colour;

  // ---- controller toggles -------------------------------------------------
  function setShown(name, show) {
    if (show) hidden.delete(name);
    else hidden.add(name);
    syncing = true;
    for (const c of charts) {
      c.lines.forEach((l, i) => {
        if (l.controller === name && c.u.series[i + 1].show !== show) c.u.setSeries(i + 1, { show });
      });
    }
    syncing = false;
    paths.forEach((p) => p.draw());
    document.querySelectorAll('.toggles button[data-controller]').forEach((b) => {
      b.setAttribute('aria-pressed', String(!hidden.has(b.dataset.controller)));
    });
  }
  const toggle = (name) => setShown(name, hidden.has(name));

  // ---- time-series charts -------------------------------------------------
  function chartWidth(container) {
    return Math.max(320, Math.floor(container.getBoundingClientRect().width) - 10);
  }

  function makeChart(box, ch, view) {
    const t = decode(ch.t);
    const data = [t];
    const series = [{ label: 't (s)', value: (u, v) => (v == null ? '–' : v.toFixed(2)) }];
    const lines = [];
    for (const l of ch.lines) {
      data.push(decode(l.y));
      lines.push({ controller: l.controller, role: l.role });
      const c = l.controller;
      const s = { value: (u, v) => fmt(v), show: c == null || !hidden.has(c) };
      if (l.role === 'reference') Object.assign(s, { label: 'reference', stroke: '#000', width: 1, dash: [3, 3] });
      else if (l.role === 'published') Object.assign(s, { label: label(c) + ' (published)', stroke: darker(colour(c)), width: 1.5, dash: [7, 4] });
      else Object.assign(s, { label: label(c), stroke: colour(c), width: 1.5 });
      series.push(s);
    }
    const wrap = el('div', { class: 'chart', 'data-column': ch.column });
    box.append(wrap);
    const opts = {
      title: ch.title + (ch.kept < ch.samples ? ` (${ch.kept} of ${ch.samples} samples, extrema kept)` : ''),
      width: chartWidth(wrap),
      height: 260,
      scales: { x: { time: false } },
      axes: [{ label: 't (s)', values: ticks }, { label: ch.unit, size: 60, values: ticks }],
      // No horizontal crosshair: synced to the same pixel row, it would mark
      // a different value in every chart.
      cursor: { y: false, sync: { key: view.id, setSeries: false }, drag: { x: true, y: false } },
      legend: { live: true },
      series,
      hooks: {
        setScale: [(u, key) => {
          if (key !== 'x' || syncing) return;
          syncing = true;
          for (const o of charts) {
            if (o.u !== u && o.view === view.id) o.u.setScale('x', { min: u.scales.x.min, max: u.scales.x.max });
          }
          syncing = false;
        }],
        // A legend click toggles the controller everywhere.
        setSeries: [(u, i, o) => {
          if (syncing || !o || o.show === undefined) return;
          const c = lines[i - 1] && lines[i - 1].controller;
          if (c != null) setShown(c, o.show);
        }],
      },
    };
    const u = new uPlot(opts, data, wrap);
    charts.push({ u, view: view.id, column: ch.column, lines });
  }

  // ---- the path in 3D -----------------------------------------------------
  function makePath(box, path) {
    const lines = path.lines.map((l) => ({ controller: l.controller, x: decode(l.x), y: decode(l.y), z: decode(l.z) }));
    const lo = [Infinity, Infinity, Infinity], hi = [-Infinity, -Infinity, -Infinity];
    for (const l of lines) ['x', 'y', 'z'].forEach((k, a) => l[k].forEach((v) => { if (v != null) { lo[a] = Math.min(lo[a], v); hi[a] = Math.max(hi[a], v); } }));
    const mid = lo.map((v, a) => (v + hi[a]) / 2);
    const span = Math.max(1e-6, ...hi.map((v, a) => v - lo[a]));
    const wrap = el('div', { class: 'path3' });
    const canvas = el('canvas', { width: 900, height: 560, 'aria-label': 'path in 3D' });
    wrap.append(el('div', { class: 'hint', text: 'Path in 3D: drag to turn, wheel to zoom, double-click to reset. Dots: the points the reference holds.' }), canvas);
    box.append(wrap);
    const ctx = canvas.getContext('2d');
    const st = { az: -0.7, el: 0.45, zoom: 1 };
    function project(p) {
      const x = p[0] - mid[0], y = p[1] - mid[1], z = p[2] - mid[2];
      const xr = Math.cos(st.az) * x - Math.sin(st.az) * y;
      const yr = Math.sin(st.az) * x + Math.cos(st.az) * y;
      const s = (st.zoom * 0.5 * Math.min(canvas.width, canvas.height)) / span;
      return [canvas.width / 2 + s * xr, canvas.height / 2 - s * (z * Math.cos(st.el) - yr * Math.sin(st.el))];
    }
    function seg(a, b, style, dash) {
      ctx.strokeStyle = style; ctx.setLineDash(dash || []);
      ctx.beginPath(); const p = project(a), q = project(b); ctx.moveTo(p[0], p[1]); ctx.lineTo(q[0], q[1]); ctx.stroke();
    }
    function draw() {
      ctx.fillStyle = '#fff'; ctx.fillRect(0, 0, canvas.width, canvas.height);
      ctx.lineWidth = 1; ctx.font = '12px sans-serif'; ctx.fillStyle = '#333';
      // The bounding box's three axes from its low corner, named and ticked.
      const o = lo.slice();
      ['x', 'y', 'z'].forEach((name, a) => {
        const e = lo.slice(); e[a] = hi[a];
        seg(o, e, '#999');
        const p = project(e);
        ctx.fillText(`${name} = ${tick(hi[a])} m`, p[0] + 4, p[1] - 4);
      });
      const p0 = project(o);
      ctx.fillText(`x, y, z = ${tick(lo[0])}, ${tick(lo[1])}, ${tick(lo[2])} m`, p0[0] + 4, p0[1] + 14);
      for (const l of lines) {
        if (l.controller != null && hidden.has(l.controller)) continue;
        ctx.strokeStyle = l.controller == null ? '#000' : colour(l.controller);
        ctx.setLineDash(l.controller == null ? [4, 4] : []);
        ctx.lineWidth = l.controller == null ? 1 : 1.5;
        ctx.beginPath();
        let pen = false;
        for (let i = 0; i < l.x.length; i++) {
          if (l.x[i] == null || l.y[i] == null || l.z[i] == null) { pen = false; continue; }
          const p = project([l.x[i], l.y[i], l.z[i]]);
          if (pen) ctx.lineTo(p[0], p[1]); else ctx.moveTo(p[0], p[1]);
          pen = true;
        }
        ctx.stroke();
      }
      ctx.setLineDash([]);
      ctx.fillStyle = '#d55e00';
      for (const h of path.held) {
        const p = project(h);
        ctx.beginPath(); ctx.arc(p[0], p[1], 5, 0, 2 * Math.PI); ctx.fill();
      }
    }
    let drag = null;
    canvas.addEventListener('mousedown', (e) => { drag = [e.clientX, e.clientY, st.az, st.el]; });
    window.addEventListener('mouseup', () => { drag = null; });
    canvas.addEventListener('mousemove', (e) => {
      if (!drag) return;
      st.az = drag[2] - (e.clientX - drag[0]) * 0.01;
      st.el = Math.max(-1.5, Math.min(1.5, drag[3] + (e.clientY - drag[1]) * 0.01));
      draw();
    });
    canvas.addEventListener('wheel', (e) => { e.preventDefault(); st.zoom *= e.deltaY < 0 ? 1.1 : 1 / 1.1; draw(); }, { passive: false });
    canvas.addEventListener('dblclick', () => { Object.assign(st, { az: -0.7, el: 0.45, zoom: 1 }); draw(); });
    const p = { draw, canvas };
    paths.push(p);
    draw();
  }

  // ---- tabs ---------------------------------------------------------------
  function flightsTab(sec, tab) {
    const bar = el('div', { class: 'views' });
    const body = el('div');
    sec.append(bar, body);
    const made = new Map();
    function show(id) {
      bar.querySelectorAll('button').forEach((b) => b.classList.toggle('active', b.dataset.view === id));
      for (const [vid, box] of made) box.style.display = vid === id ? '' : 'none';
      if (!made.has(id)) {
        const v = tab.views.find((x) => x.id === id);
        const box = el('div', { class: 'view', 'data-view': id });
        made.set(id, box);
        body.append(box);
        box.append(el('h2', { text: v.title }), el('div', { html: v.html }));
        const grid = el('div', { class: 'grid' });
        box.append(el('p', { class: 'note', text: 'Drag across a chart to zoom all of this view\'s charts, double-click to zoom out; the legend reads every series at the cursor; click a controller (here or above) to hide it everywhere.' }), grid);
        for (const ch of v.charts) makeChart(grid, ch, v);
        if (v.path) makePath(box, v.path);
      }
      history.replaceState(null, '', '#' + tab.id + '/' + id);
    }
    for (const v of tab.views) bar.append(el('button', { 'data-view': v.id, text: v.title, onclick: () => show(v.id) }));
    return { show, first: tab.views.length ? tab.views[0].id : null };
  }

  const get = (obj, path) => path.split('.').reduce((o, k) => (o == null ? o : o[k]), obj);

  function sortable(table) {
    table.classList.add('sortable');
    table.querySelectorAll('th').forEach((th, col) => th.addEventListener('click', () => {
      const dir = th.dataset.dir === 'asc' ? 'desc' : 'asc';
      table.querySelectorAll('th').forEach((h) => delete h.dataset.dir);
      th.dataset.dir = dir;
      const rows = Array.from(table.tBodies[0].rows);
      const key = (r) => { const c = r.cells[col]; const v = c.dataset.v; return v !== undefined && v !== '' ? Number(v) : c.textContent; };
      rows.sort((a, b) => { const x = key(a), y = key(b); const c = typeof x === 'number' && typeof y === 'number' ? x - y : String(x).localeCompare(String(y)); return dir === 'asc' ? c : -c; });
      rows.forEach((r) => table.tBodies[0].append(r));
    }));
  }

  function leaderboardTab(sec, tab) {
    const cells = tab.cells;
    // The floor is the set point's: a leaderboard without it (a real
    // airframe's scenarios) has none to draw or name.
    const hasFloor = tab.floor && cells.some((c) => c.scenario === 'setpoint');
    const published = cells.some((c) => c.gains === 'published_model');
    sec.append(el('p', { class: 'intro', html: 'Per scenario and condition, ranked by position RMSE (mean over the runs)' + (published ? '; the published model\'s rows (gains <i>published_model</i>) are shown, not ranked' : '') + '. Bars: the 95 % bootstrap interval of the mean position RMSE, its mean as a black tick' + (hasFloor ? `, the set point's physical floor (${fmt(tab.floor.position)} m: no controller can go below it) as the dashed orange line` : '') + '. Click a heading to sort.' }));
    const groups = new Map();
    for (const c of cells) {
      const k = c.scenario + ' · ' + c.condition;
      if (!groups.has(k)) groups.set(k, []);
      groups.get(k).push(c);
    }
    // The cell's numbers and their headings: hsmc_studies::leaderboard::CELL_COLUMNS.
    const num = tab.columns.map((c) => [c.path, c.digits]);
    const heads = tab.columns.map((c) => c.head);
    for (const [k, rows] of groups) {
      const floor = tab.floor && rows[0].scenario === 'setpoint' ? tab.floor.position : null;
      const ok = rows.filter((c) => c.position_rmse && c.not_applicable == null).map((c) => c.position_rmse);
      // The bars span the group's intervals and its floor, with a margin.
      const top = Math.max(floor || 0, ...ok.map((p) => p.hi));
      const bottom = Math.min(floor == null ? Infinity : floor, ...ok.map((p) => p.lo));
      const pad = Math.max(1e-9, 0.05 * (top - bottom), 0.01 * top);
      const min = Math.max(0, bottom - pad), max = top + pad;
      const at = (v) => (100 * (v - min)) / (max - min);
      const table = el('table', { class: 'leaderboard', 'data-group': k });
      const hr = el('tr', {}, el('th', { text: 'controller' }), el('th', { text: 'gains' }), ...heads.map((h) => el('th', { text: h })), el('th', { text: '95 % interval' }));
      table.append(el('thead', {}, hr));
      const tb = el('tbody');
      // Ranked rows first, in rank order; the unranked (rank 0) after them.
      const order = (c) => (c.rank == null || c.rank === 0 ? 1e9 : c.rank);
      rows.sort((a, b) => order(a) - order(b));
      for (const c of rows) {
        const tr = el('tr', { 'data-scenario': c.scenario, 'data-condition': c.condition, 'data-controller': c.controller, 'data-gains': c.gains });
        tr.append(el('td', { text: label(c.controller) }), el('td', { text: c.gains }));
        for (const [f, d] of num) {
          const v = get(c, f);
          // Rank 0: not ranked (the published model's rows, no finished run).
          const text = v == null || (f === 'rank' && v === 0) ? '–' : Number(v).toFixed(d);
          tr.append(el('td', { 'data-field': f, 'data-v': v == null ? '' : String(v), text }));
        }
        const bar = el('div', { class: 'bar' });
        const pr = c.position_rmse;
        if (pr && c.not_applicable == null) {
          bar.append(el('div', { class: 'ci', style: `left:${at(pr.lo)}%;width:${Math.max(0.3, at(pr.hi) - at(pr.lo))}%` }));
          bar.append(el('div', { class: 'mean', style: `left:${at(pr.mean)}%` }));
          bar.title = `${fmt(pr.mean)} m [${fmt(pr.lo)}, ${fmt(pr.hi)}]`;
        }
        if (floor) bar.append(el('div', { class: 'floor', style: `left:${at(floor)}%`, title: 'physical floor' }));
        const last = el('td', {}, bar);
        if (c.not_applicable != null) last.append(el('span', { class: 'note', text: 'n/a: ' + c.not_applicable }));
        tr.append(last);
        tb.append(tr);
      }
      table.append(tb);
      sortable(table);
      sec.append(el('h2', { text: k }), el('p', { class: 'note', text: `Bars from ${tick(min)} m to ${tick(max)} m.` }), table);
    }
  }

  const OUTCOMES = [['held', '#0072b2'], ['degraded', '#56b4e9'], ['lost', '#e69f00'], ['diverged', '#000000']];
  function faultsTab(sec, tab) {
    const tip = document.getElementById('tooltip');
    sec.append(el('div', { class: 'legend-row' }, ...OUTCOMES.map(([n, c]) => el('span', {}, el('span', { class: 'swatch', style: 'background:' + c }), n))));
    sec.append(el('p', { class: 'intro', text: 'Each cell: the shares of the seeds that held, degraded, lost or diverged under the fault (colour-blind-safe, Okabe and Ito). Hover a cell for its numbers.' }));
    for (const s of tab.suites) {
      const ctrls = [...new Set(s.cells.map((c) => c.controller))];
      const faults = [...new Set(s.cells.map((c) => c.fault + '\u0000' + c.severity))];
      const table = el('table', { class: 'heat', 'data-scenario': s.scenario });
      table.append(el('tr', {}, el('th', { text: 'fault' }), el('th', { text: 'severity' }), ...ctrls.map((c) => el('th', { text: label(c) }))));
      for (const f of faults) {
        const [fault, severity] = f.split('\u0000');
        const tr = el('tr', {}, el('td', { text: fault }), el('td', { text: severity }));
        for (const c of ctrls) {
          const cell = s.cells.find((x) => x.controller === c && x.fault === fault && x.severity === severity);
          const td = el('td', { class: 'cell' });
          if (cell && cell.not_applicable == null) {
            const stack = el('div', { class: 'stack' });
            for (const [n, col] of OUTCOMES) stack.append(el('span', { style: `width:${100 * cell[n]}%;background:${col}` }));
            td.append(stack);
            const text = `${label(c)}, ${fault} (${severity}), ${cell.seeds} seeds\n` + OUTCOMES.map(([n]) => `${n} ${(100 * cell[n]).toFixed(0)} %`).join(', ') + (cell.median_rmse != null ? `\nmedian RMSE ${fmt(cell.median_rmse)} m (fault-free ${fmt(cell.median_rmse_fault_free)} m)` : '');
            td.dataset.tip = text;
            td.addEventListener('mousemove', (e) => { tip.textContent = text; tip.style.display = 'block'; tip.style.left = e.clientX + 12 + 'px'; tip.style.top = e.clientY + 12 + 'px'; });
            td.addEventListener('mouseleave', () => { tip.style.display = 'none'; });
          } else {
            td.textContent = cell ? 'n/a' : '';
            if (cell) td.title = cell.not_applicable;
          }
          tr.append(td);
        }
        table.append(tr);
      }
      sec.append(el('h2', { text: 'Scenario ' + s.scenario }), table);
    }
  }

  function histogramsTab(sec, tab) {
    for (const g of tab.groups) {
      sec.append(el('h2', { text: g.title }));
      sec.append(el('p', { class: 'intro', text: Object.entries(g.runs).map(([c, [n, d]]) => `${label(c)}: ${n} runs, ${d} diverged`).join('; ') }));
      const grid = el('div', { class: 'grid' });
      sec.append(grid);
      g.histograms.forEach((h, hi) => {
        const names = Object.keys(h.counts);
        const data = [h.edges, ...names.map((n) => [...h.counts[n], h.counts[n][h.counts[n].length - 1]])];
        const wrap = el('div', { class: 'chart', 'data-column': h.metric });
        grid.append(wrap);
        const lines = names.map((n) => ({ controller: n, role: 'run' }));
        const u = new uPlot({
          title: h.metric, width: chartWidth(wrap), height: 220,
          scales: { x: { time: false }, y: { range: (u, lo, hi) => [0, Math.max(1, hi) * 1.05] } },
          axes: [{ label: h.metric, values: ticks }, { label: 'runs', values: ticks }],
          cursor: { drag: { x: true, y: false } },
          series: [{ label: h.metric, value: (u, v) => fmt(v) }, ...names.map((n) => ({ label: label(n), stroke: colour(n), width: 1.5, show: !hidden.has(n), paths: uPlot.paths.stepped({ align: 1 }), points: { show: false }, value: (u, v) => (v == null ? '–' : String(v)) }))],
          hooks: { setSeries: [(u, i, o) => { if (!syncing && o && o.show !== undefined) setShown(names[i - 1], o.show); }] },
        }, data, wrap);
        charts.push({ u, view: 'hist-' + hi, column: h.metric, lines });
      });
    }
  }

  function tuningTab(sec, tab) {
    sec.append(el('p', { class: 'intro', text: 'Each CMA-ES evaluation\'s cost (dots) and the best so far (line), on a log scale; below, the tuned gains as written, with the command and the before/after summary in its header.' }));
    for (const r of tab.runs) {
      sec.append(el('h2', { text: r.title }));
      const wrap = el('div', { class: 'chart', 'data-column': r.title });
      sec.append(wrap);
      const x = r.cost.map((_, i) => i + 1);
      let b = Infinity;
      const best = r.cost.map((c) => (c == null ? (b === Infinity ? null : b) : (b = Math.min(b, c))));
      const u = new uPlot({
        title: r.title, width: chartWidth(wrap), height: 280,
        scales: { x: { time: false }, y: { distr: 3 } },
        axes: [{ label: 'evaluation', values: ticks }, { label: 'cost (log)', size: 70 }],
        series: [{ label: 'evaluation' }, { label: 'cost', stroke: '#56b4e9', paths: () => null, points: { show: true, size: 4, fill: '#56b4e9' }, value: (u, v) => fmt(v) }, { label: 'best so far', stroke: '#d55e00', width: 2, points: { show: false }, value: (u, v) => fmt(v) }],
      }, [x, r.cost, best], wrap);
      charts.push({ u, view: 'tuning', column: r.title, lines: [{ controller: null, role: 'cost' }, { controller: null, role: 'best' }] });
      if (r.toml) sec.append(el('pre', { class: 'toml', text: r.toml }));
    }
  }

  // ---- the page -----------------------------------------------------------
  const header = el('header');
  header.append(el('h1', { text: D.title }));
  const nav = el('nav', { class: 'tabs' });
  const toggles = el('div', { class: 'toggles' }, el('span', { class: 'hint', text: 'Controllers:' }));
  for (const c of D.controllers) {
    toggles.append(el('button', { 'data-controller': c.name, 'aria-pressed': 'true', onclick: () => toggle(c.name) }, el('span', { class: 'swatch', style: 'background:' + c.colour }), c.label));
  }
  header.append(nav, toggles);
  const main = el('main');
  main.append(el('div', { class: 'intro', html: D.intro }));
  document.getElementById('app').append(header, main, el('div', { id: 'tooltip' }));
  const sections = new Map();
  const built = new Map();
  function showTab(id, viewId) {
    for (const [tid, s] of sections) s.classList.toggle('active', tid === id);
    nav.querySelectorAll('button').forEach((b) => b.classList.toggle('active', b.dataset.tab === id));
    const tab = D.tabs.find((t) => t.id === id);
    const sec = sections.get(id);
    if (!built.has(id)) {
      let r = null;
      if (tab.kind === 'flights') r = flightsTab(sec, tab);
      else if (tab.kind === 'leaderboard') leaderboardTab(sec, tab);
      else if (tab.kind === 'faults') faultsTab(sec, tab);
      else if (tab.kind === 'histograms') histogramsTab(sec, tab);
      else if (tab.kind === 'tuning') tuningTab(sec, tab);
      else sec.append(el('div', { html: tab.html }));
      built.set(id, r);
    }
    const r = built.get(id);
    if (r && (viewId || r.first)) r.show(tab.views.some((v) => v.id === viewId) ? viewId : r.first);
    else history.replaceState(null, '', '#' + id);
  }
  for (const t of D.tabs) {
    nav.append(el('button', { 'data-tab': t.id, text: t.title, onclick: () => showTab(t.id) }));
    const s = el('section', { class: 'tab', 'data-tab': t.id });
    sections.set(t.id, s);
    main.append(s);
  }
  window.addEventListener('resize', () => {
    for (const c of charts) {
      const box = c.u.root.parentElement;
      if (box.offsetParent !== null) c.u.setSize({ width: chartWidth(box), height: c.u.height });
    }
  });
  // What a test or a reader's console can reach.
  window.hsmc = { data: D, charts, paths, hidden, toggle, setShown, showTab };
  const [h0, h1] = decodeURIComponent(location.hash.slice(1)).split('/');
  if (D.tabs.length) showTab(D.tabs.some((t) => t.id === h0) ? h0 : D.tabs[0].id, h1);
})();
