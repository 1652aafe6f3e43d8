#!/usr/bin/env node
// The report pages in a real browser (headless Debian Chromium through puppeteer-core):
//   node check_pages.js SHOTS_DIR KIND:RUN_DIR ...      KIND: opt, sim, compare, landscape
// For each page: it opens from file:// with every other request refused (no network), no console
// error and no uncaught exception, every figure drawn (its canvas has non-background pixels);
// the summary card shows the run's own numbers (read here from its JSON, the reference); on an
// absorber-opt page a real mouse click on a front member selects that design and changes the
// response figure's pixels and its purple series to the member's precomputed response, a click on
// a row of the designs to compare does the same and fills the panel with that design's numbers and
// build sheet (against evaluations.csv) beside the optimum's (against optimum.json), and a click on
// a best so far of the swarm's history selects its design; on a multi-objective page (a front of at
// least 3 members) a click on each member besides the knee selects it, changes the response figure
// to its response and fills the panel with its numbers, checked against pareto.csv; on the
// landscape page a click on a cell fills the design panel with the cell's variables and t_a. A
// 1280 px screenshot of each page is kept in SHOTS_DIR. Exit status 1 on any problem, each one printed.
'use strict';
const fs = require('fs');
const path = require('path');
const { launch } = require('./browser.js');

const problems = [];
const fail = (page, what) => problems.push(`${page}: ${what}`);
// printf's %.4g, as the pages print (C's rule: fixed below 1e4 and at or above 1e-4).
const g4 = (v) => { const e = Math.floor(Math.log10(Math.abs(v))); return e < -4 || e >= 4 ? v.toExponential(3).replace(/\.?0+e/, 'e').replace(/e([+-])(\d)$/, 'e$10$2') : String(Number(v.toPrecision(4))); };

async function figureInk(page, id) {
  // The share of the chart's canvas pixels that differ from white (0: nothing drawn).
  return page.evaluate((id) => {
    const c = document.querySelector('#chart-' + id + ' canvas');
    if (!c || !c.width || !c.height) return 0;
    const ctx = c.getContext('2d');
    const d = ctx.getImageData(0, 0, c.width, c.height).data;
    let ink = 0;
    for (let i = 0; i < d.length; i += 4) if (d[i + 3] > 0 && (d[i] < 245 || d[i + 1] < 245 || d[i + 2] < 245)) ++ink;
    return ink / (d.length / 4);
  }, id);
}

async function canvasHash(page, id) {
  return page.evaluate((id) => {
    const c = document.querySelector('#chart-' + id + ' canvas');
    const s = c.toDataURL();
    let h = 0;
    for (let i = 0; i < s.length; ++i) h = (h * 31 + s.charCodeAt(i)) | 0;
    return h;
  }, id);
}

// After a click: its handler ran in the input event (select() is synchronous) and ECharts paints
// on the next animation frame; two frames later the panel and the canvases show it (no fixed wait).
async function settle(page) {
  await page.evaluate(() => new Promise((ok) => requestAnimationFrame(() => requestAnimationFrame(ok))));
}

async function clickPoint(page, figure, seriesName, value) {
  const xy = await page.evaluate((figure, seriesName, value) => {
    const r = window.absorberReport;
    const spec = r.data.figures.find((f) => f.id === figure);
    const k = spec.series ? spec.series.findIndex((s) => s.name === seriesName) : 0;  // a heat map: its one grid series
    const px = r.charts[figure].convertToPixel({ seriesIndex: k }, value);
    const el = document.getElementById('chart-' + figure);
    el.scrollIntoView({ block: 'center' });  // a click lands only inside the viewport
    const box = el.getBoundingClientRect();
    return [box.left + px[0], box.top + px[1]];
  }, figure, seriesName, value);
  await page.mouse.move(xy[0], xy[1]);
  await page.mouse.click(xy[0], xy[1]);
  await settle(page);
}

async function checkOptimisation(page, name, dir) {
  const o = JSON.parse(fs.readFileSync(path.join(dir, 'optimum.json'), 'utf8'));
  const card = await page.$eval('#card-ta b', (e) => e.textContent);
  const ta = o.optimum.attenuation_time_s;
  const expect = (o.optimum.censored ? '> ' : '') + g4(ta) + ' s';
  if (card !== expect) fail(name, `the summary card shows t_a "${card}", optimum.json says "${expect}"`);
  // The bare arm's t_a: optimum.json's /bare_arm, or /uncontrolled in older files.
  const bare = o.bare_arm || o.uncontrolled;
  const bareCard = await page.$eval('#card-bare b', (e) => e.textContent);
  const bareWant = (bare.censored ? '> ' : '') + g4(bare.attenuation_time_s) + ' s';
  if (bareCard !== bareWant) fail(name, `the summary card shows the bare arm's t_a "${bareCard}", optimum.json says "${bareWant}"`);
  if (o.benefit && o.benefit.message && !(await page.$eval('#summary', (e) => e.textContent)).includes(o.benefit.message))
    fail(name, 'the summary card lacks /benefit/message');
  const vars = o.variables || ['m3_kg', 'c2_N_m_s_per_rad', 'rc3_m', 'r_m'];
  const cardText = await page.$eval('#summary', (e) => e.textContent);
  for (const v of vars) {
    const want = String(Number(o.optimum.design[v].toPrecision(5)));
    if (!cardText.includes(v) || !cardText.includes(want)) fail(name, `the summary card lacks ${v} = ${want}`);
  }
  if (o.multi_objective) return checkMultiObjectiveFront(page, name, dir);
  // A front member other than the one selected, with a precomputed response, the one farthest
  // (on screen) from every other point drawn over the grey cloud, so that the click cannot land
  // on a neighbour (at least 10 px: the largest marker's half-width is 9).
  const target = (await frontTargets(page)).sort((a, b) => b.gap - a.gap)[0];
  if (!target) return fail(name, 'no front member apart from the selected one (10 px) has a precomputed response');
  await clickFrontMember(page, name, target);
  await checkAlternative(page, name, dir, o);
  await checkHistory(page, name);
}

// Every front member with a precomputed response, other than the one selected, that stands at
// least 10 px (on screen) from every other point drawn over the grey cloud, so that a click cannot
// land on a neighbour (the largest marker's half-width is 9): {figure, point, gap}.
async function frontTargets(page) {
  return page.evaluate(() => {
    const r = window.absorberReport;
    const out = [];
    for (const f of r.data.figures) {
      const k = f.series ? f.series.findIndex((x) => x.name === 'front') : -1;
      if (k < 0) continue;
      const px = (p, i) => r.charts[f.id].convertToPixel({ seriesIndex: i }, p.slice(0, 2));
      const others = [];
      f.series.forEach((s, i) => { if (s.name !== 'evaluated designs') s.data.forEach((p) => others.push({ id: p[2], at: px(p, i) })); });
      for (const m of f.series[k].data) {
        if (m[2] === r.state.selected || !r.data.designs[m[2]] || !r.data.designs[m[2]].response) continue;
        const at = px(m, k);
        const gap = Math.min(...others.filter((o) => o.id !== m[2]).map((o) => Math.hypot(o.at[0] - at[0], o.at[1] - at[1])));
        if (gap > 10) out.push({ figure: f.id, point: m, gap });
      }
    }
    return out;
  });
}

// A real click on a front member: it is selected, the response figure's pixels change and its
// purple series is the member's precomputed response, the panel names the member. The panel's
// numbers (column "this design") are returned.
async function clickFrontMember(page, name, target) {
  const before = await canvasHash(page, 'response');
  await clickPoint(page, target.figure, 'front', target.point.slice(0, 2));
  const after = await page.evaluate(() => {
    const r = window.absorberReport;
    const spec = r.data.figures.find((f) => f.id === 'response');
    const k = spec.series.findIndex((s) => s.role === 'selected-response');
    return { selected: r.state.selected, shown: r.charts.response.getOption().series[k].data.length,
      want: r.data.designs[r.state.selected] && r.data.designs[r.state.selected].response ? r.data.designs[r.state.selected].response.length : -1,
      panel: document.getElementById('selected-design').textContent };
  });
  if (after.selected !== target.point[2]) fail(name, `a click on front member ${target.point[2]} selected ${after.selected}`);
  if (after.shown === 0 || after.shown !== after.want) fail(name, `the response figure shows ${after.shown} points of the selected design, its response has ${after.want}`);
  if ((await canvasHash(page, 'response')) === before) fail(name, `the response figure did not change after a click on front member ${target.point[2]}`);
  if (!after.panel.includes('evaluation ' + target.point[2].slice(1))) fail(name, 'the design panel does not name the clicked evaluation');
  return panelValues(page, 'selected-numbers', 0);
}

// A multi-objective page: its front (the archive) has at least 3 members; a click on each member
// other than the knee (the design the page opens on) selects it, redraws the response figure with
// its response, and fills the panel with its variables and results, checked against pareto.csv
// (the search's own record of the archive) to the printed precision.
async function checkMultiObjectiveFront(page, name, dir) {
  const [head, ...lines] = fs.readFileSync(path.join(dir, 'pareto.csv'), 'utf8').trim().split('\n');
  const cols = head.split(',');
  const rows = lines.map((l) => { const v = l.split(','); const r = {}; cols.forEach((c, i) => { r[c] = v[i]; }); return r; });
  if (rows.length < 3) return fail(name, `the multi-objective front has ${rows.length} members; this check needs at least 3`);
  const targets = await frontTargets(page);
  // Every member but the knee, each with its response and far enough from the others to be clicked.
  const knee = rows.find((r) => r.knee === '1');
  if (targets.length !== rows.length - 1) fail(name, `${targets.length} front members can be clicked (apart by 10 px, with a response), pareto.csv has ${rows.length} with the knee`);
  let clicked = 0;
  for (const t of targets) {
    const row = rows.find((r) => 'e' + r.evaluation === t.point[2]);
    if (!row) { fail(name, `front member ${t.point[2]} is not in pareto.csv`); continue; }
    if (knee && row === knee) fail(name, `the knee ${t.point[2]} is not the design the page opens on`);
    const shown = await clickFrontMember(page, name, t);
    ++clicked;
    for (const c of ['m3_kg', 'c2_N_m_s_per_rad', 'rc3_m', 'r_m', 'attenuation_time_s', 'residual_deflection_m'])
      if (!shown || !near(shown[c], Number(row[c]))) fail(name, `the panel of front member ${t.point[2]} shows ${c} = ${shown && shown[c]}, pareto.csv says ${row[c]}`);
  }
  if (clicked < 2) fail(name, `${clicked} front members clicked; the multi-objective check needs 2 besides the knee`);
}

// evaluations.csv as rows of strings by column name (the reference for the design panel).
function readEvaluations(dir) {
  const [head, ...lines] = fs.readFileSync(path.join(dir, 'evaluations.csv'), 'utf8').trim().split('\n');
  const names = head.split(',');
  return lines.map((l) => { const v = l.split(','); const r = {}; names.forEach((n, i) => { r[n] = v[i]; }); return r; });
}
// A panel's number (printed to 5 digits, "> x (censored)" allowed) against a file's value:
// equal within the printed precision (half a unit of the 5th digit, 5e-5 relative).
const near = (text, want, rel = 6e-5) => { const v = parseFloat(String(text).replace(/^> /, '')); return isFinite(v) && Math.abs(v - want) <= rel * Math.abs(want) + 1e-300; };
async function panelValues(page, table, column) {
  return page.evaluate((table, column) => {
    const t = document.getElementById(table);
    if (!t) return null;
    const out = {};
    t.querySelectorAll('tr').forEach((tr) => { const th = tr.querySelector('th'), td = tr.querySelectorAll('td')[column]; if (th && td) out[th.textContent] = td.textContent; });
    return out;
  }, table, column);
}

// A real click on a row of the designs to compare: the response figure draws that design's
// precomputed response, the panel shows its numbers and its build sheet (checked against
// evaluations.csv, the search's own record of the design) beside the optimum's (optimum.json).
async function checkAlternative(page, name, dir, o) {
  const rows = await page.$$('#alternatives tr.pick');
  if (!rows.length) return fail(name, 'no table of designs to compare with the optimum');
  const row = rows[rows.length - 1];  // the last: the farthest down the ranking from the knee
  const id = await row.evaluate((tr) => tr.dataset.design);
  const before = await canvasHash(page, 'response');
  await row.evaluate((tr) => tr.scrollIntoView({ block: 'center' }));
  await row.click();
  await settle(page);
  const shown = await page.evaluate(() => {
    const r = window.absorberReport;
    const k = r.data.figures.find((f) => f.id === 'response').series.findIndex((s) => s.role === 'selected-response');
    const d = r.data.designs[r.state.selected];
    return { selected: r.state.selected, points: r.charts.response.getOption().series[k].data.length, want: d && d.response ? d.response.length : -1 };
  });
  if (shown.selected !== id) return fail(name, `a click on the row of ${id} selected ${shown.selected}`);
  if (!(shown.points > 0) || shown.points !== shown.want) fail(name, `the response figure shows ${shown.points} points of ${id}, its precomputed response has ${shown.want}`);
  if ((await canvasHash(page, 'response')) === before) fail(name, `the response figure did not change after a click on the row of ${id}`);
  const ev = readEvaluations(dir).find((r) => r.index === id.slice(1));
  const numbers = await panelValues(page, 'selected-numbers', 0);
  const sheet = await panelValues(page, 'selected-sheet', 0);
  const optSheet = await panelValues(page, 'selected-sheet', 1);
  if (!ev || !numbers || !sheet || !optSheet) return fail(name, `the panel of ${id} lacks its numbers, its build sheet or the optimum's beside it`);
  for (const c of ['attenuation_time_s', 'residual_deflection_m', 'm3_kg', 'rc3_m'])
    if (!near(numbers[c], Number(ev[c]))) fail(name, `the panel shows ${c} = ${numbers[c]} for ${id}, evaluations.csv says ${ev[c]}`);
  // The rod's build sheet from its variables (rod-2to1: the rod is 2 rc3 long, its mass m3, mounted
  // at r, damped by c2) and its largest swing, which the page's own run of the design repeats:
  // the same swing as the search's run to the integration tolerance (1e-3 relative, generous).
  const want = { rod_mass_kg: Number(ev.m3_kg), rod_length_m: 2 * Number(ev.rc3_m), mounting_point_m: Number(ev.r_m), c2_N_m_s_per_rad: Number(ev.c2_N_m_s_per_rad) };
  for (const [k, v] of Object.entries(want)) if (!near(sheet[k], v)) fail(name, `the build sheet of ${id} shows ${k} = ${sheet[k]}, evaluations.csv gives ${v}`);
  if (!near(sheet.largest_swing_rad, Number(ev.max_abs_beta_rad), 1e-3)) fail(name, `the build sheet of ${id} shows largest_swing_rad = ${sheet.largest_swing_rad}, evaluations.csv's max_abs_beta_rad is ${ev.max_abs_beta_rad}`);
  // Beside it the optimum's build sheet, as optimum.json has it.
  for (const [k, v] of Object.entries(o.optimum.build_sheet || {}))
    if (typeof v === 'number' && !near(optSheet[k], v)) fail(name, `the optimum's build sheet beside ${id} shows ${k} = ${optSheet[k]}, optimum.json says ${v}`);
}

// A real click on a best-so-far point of the swarm's history selects that design.
async function checkHistory(page, name) {
  const target = await page.evaluate(() => {
    const r = window.absorberReport;
    const f = r.data.figures.find((x) => x.id === 'pso');
    const s = f && f.series.find((x) => x.name === 'best so far');
    const linked = s ? s.data.filter((p) => p[2] && r.data.designs[p[2]] && r.data.designs[p[2]].response) : [];
    return linked.find((p) => p[2] !== r.state.selected) || linked[0] || null;
  });
  if (!target) return fail(name, 'no best so far of the swarm\'s history carries a design with a precomputed response');
  await clickPoint(page, 'pso', 'best so far', target.slice(0, 2));
  const got = await page.evaluate(() => ({ selected: window.absorberReport.state.selected, panel: document.getElementById('selected-design').textContent }));
  if (got.selected !== target[2]) fail(name, `a click on the history's best so far at iteration ${target[0]} (${target[2]}) selected ${got.selected}`);
  if (!got.panel.includes('Build sheet')) fail(name, `the panel of the history's ${target[2]} has no build sheet`);
}

async function checkSimulation(page, name, dir) {
  const s = JSON.parse(fs.readFileSync(path.join(dir, 'summary.json'), 'utf8'));
  const card = await page.$eval('#card-ta b', (e) => e.textContent);
  const expect = s.ever_above_threshold === false ? '0 s' : (s.censored ? '> ' : '') + g4(s.attenuation_time_s) + ' s';
  if (card !== expect) fail(name, `the summary card shows t_a "${card}", summary.json says "${expect}"`);
}

async function checkComparison(page, name, dir) {
  const c = JSON.parse(fs.readFileSync(path.join(dir, 'comparison.json'), 'utf8'));
  const text = await page.$eval('#summary', (e) => e.textContent);
  for (const f of c.families) {
    if (f.optimum.attenuation_time_s === undefined) continue;
    const want = Number(f.optimum.attenuation_time_s.toPrecision(3)).toString();
    if (!text.includes(want)) fail(name, `the summary card lacks ${f.family}'s t_a ${want}`);
  }
  if (c.bare_arm && !text.includes(Number(c.bare_arm.attenuation_time_s.toPrecision(3)).toString()))
    fail(name, `the summary card lacks the bare arm's t_a ${c.bare_arm.attenuation_time_s}`);
  if (c.options.pso_iterations !== undefined && !text.includes('QUICK STUDY') && !text.includes('PSO iterations'))
    fail(name, 'a study with fewer PSO iterations is not labelled');
  const tables = await page.$$eval('table', (t) => t.length);
  if (tables < 4) fail(name, `${tables} HTML tables, expected the optima and the three sweeps`);
  if ((await page.$$('pre')).length) fail(name, 'a <pre> block where a table belongs');
}

async function checkLandscape(page, name, dir) {
  const l = JSON.parse(fs.readFileSync(path.join(dir, 'landscape.json'), 'utf8'));
  const text = await page.$eval('#summary', (e) => e.textContent);
  const want = g4(l.local_robustness.center_attenuation_time_s) + ' s';
  if (!text.includes(want)) fail(name, `the summary card lacks the centre's t_a ${want}`);
  const cell = await page.evaluate(() => window.absorberReport.data.figures.find((f) => f.id === 'heat_ta').cells[0]);
  await clickPoint(page, 'heat_ta', 't_a', cell.slice(0, 2));
  const panel = await page.$eval('#selected-design', (e) => e.textContent);
  if (!panel.includes('attenuation_time_s')) fail(name, 'a click on a heat-map cell did not show its numbers');
  // The cell's variables and t_a against landscape.csv (row i * columns + j, blank lines between
  // gnuplot's blocks left out), to the printed precision (5 digits for variables, 4 for t_a).
  const [head, ...lines] = fs.readFileSync(path.join(dir, 'landscape.csv'), 'utf8').split('\n').filter((x) => x.trim());
  const cols = head.split(',');
  const nb = await page.evaluate(() => window.absorberReport.data.figures.find((f) => f.id === 'heat_ta').y.values.length);
  const row = lines[cell[0] * nb + cell[1]].split(',');
  const shown = await panelValues(page, 'selected-numbers', 0);
  for (const [k, rel] of [[cols[0], 6e-5], [cols[1], 6e-5], ['attenuation_time_s', 6e-4]]) {
    const want = Number(row[cols.indexOf(k)]);
    if (!shown || !near(shown[k], want, rel)) fail(name, `a click on cell (${cell[0]}, ${cell[1]}) shows ${k} = ${shown && shown[k]}, landscape.csv says ${want}`);
  }
  if ((await page.$$('pre')).length) fail(name, 'raw JSON in a <pre> block');
}

(async () => {
  const [shots, ...pages] = process.argv.slice(2);
  fs.mkdirSync(shots, { recursive: true });
  const browser = await launch();
  for (const arg of pages) {
    const [kind, dir] = [arg.slice(0, arg.indexOf(':')), arg.slice(arg.indexOf(':') + 1)];
    const name = `${kind} (${dir})`;
    const page = await browser.newPage();
    await page.setViewport({ width: 1280, height: 900 });
    const errors = [];
    page.on('console', (m) => { if (m.type() === 'error') errors.push(m.text()); });
    page.on('pageerror', (e) => errors.push(String(e)));
    await page.setRequestInterception(true);
    page.on('request', (r) => {
      if (r.url().startsWith('file://')) return r.continue();
      errors.push('a request left the page: ' + r.url());
      return r.abort();
    });
    const file = 'file://' + path.resolve(dir, 'report.html');
    await page.goto(file, { waitUntil: 'load' });
    const ids = await page.evaluate(() => (window.absorberReport ? window.absorberReport.data.figures.map((f) => f.id) : null));
    if (!ids) { fail(name, 'the page script did not run'); await page.close(); continue; }
    const domIds = await page.$$eval('figure', (fs) => fs.map((f) => f.id));
    if (JSON.stringify(domIds.slice().sort()) !== JSON.stringify(ids.slice().sort())) fail(name, `figures in the page ${domIds} and in its data ${ids} differ`);
    try {
      await page.waitForFunction((n) => Object.keys(window.absorberReport.state.drawn).length >= n, { timeout: 20000 }, ids.length);
    } catch (e) {
      fail(name, 'not every figure finished drawing: ' + ids.filter((i) => !Object.keys(page).includes(i)).join(', '));
    }
    for (const id of ids) {
      const ink = await figureInk(page, id);
      if (!(ink > 0.002)) fail(name, `figure ${id} is empty (${(100 * ink).toFixed(2)} % of its pixels drawn)`);
    }
    if (kind === 'opt') await checkOptimisation(page, name, dir);
    else if (kind === 'sim') await checkSimulation(page, name, dir);
    else if (kind === 'compare') await checkComparison(page, name, dir);
    else if (kind === 'landscape') await checkLandscape(page, name, dir);
    else fail(name, 'unknown kind ' + kind);
    for (const e of errors) fail(name, 'console: ' + e);
    const shot = path.join(shots, path.basename(dir) + '.png');
    await page.screenshot({ path: shot, fullPage: true, optimizeForSpeed: true });  // PNG, a faster zlib level
    console.log(`${name}: ${ids.length} figures drawn; screenshot ${shot}`);
    await page.close();
  }
  await browser.close();
  for (const p of problems) console.log('PROBLEM: ' + p);
  process.exit(problems.length ? 1 : 0);
})().catch((e) => { console.error(e); process.exit(1); });
