// The report pages' figures: drawn by ECharts (inlined above this script) from the page's own data
// (<script type="application/json" id="report-data">), written by the C++ writers. One renderer
// for every page; the figure specs say what to draw, this script only says how.
// Linked views: a point, cell or table row that carries a design id selects that design; the
// response figure then shows its precomputed response and the build-sheet panel its numbers.
(function () {
  'use strict';
  const start_ms = performance.now();
  const data = JSON.parse(document.getElementById('report-data').textContent);
  const designs = data.designs || {};
  const charts = {};
  // Marks (performance.now(), from navigation start; bench/web/page_speed.js reads them): start, the
  // library parsed and run; data_ms, the page's JSON parsed; chart_ms, each figure's init and setOption.
  const state = { selected: null, drawn: {}, errors: [], start_ms, data_ms: performance.now(), chart_ms: {} };
  const fmt = (v) => (v === null || v === undefined || !isFinite(v) ? '-' : Math.abs(v) >= 1e4 || (v !== 0 && Math.abs(v) < 1e-3) ? v.toExponential(3) : (+v.toPrecision(4)).toString());

  function axis(a, kind) {
    const ax = { type: a && a.log ? 'log' : 'value', name: a ? a.name : '', nameLocation: 'middle', nameGap: kind === 'y' ? 52 : 28,
      scale: true, axisLabel: { formatter: fmt }, splitLine: { lineStyle: { color: '#eee' } } };
    if (a && a.min !== undefined) ax.min = a.min;
    if (a && a.max !== undefined) ax.max = a.max;
    return ax;
  }

  // An xy figure: lines, points, steps; reference lines; an initial zoom window on x.
  function xyOption(f) {
    const series = f.series.map((s) => {
      // A series of the selected design opens with the design selected when the figure is drawn.
      const o = { name: s.name, type: s.kind === 'points' ? 'scatter' : 'line', data: s.role ? selectedData(f, s, state.selected) : s.data, yAxisIndex: s.y2 ? 1 : 0,
        showSymbol: s.kind !== 'line', symbol: s.symbol || 'circle', symbolSize: s.size || 7, step: s.kind === 'step' ? 'end' : false,
        lineStyle: { width: s.width || 1.5, type: s.dash ? 'dashed' : 'solid', color: s.color }, itemStyle: { color: s.color },
        animation: false, z: s.z || 2, emphasis: { disabled: s.kind === 'line' } };
      if (s.kind === 'points' && s.data.length > 2000) o.large = true;  // the evaluations' cloud: drawn in one pass
      if (s.hollow) o.itemStyle = { color: 'rgba(255,255,255,0)', borderColor: s.color, borderWidth: 2 };
      if (s.kind === 'linepoints') { o.type = 'line'; o.showSymbol = true; }
      return o;
    });
    const marks = f.marks || {};
    const markLine = [];
    (marks.hlines || []).forEach((m) => markLine.push({ yAxis: m.y, name: m.label, lineStyle: { color: m.color || '#d62728', type: 'dashed' }, label: { formatter: m.label, position: 'insideEndTop' } }));
    (marks.vlines || []).forEach((m) => markLine.push({ xAxis: m.x, name: m.label, lineStyle: { color: m.color || '#2ca02c', type: m.dash ? 'dashed' : 'solid', width: 2 }, label: { formatter: m.label, position: 'insideEndTop' } }));
    if (markLine.length) {
      series.push({ name: 'marks', type: 'line', data: [], markLine: { symbol: 'none', silent: true, data: markLine, animation: false } });
    }
    const points = f.series.some((s) => s.kind === 'points');
    const o = {
      animation: false,
      title: { text: f.title, left: 'center', textStyle: { fontSize: 14 } },
      legend: { top: 24, type: 'scroll', data: f.series.map((s) => s.name) },
      grid: { left: 78, right: f.y2 ? 78 : 30, top: 64, bottom: 78 },
      toolbox: { right: 10, feature: { dataZoom: {}, restore: {}, saveAsImage: { pixelRatio: 2 } } },
      tooltip: points ? { trigger: 'item', formatter: (p) => tip(f, p) } : { trigger: 'axis', axisPointer: { type: 'cross' }, valueFormatter: fmt },
      xAxis: axis(f.x, 'x'),
      yAxis: [axis(f.y, 'y')].concat(f.y2 ? [Object.assign(axis(f.y2, 'y'), { splitLine: { show: false } })] : []),
      dataZoom: [{ type: 'inside', xAxisIndex: 0, filterMode: 'none' }, { type: 'slider', xAxisIndex: 0, filterMode: 'none', bottom: 8, height: 18 },
        { type: 'inside', yAxisIndex: 0, filterMode: 'none', zoomOnMouseWheel: 'shift', moveOnMouseMove: false }],
      series: series,
    };
    if (f.zoom) { o.dataZoom[0].startValue = o.dataZoom[1].startValue = f.zoom[0]; o.dataZoom[0].endValue = o.dataZoom[1].endValue = f.zoom[1]; }
    if (f.yzoom) { o.dataZoom[2].startValue = f.yzoom[0]; o.dataZoom[2].endValue = f.yzoom[1]; }
    return o;
  }

  function tip(f, p) {
    const v = p.value || p.data;
    if (!Array.isArray(v)) return p.seriesName;
    const d = v[2] !== undefined && designs[v[2]];
    let s = '<b>' + p.seriesName + '</b><br>' + (f.x.name || 'x') + ': ' + fmt(v[0]) + '<br>' + (f.y.name || 'y') + ': ' + fmt(v[1]);
    if (d) s += '<br>' + d.label + (d.response ? '<br><i>click: its response</i>' : '<br><i>click: its numbers</i>');
    return s;
  }

  // A heat map over a grid (category axes = the grid's own values, so the axes span exactly the
  // box), a perceptual colour map (viridis) in labelled steps, log-spaced when asked.
  function heatOption(f) {
    const vals = f.cells.map((c) => c[2]).filter((v) => isFinite(v) && (!f.value.log || v > 0));
    let lo = Math.min.apply(null, vals), hi = Math.max.apply(null, vals);
    if (!(hi > lo)) hi = lo + (lo === 0 ? 1 : Math.abs(lo) * 0.01);
    const viridis = ['#440154', '#46327e', '#365c8d', '#277f8e', '#1fa187', '#4ac16d', '#a0da39', '#fde725'];
    const pieces = [];
    for (let k = 0; k < viridis.length; ++k) {
      const a = f.value.log ? lo * Math.pow(hi / lo, k / viridis.length) : lo + (hi - lo) * k / viridis.length;
      const b = f.value.log ? lo * Math.pow(hi / lo, (k + 1) / viridis.length) : lo + (hi - lo) * (k + 1) / viridis.length;
      pieces.push({ gte: a, lt: k === viridis.length - 1 ? Infinity : b, color: viridis[k], label: fmt(a) + ' - ' + fmt(b) + (f.value.unit ? ' ' + f.value.unit : '') });
    }
    const cat = (a) => ({ type: 'category', data: a.values.map(fmt), name: a.name, nameLocation: 'middle', nameGap: 30, splitArea: { show: false } });
    const series = [{ name: f.value.name, type: 'heatmap', data: f.cells.filter((c) => isFinite(c[2])), emphasis: { itemStyle: { borderColor: '#000', borderWidth: 1 } } }];
    if (f.censored && f.censored.length)
      series.push({ name: 'censored (lower bound)', type: 'scatter', data: f.censored, symbol: 'triangle', symbolSize: 7, itemStyle: { color: '#fff', borderColor: '#000' } });
    if (f.failed && f.failed.length)
      series.push({ name: 'failed or rejected', type: 'scatter', data: f.failed, symbol: 'rect', symbolSize: 9, itemStyle: { color: '#bbb' } });
    if (f.marker) series.push({ name: f.marker.name, type: 'scatter', data: [f.marker.at], symbol: 'path://M0,5H10M5,0V10', symbolSize: 18, itemStyle: { color: '#000', borderColor: '#fff', borderWidth: 3 } });
    return {
      animation: false,
      title: { text: f.title, left: 'center', textStyle: { fontSize: 14 } },
      legend: { top: 24, data: series.slice(1).map((s) => s.name) },
      grid: { left: 70, right: 200, top: 60, bottom: 50 },
      tooltip: { formatter: (p) => { const c = p.data; const v = Array.isArray(c) ? c : c.value; return '<b>' + p.seriesName + '</b><br>' + f.x.name + ': ' + fmt(f.x.values[v[0]]) + '<br>' + f.y.name + ': ' + fmt(f.y.values[v[1]]) + (v[2] !== undefined && p.seriesType === 'heatmap' ? '<br>' + f.value.name + ': ' + fmt(v[2]) + ' ' + (f.value.unit || '') : ''); } },
      xAxis: cat(f.x), yAxis: cat(f.y),
      visualMap: { type: 'piecewise', seriesIndex: 0, dimension: 2, pieces: pieces, showLabel: true, right: 6, top: 'middle', align: 'left', itemWidth: 16, itemHeight: 12, text: [f.value.name + (f.value.unit ? ' [' + f.value.unit + ']' : ''), ''], textStyle: { fontSize: 11 } },
      series: series,
    };
  }

  function parallelOption(f) {
    return {
      animation: false,
      title: { text: f.title, left: 'center', textStyle: { fontSize: 14 } },
      legend: { top: 24, data: f.groups.map((g) => g.name) },
      parallelAxis: f.axes.map((a, i) => ({ dim: i, name: a.name, min: a.min, max: a.max, nameLocation: 'end', axisLabel: { formatter: fmt } })),
      parallel: { left: 80, right: 80, top: 80, bottom: 40 },
      tooltip: { trigger: 'item', formatter: (p) => '<b>' + p.seriesName + (p.name && designs[p.name] ? ' (' + esc(designs[p.name].label) + ')' : '') + '</b><br>' + f.axes.map((a, i) => a.name + ': ' + fmt(p.value[i])).join('<br>') },
      series: f.groups.map((g) => ({ name: g.name, type: 'parallel', data: g.lines, lineStyle: { color: g.color, width: g.width || 1, opacity: g.opacity || 0.6 } })),
    };
  }

  // The build-sheet panel and every figure that shows the selected design.
  function select(id) {
    const d = designs[id];
    if (!d) return;
    state.selected = id;
    const panel = document.getElementById('selected-design');
    if (panel) panel.innerHTML = panelHtml(id, d);
    data.figures.forEach((f) => showSelected(f, id));
    document.querySelectorAll('tr.pick').forEach((tr) => tr.classList.toggle('selected', tr.dataset.design === id));
  }
  // What a series of the selected design draws: its precomputed response (none for the design the
  // page opens on, the optimum, drawn already) or its point on this figure.
  const none = [];
  function selectedData(f, s, id) {
    const d = designs[id];
    if (!d) return none;
    if (s.role === 'selected-response') return id !== data.initial && d.response ? d.response : none;
    return d.points && d.points[f.id] ? [d.points[f.id]] : none;
  }
  // One figure's view of the selected design: redrawn only when what it shows changes. A figure
  // drawn later opens with it (xyOption) and only records it (opening).
  const shown = {};
  function showSelected(f, id, opening) {
    const c = charts[f.id];
    if (!c || f.kind !== 'xy') return;
    const out = f.series.map(() => ({}));
    let changed = false;
    f.series.forEach((s, k) => {
      if (!s.role) return;
      const v = selectedData(f, s, id), key = f.id + '/' + k, ref = s.role === 'selected-point' ? v[0] : v;
      if (!opening && shown[key] !== ref) {
        out[k] = { data: v };
        changed = true;
      }
      shown[key] = ref;
    });
    if (changed) c.setOption({ series: out });
  }
  // The selected design's numbers and build sheet, beside the optimum's (the page's reference)
  // unless it is the optimum: one table each, a row per name of either design.
  function panelHtml(id, d) {
    const ref = data.reference && designs[data.reference];
    const two = ref && id !== data.reference && id !== data.initial;
    const table = (tid, key) => {
      const a = d[key] || [], b = two ? ref[key] || [] : [];
      const names = a.map((r) => r[0]).concat(b.map((r) => r[0]).filter((n) => !a.some((r) => r[0] === n)));
      const value = (rows, n) => { const r = rows.find((x) => x[0] === n); return r ? r[1] : '-'; };
      let h = '<table id="' + tid + '"><tr><th></th><th>this design</th>' + (two ? '<th>' + esc(ref.label) + '</th>' : '') + '</tr>';
      names.forEach((n) => { h += '<tr><th>' + esc(n) + '</th><td class="num" data-name="' + esc(n) + '">' + esc(value(a, n)) + '</td>' + (two ? '<td class="num">' + esc(value(b, n)) + '</td>' : '') + '</tr>'; });
      return h + '</table>';
    };
    let h = '<h3>' + esc(d.label) + '</h3>' + table('selected-numbers', 'rows');
    h += d.response ? (two ? '<p class="note">Its response: purple in the response figure, the optimum\'s blue.</p>' : '')
      : '<p class="note">Its response was not precomputed for this page.</p>';
    if (d.sheet) {
      h += '<h3>Build sheet</h3>' + table('selected-sheet', 'sheet');
      if (d.sheet_warnings && d.sheet_warnings.length) h += '<ul class="warnings">' + d.sheet_warnings.map((w) => '<li>' + (two ? 'This design: ' : '') + esc(w) + '</li>').join('') + '</ul>';
    } else if (ref) {  // an optimisation's page: the linked designs have one
      h += '<p class="note">Its build sheet was not computed for this page (the designs with a precomputed response have one).</p>';
    }
    return h;
  }
  function esc(s) { return String(s).replace(/[&<>"]/g, (c) => ({ '&': '&amp;', '<': '&lt;', '>': '&gt;', '"': '&quot;' }[c])); }

  // Drawing: the figures in the first screen at once; then the others, one per task in page order
  // (the page can be read and scrolled while they draw), a figure about to scroll into view first.
  // Every figure is drawn without scrolling; the marks say when the first screen and all are done.
  function draw(f) {
    const el = document.getElementById('chart-' + f.id);
    if (!el || charts[f.id]) return;
    const t0 = performance.now();
    try {
      const c = echarts.init(el, null, { renderer: 'canvas' });
      charts[f.id] = c;
      c.on('finished', () => {
        if (state.drawn[f.id]) return;
        state.drawn[f.id] = true;
        if (state.visible_ms === undefined && firstScreen.every((id) => state.drawn[id])) {
          state.visible_ms = performance.now();
          setTimeout(drawNext, 0);
        }
        // The time from navigation to the last figure drawn (bench/web/page_speed.js reads it).
        if (state.drawn_ms === undefined && Object.keys(state.drawn).length === data.figures.length) state.drawn_ms = performance.now();
      });
      c.setOption(f.kind === 'heatmap' ? heatOption(f) : f.kind === 'parallel' ? parallelOption(f) : xyOption(f));
      c.on('click', (p) => {
        if (f.kind === 'parallel') { if (p.data && designs[p.data.name]) select(p.data.name); return; }  // a swarm member
        const v = p.data && (Array.isArray(p.data) ? p.data : p.data.value);
        // A heat map's cell under a marker (censored, failed, the centre): its id by its indices.
        const id = v && (f.kind === 'heatmap' ? (f.cell_id || '').replace('{i}', v[0]).replace('{j}', v[1]) : v[2]);
        if (id !== undefined && designs[id]) select(id);
      });
      if (state.selected) showSelected(f, state.selected, true);
      state.chart_ms[f.id] = performance.now() - t0;
    } catch (e) {
      state.errors.push(f.id + ': ' + e.message);
      el.textContent = 'This figure could not be drawn: ' + e.message;
      throw e;
    }
  }
  const onPage = data.figures.filter((f) => document.getElementById('chart-' + f.id));
  const firstScreen = onPage.filter((f) => document.getElementById('chart-' + f.id).getBoundingClientRect().top < window.innerHeight).map((f) => f.id);
  const queue = onPage.filter((f) => !firstScreen.includes(f.id));
  // A task draws figures for up to 250 ms, then lets the browser paint and handle input (each
  // pause costs a frame: fewer, longer tasks finish sooner; bench/README.md).
  function drawNext() {
    const t0 = performance.now();
    while (queue.length && performance.now() - t0 < 250) draw(queue.shift());
    if (queue.length) setTimeout(drawNext, 0);
  }
  if ('IntersectionObserver' in window) {
    // A quarter of a screen ahead: a figure the reader scrolls to is drawn before it appears.
    const seen = new IntersectionObserver((entries) => entries.forEach((e) => {
      if (!e.isIntersecting) return;
      const k = queue.findIndex((f) => 'chart-' + f.id === e.target.id);
      if (k >= 0) draw(queue.splice(k, 1)[0]);
      seen.unobserve(e.target);
    }), { rootMargin: '25% 0px' });
    queue.forEach((f) => seen.observe(document.getElementById('chart-' + f.id)));
  }
  if (data.initial && designs[data.initial]) select(data.initial);
  firstScreen.forEach((id) => draw(onPage.find((f) => f.id === id)));
  if (!firstScreen.length) { state.visible_ms = performance.now(); drawNext(); }
  // One listener for every selectable row (the table of every evaluation has hundreds).
  document.addEventListener('click', (e) => { const tr = e.target.closest && e.target.closest('tr.pick'); if (tr) select(tr.dataset.design); });
  window.addEventListener('resize', () => Object.values(charts).forEach((c) => c.resize()));
  window.absorberReport = { charts, select, state, data };
})();
