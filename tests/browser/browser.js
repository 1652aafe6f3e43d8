// Headless Debian Chromium driven by puppeteer-core, as the report tests and benchmarks use it:
// the system browser (no download), no network, no background traffic, a fresh profile.
'use strict';
const fs = require('fs');
const os = require('os');
const path = require('path');
const puppeteer = require('puppeteer-core');

const FLAGS = ['--headless', '--no-sandbox', '--disable-gpu', '--disable-quic', '--no-first-run',
  '--disable-background-networking', '--disable-component-update', '--disable-sync'];

async function launch(executable) {
  const profile = fs.mkdtempSync(path.join(os.tmpdir(), 'absorber-chromium-'));
  const browser = await puppeteer.launch({
    executablePath: executable || process.env.CHROMIUM || '/usr/bin/chromium',
    headless: true,
    args: [...FLAGS, `--user-data-dir=${profile}`],
  });
  const close = browser.close.bind(browser);
  browser.close = async () => {
    await close();
    fs.rmSync(profile, { recursive: true, force: true });
  };
  return browser;
}

module.exports = { launch, FLAGS };
