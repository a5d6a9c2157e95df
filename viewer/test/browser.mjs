// Headless Debian Chromium driven by puppeteer-core: the launch options this machine needs, shared by the
// browser tests and scripts/gallery.sh (viewer/test/screenshot.mjs).
import puppeteer from 'puppeteer-core';
import { existsSync, mkdtempSync, rmSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';

export const chromiumPath = process.env.CONFORMOD_CHROMIUM || '/usr/bin/chromium';
export const haveChromium = () => existsSync(chromiumPath);

export async function launch({ width = 1000, height = 600 } = {}) {
  const profile = mkdtempSync(join(tmpdir(), 'conformod-chromium-'));
  const browser = await puppeteer.launch({
    executablePath: chromiumPath,
    headless: true,
    userDataDir: profile,
    args: ['--no-sandbox', '--disable-gpu', '--disable-background-networking', '--disable-component-update',
           '--disable-sync', '--no-first-run', '--disable-quic', '--enable-unsafe-swiftshader', '--use-angle=swiftshader',
           `--window-size=${width},${height}`],
    defaultViewport: { width, height },
  });
  const close = browser.close.bind(browser);
  browser.close = async () => { await close(); rmSync(profile, { recursive: true, force: true }); };
  return browser;
}

/// Opens a page and waits for the viewer to be ready and to have drawn a frame; collects console errors and
/// every request that is not the page itself (file:// or the server it came from).
export async function openViewer(browser, url) {
  const page = await browser.newPage();
  const errors = [], requests = [];
  page.on('console', (m) => { if (m.type() === 'error') errors.push(m.text()); });
  page.on('pageerror', (e) => errors.push(String(e)));
  page.on('request', (r) => requests.push(r.url()));
  await page.goto(url, { waitUntil: 'load' });
  await page.waitForFunction(() => window.conformod && window.conformod.ready, { timeout: 20000 });
  await page.evaluate(() => new Promise((r) => requestAnimationFrame(() => requestAnimationFrame(r))));
  return { page, errors, requests };
}
