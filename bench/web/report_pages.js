#!/usr/bin/env node
// The report pages' size and the time to open and draw them in headless Chromium:
//   node bench/web/report_pages.js NAME:DIR ...
// Each page loaded 5 times from file:// (a fresh tab each time); the time is from navigation start
// to the last figure's 'finished' event (report.js records it), median of 5. A benchmark, not a
// test: bench/README.md keeps the numbers.
'use strict';
const fs = require('fs');
const path = require('path');
const { launch } = require('../../tests/browser/browser.js');

(async () => {
  const browser = await launch();
  console.log('| page | size [MB] | figures | open + draw [ms, median of 5] | slowest of 5 [ms] | of which before the first figure (HTML, library, data parsed) [ms] |');
  console.log('|---|---|---|---|---|---|');
  for (const arg of process.argv.slice(2)) {
    const [name, dir] = [arg.slice(0, arg.indexOf(':')), arg.slice(arg.indexOf(':') + 1)];
    const file = path.resolve(dir, 'report.html');
    const times = [], starts = [];
    let figures = 0;
    for (let k = 0; k < 5; ++k) {
      const page = await browser.newPage();
      await page.setViewport({ width: 1280, height: 900 });
      await page.goto('file://' + file, { waitUntil: 'load' });
      await page.waitForFunction('window.absorberReport && window.absorberReport.state.drawn_ms !== undefined', { timeout: 60000 });
      times.push(await page.evaluate('window.absorberReport.state.drawn_ms'));
      starts.push(await page.evaluate('window.absorberReport.state.start_ms'));
      figures = await page.evaluate('window.absorberReport.data.figures.length');
      await page.close();
    }
    times.sort((a, b) => a - b);
    starts.sort((a, b) => a - b);
    console.log(`| ${name} | ${(fs.statSync(file).size / 1e6).toFixed(2)} | ${figures} | ${times[2].toFixed(0)} | ${times[4].toFixed(0)} | ${starts[2].toFixed(0)} |`);
  }
  await browser.close();
})().catch((e) => { console.error(e); process.exit(1); });
