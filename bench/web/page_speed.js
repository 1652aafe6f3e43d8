#!/usr/bin/env node
// Where a report page's time goes, and how long it takes to open and draw, in headless Chromium:
//   node bench/web/page_speed.js [--runs N] [--trace FILE] NAME:DIR ...
// Each page is loaded N times (default 7) from file://, a fresh tab each time, at 1280 x 900. Per
// load, from report.js's own marks (performance.now(), from navigation start):
//   library  the chart library parsed and run (the HTML before it parsed too)
//   data     the page's inline JSON parsed
//   visible  every figure in the first screen drawn (its 'finished' event)
//   all      every figure drawn (the page draws the rest after the first screen, without scrolling)
// and the CPU time the load cost Chromium (utime + stime from /proc of the renderer processes, and
// of every Chromium process, from the navigation until every figure is drawn): wall time alone
// measures the other builds sharing the machine as much as the page. Medians (and the slowest) of
// N; the load average before and after each page. With --trace, one more load of the first page is
// recorded as a DevTools performance trace (FILE, for chrome://tracing or the DevTools panel) and
// its main-thread CPU time summarised by event. A benchmark, not a test: bench/README.md keeps numbers.
'use strict';
const fs = require('fs');
const path = require('path');
const { launch } = require('../../tests/browser/browser.js');

const TICK_MS = 1000 / 100;  // /proc's clock ticks (USER_HZ = 100 on Linux)

// CPU time [ms] of the browser's process tree: its renderers' and everything's.
function chromiumCpu(rootPid) {
  const kids = new Map();
  for (const e of fs.readdirSync('/proc')) {
    if (!/^\d+$/.test(e)) continue;
    try {
      const st = fs.readFileSync(`/proc/${e}/stat`, 'utf8');
      const f = st.slice(st.lastIndexOf(')') + 2).split(' ');
      kids.set(Number(e), { ppid: Number(f[1]), cpu: (Number(f[11]) + Number(f[12])) * TICK_MS });
    } catch (_) { /* gone */ }
  }
  let all = 0, renderer = 0;
  const walk = (pid) => {
    const p = kids.get(pid);
    if (!p) return;
    all += p.cpu;
    let cmd = '';
    try { cmd = fs.readFileSync(`/proc/${pid}/cmdline`, 'utf8'); } catch (_) { /* gone */ }
    if (cmd.includes('--type=renderer')) renderer += p.cpu;
    for (const [k, q] of kids) if (q.ppid === pid) walk(k);
  };
  walk(rootPid);
  return { all, renderer };
}

const loadavg = () => fs.readFileSync('/proc/loadavg', 'utf8').split(' ').slice(0, 3).join(' ');
const median = (a) => { const s = a.slice().sort((x, y) => x - y); const n = s.length; return n % 2 ? s[(n - 1) / 2] : (s[n / 2 - 1] + s[n / 2]) / 2; };
const ms = (v) => (v === undefined || !isFinite(v) ? '-' : v.toFixed(0));

// The page's parts: the chart library, the inline JSON, the rest (HTML, style, report.js).
function parts(file) {
  const html = fs.readFileSync(file, 'utf8');
  let data = 0;
  for (let at = html.indexOf('<script type="application/json"'); at >= 0; at = html.indexOf('<script type="application/json"', at + 1)) data += html.indexOf('</script>', at) - at;
  let lib = 0;  // the library: the largest <script> that is not JSON
  for (let at = html.indexOf('<script>'); at >= 0; at = html.indexOf('<script>', at + 1)) lib = Math.max(lib, html.indexOf('</script>', at) - at);
  const total = Buffer.byteLength(html);
  return { total, lib, data, rest: total - lib - data };
}

async function oneLoad(browser, file) {
  const page = await browser.newPage();
  await page.setViewport({ width: 1280, height: 900 });
  const cpu0 = chromiumCpu(browser.process().pid);
  await page.goto('file://' + file, { waitUntil: 'load' });
  await page.waitForFunction('window.absorberReport && window.absorberReport.state.drawn_ms !== undefined', { timeout: 120000, polling: 50 });
  const cpu1 = chromiumCpu(browser.process().pid);
  const m = await page.evaluate(() => {
    const s = window.absorberReport.state;
    return { library: s.start_ms, data: s.data_ms, visible: s.visible_ms, all: s.drawn_ms, figures: window.absorberReport.data.figures.length,
      charts: s.chart_ms || {} };
  });
  await page.close();
  return Object.assign(m, { cpu_renderer: cpu1.renderer - cpu0.renderer, cpu_all: cpu1.all - cpu0.all });
}

// The DevTools trace of one load, its renderer main thread's time by top-level event name.
async function trace(browser, file, out) {
  const page = await browser.newPage();
  await page.setViewport({ width: 1280, height: 900 });
  await page.tracing.start({ path: out, categories: ['devtools.timeline', 'disabled-by-default-devtools.timeline', 'v8.execute', 'blink.user_timing'] });
  await page.goto('file://' + file, { waitUntil: 'load' });
  await page.waitForFunction('window.absorberReport && window.absorberReport.state.drawn_ms !== undefined', { timeout: 120000, polling: 50 });
  await page.tracing.stop();
  await page.close();
  const events = JSON.parse(fs.readFileSync(out, 'utf8')).traceEvents;
  // The page's renderer: the process that parsed the most HTML (about:blank's parses little).
  const parsed = new Map();
  for (const e of events) if (e.name === 'ParseHTML' && e.ph === 'X') parsed.set(e.pid, (parsed.get(e.pid) || 0) + e.dur);
  if (!parsed.size) return;
  const pid = [...parsed].sort((a, b) => b[1] - a[1])[0][0];
  const main = { pid, tid: pid };  // a renderer's main thread has its process's id
  const mine = events.filter((e) => e.pid === main.pid && e.tid === main.tid && e.ph === 'X' && e.dur !== undefined).sort((a, b) => a.ts - b.ts || b.dur - a.dur);
  // CPU time (tdur; wall where a trace event has none) inside each event, less the events it
  // contains (self time), by name.
  const cpu = (e) => (e.tdur !== undefined ? e.tdur : e.dur);
  const self = new Map(), stack = [];
  for (const e of mine) {
    while (stack.length && stack[stack.length - 1].ts + stack[stack.length - 1].dur <= e.ts) stack.pop();
    if (stack.length) self.set(stack[stack.length - 1].name, (self.get(stack[stack.length - 1].name) || 0) - cpu(e));
    self.set(e.name, (self.get(e.name) || 0) + cpu(e));
    stack.push(e);
  }
  const rows = [...self.entries()].filter(([, v]) => v > 5000).sort((a, b) => b[1] - a[1]).slice(0, 14);
  console.log(`\nTrace of one load (${out}), the renderer's main thread, CPU self time by event (over 5 ms):\n`);
  console.log('| event | CPU self time [ms] |\n|---|---|');
  for (const [n, v] of rows) console.log(`| ${n} | ${(v / 1000).toFixed(0)} |`);
}

(async () => {
  const args = process.argv.slice(2);
  let runs = 7, traceFile = null;
  const pages = [];
  for (let i = 0; i < args.length; ++i) {
    if (args[i] === '--runs') runs = Number(args[++i]);
    else if (args[i] === '--trace') traceFile = path.resolve(args[++i]);
    else pages.push(args[i]);
  }
  const browser = await launch();
  console.log(`| page | size [MB] (library, data, HTML) | figures | library [ms] | data [ms] | first screen drawn [ms] | all drawn [ms] (slowest) | renderer CPU [ms] | Chromium CPU [ms] | load average before / after |`);
  console.log('|---|---|---|---|---|---|---|---|---|---|');
  const perChart = {};
  for (const arg of pages) {
    const [name, dir] = [arg.slice(0, arg.indexOf(':')), arg.slice(arg.indexOf(':') + 1)];
    const file = path.resolve(dir, 'report.html');
    const sz = parts(file);
    const before = loadavg();
    await oneLoad(browser, file);  // a first load not counted: the file in the page cache, the renderer warm
    const r = [];
    for (let k = 0; k < runs; ++k) r.push(await oneLoad(browser, file));
    const after = loadavg();
    const med = (key) => median(r.map((x) => x[key]).filter((v) => v !== undefined));
    const mb = (b) => (b / 1e6).toFixed(2);
    console.log(`| ${name} | ${mb(sz.total)} (${mb(sz.lib)}, ${mb(sz.data)}, ${mb(sz.rest)}) | ${r[0].figures} | ${ms(med('library'))} | ${ms(med('data'))} | ${ms(med('visible'))} | ` +
      `${ms(med('all'))} (${ms(Math.max(...r.map((x) => x.all)))}) | ${ms(med('cpu_renderer'))} | ${ms(med('cpu_all'))} | ${before} / ${after} |`);
    perChart[name] = {};
    for (const id of Object.keys(r[0].charts)) perChart[name][id] = median(r.map((x) => x.charts[id] || 0));
  }
  console.log('\nPer figure, median time to build and draw it (echarts.init + setOption) [ms]:\n');
  for (const [name, c] of Object.entries(perChart))
    console.log(`- ${name}: ` + Object.entries(c).map(([id, v]) => `${id} ${v.toFixed(0)}`).join(', '));
  if (traceFile) await trace(browser, path.resolve(pages[0].slice(pages[0].indexOf(':') + 1), 'report.html'), traceFile);
  await browser.close();
})().catch((e) => { console.error(e); process.exit(1); });
