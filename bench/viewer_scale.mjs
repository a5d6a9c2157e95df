// The viewer at scale (run by hand: node bench/viewer_scale.mjs BUILD/conformod MESH_DIR OUT_DIR; needs viewer/'s
// node_modules and Chromium). Prints one JSON object: `view` on a ~1M-vertex surface (seconds, page bytes), the page in
// headless Chromium (load to first frame, in-page hover work per move: ray cast on the display mesh + exact nearest
// vertex), and `serve` recomputation round trips on a 17K-vertex scan.
import { spawn, spawnSync } from 'node:child_process';
import { mkdirSync, statSync } from 'node:fs';
import { join } from 'node:path';
import { pathToFileURL } from 'node:url';
import { launch, openViewer } from '../viewer/test/browser.mjs';

const [cli, meshDir, out] = process.argv.slice(2);
mkdirSync(out, { recursive: true });
const run = (...args) => {
  const t0 = performance.now();
  const r = spawnSync(cli, args, { encoding: 'utf8', maxBuffer: 1 << 26 });
  if (r.status !== 0) throw new Error(`${args.join(' ')}: ${r.stderr}`);
  return { seconds: (performance.now() - t0) / 1000, stdout: r.stdout };
};
const median = (xs) => xs.slice().sort((a, b) => a - b)[Math.floor(xs.length / 2)];

const coarse = join(out, 'bent65.obj'), big = join(out, 'bent_1m.obj'), html = join(out, 'bent_1m.html');
run('generate', 'bent-rectangle', coarse, '-n', '64', '--width', '1', '--height', '1');
run('generate', 'subdivide', big, '--input', coarse, '--times', '4');
const view = run('view', big, '--html', html);
const result = { view_s: view.seconds, page_bytes: statSync(html).size };

const browser = await launch();
try {
  const t0 = performance.now();
  const { page } = await openViewer(browser, pathToFileURL(html).href);
  result.load_to_first_frame_s = (performance.now() - t0) / 1000;
  result.display_note = await page.$eval('#display-note', (e) => e.textContent);
  const hover = [];
  for (let i = 0; i < 7; ++i) {
    const id = 300000 + 50000 * i;
    const p = await page.evaluate((v) => window.conformod.surfacePoint(v), id);
    await page.mouse.move(p.x, p.y);
    await page.waitForFunction((v) => document.querySelector('#hover').textContent.startsWith(`vertex ${v}\n`), { timeout: 60000 }, id);
    hover.push(await page.evaluate(() => window.conformod.lastHoverMs()));
  }
  result.hover_ms = { median: median(hover), max: Math.max(...hover) };
  result.js_heap_mb = await page.evaluate(() => (performance.memory ? performance.memory.usedJSHeapSize / 1e6 : null));
} finally {
  await browser.close();
}

const scan = join(meshDir, 'disk_face_bff.obj');
const corners = JSON.parse(run('module', scan, '--json').stdout).corners;
const server = spawn(cli, ['serve', scan, '--port', '0'], { stdio: ['ignore', 'pipe', 'inherit'] });
const port = await new Promise((resolve) => {
  let text = '';
  server.stdout.on('data', (d) => { text += d; const m = text.match(/127\.0\.0\.1:(\d+)/); if (m) resolve(m[1]); });
});
const trips = [];
for (let i = 0; i < 7; ++i) {
  const t0 = performance.now();
  const res = await fetch(`http://127.0.0.1:${port}/api/module`, { method: 'POST', headers: { 'Content-Type': 'application/json' },
                                                                  body: JSON.stringify({ corners: [corners[1], corners[2], corners[3], corners[0]] }) });
  await res.json();
  trips.push((performance.now() - t0) / 1000);
}
server.kill('SIGINT');
result.serve_17k_round_trip_s = { median: median(trips), min: Math.min(...trips) };
console.log(JSON.stringify(result, null, 2));
