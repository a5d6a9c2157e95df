// The viewer in a real browser (headless Debian Chromium + puppeteer-core), against the CLI it is built into.
// Env: CONFORMOD_CLI (the conformod executable), CONFORMOD_TEST_TMP (a scratch folder). Exit 77 (ctest: skipped)
// when Chromium is missing, except under CI=true, where that is a failure.
import test, { before, after } from 'node:test';
import assert from 'node:assert/strict';
import { spawn, spawnSync } from 'node:child_process';
import { mkdirSync } from 'node:fs';
import { connect } from 'node:net';
import { networkInterfaces } from 'node:os';
import { join } from 'node:path';
import { pathToFileURL } from 'node:url';
import { haveChromium, chromiumPath, launch, openViewer } from './browser.mjs';

const cli = process.env.CONFORMOD_CLI;
const tmp = process.env.CONFORMOD_TEST_TMP;
if (!cli || !tmp) throw new Error('set CONFORMOD_CLI and CONFORMOD_TEST_TMP');
if (!haveChromium()) {
  console.error(`no Chromium at ${chromiumPath} (scripts/install-deps.sh installs Debian's chromium)`);
  process.exit(process.env.CI === 'true' ? 1 : 77);
}
mkdirSync(tmp, { recursive: true });

function conformod(...args) {
  const r = spawnSync(cli, args, { encoding: 'utf8' });
  return { code: r.status, stdout: r.stdout, stderr: r.stderr };
}
function ok(...args) {
  const r = conformod(...args);
  assert.equal(r.code, 0, `conformod ${args.join(' ')}: ${r.stderr}`);
  return r.stdout;
}

const quad = join(tmp, 'viewer_rectangle.obj'), annulus = join(tmp, 'viewer_frustum.obj');
const domain = join(tmp, 'viewer_circle_domain.obj');
let browser;

before(async () => {
  ok('generate', 'rectangle', quad, '-n', '16', '--width', '1.5', '--height', '1');
  ok('generate', 'frustum', annulus);
  ok('generate', 'circle-domain', domain, '--holes', '0.3,0.2,0.2,-0.4,-0.1,0.15', '--max-edge', '0.08');
  browser = await launch();
});
after(async () => { await browser?.close(); });

const frames = (page) => page.evaluate(() => new Promise((r) => requestAnimationFrame(() => requestAnimationFrame(r))));

/// A point just inside the surface next to boundary vertex `id` (towards the screen position of `inner`).
async function nearBoundary(page, id, inner) {
  const [p, q] = await page.evaluate((a, b) => [window.conformod.surfacePoint(a), window.conformod.surfacePoint(b)], id, inner);
  const d = Math.hypot(q.x - p.x, q.y - p.y);
  return { x: p.x + ((q.x - p.x) / d) * 3, y: p.y + ((q.y - p.y) / d) * 3 };
}

/// Clicks the screen positions of the given vertices (input ids).
async function clickCorners(page, ids) {
  await page.click('#clear');
  for (const id of ids) {
    const at = await page.evaluate((v) => window.conformod.surfacePoint(v), id);
    await page.mouse.click(at.x, at.y);
  }
  await frames(page);
}

/// The share of the surface canvas's screenshot pixels meeting each condition (JavaScript in r, g, b, 0–255).
async function surfacePixelShares(page, conditions) {
  const box = await (await page.$('#surface canvas')).boundingBox();
  const png = await page.screenshot({ clip: box, encoding: 'base64' });
  return page.evaluate(async (b64, tests) => {
    const img = new Image();
    img.src = `data:image/png;base64,${b64}`;
    await img.decode();
    const c = Object.assign(document.createElement('canvas'), { width: img.width, height: img.height });
    const ctx = c.getContext('2d');
    ctx.drawImage(img, 0, 0);
    const px = ctx.getImageData(0, 0, img.width, img.height).data;
    const names = Object.keys(tests), checks = names.map((k) => new Function('r', 'g', 'b', `return ${tests[k]};`));
    const counts = names.map(() => 0);
    for (let i = 0; i < px.length; i += 4) checks.forEach((f, k) => { if (f(px[i], px[i + 1], px[i + 2])) ++counts[k]; });
    return Object.fromEntries(names.map((k, j) => [k, counts[j] / (px.length / 4)]));
  }, png, conditions);
}

const text = (page, selector) => page.$eval(selector, (e) => e.textContent);
// The CLI's line is `conformod: error: <file>: <what>`; the page shows <what> for the mesh it holds.
const cliError = (r) => r.stderr.trim().replace(/^conformod: error: /, '').replace(/^\S+\.(obj|off|ply|stl): /, '');

/// Boundary ids at 0, 1/5, 1/2 and 3/4 of the loop (cyclic), and a vertex in the middle of the surface.
async function cornerChoice(page) {
  const loop = (await page.evaluate(() => window.conformod.boundaryIds()))[0];
  const n = loop.length;
  return [loop[0], loop[Math.floor(n / 5)], loop[Math.floor(n / 2)], loop[Math.floor((3 * n) / 4)]];
}

test('the page loads from file:// with no console error and no network request; the canvas shows the surface', async () => {
  const html = join(tmp, 'viewer_rectangle.html');
  ok('view', quad, '--html', html);
  const url = pathToFileURL(html).href;
  const { page, errors, requests } = await openViewer(browser, url);
  assert.deepEqual(errors, []);
  assert.deepEqual(requests, [url]);
  const share = await surfacePixelShares(page, {
    surface: 'Math.abs(r - 0x20) + Math.abs(g - 0x24) + Math.abs(b - 0x28) > 24',
    light: 'r > 120 && g > 115 && b > 100 && Math.abs(r - b) < 50',  // checker colour A (cream), shaded
    blue: 'b > r + 50 && b > 70',                                     // checker colour B (blue), shaded
  });
  console.log('screenshot shares', share);
  assert.ok(share.surface > 0.15, `surface covers ${share.surface}`);
  assert.ok(share.light > 0.04 && share.blue > 0.04, `both checker colours: ${JSON.stringify(share)}`);

  // Hover: the id of a vertex under the cursor, and the linked marker on the planar image (and back).
  const id = 8 * 17 + 8;  // rectangle -n 16 --width 1.5: 17 x 12 grid vertices, row-major; vertex (8, 8), inside
  const at = await page.evaluate((v) => window.conformod.surfacePoint(v), id);
  await page.mouse.move(at.x, at.y);
  await frames(page);
  assert.match(await text(page, '#hover'), new RegExp(`^vertex ${id}\\n`));
  const marks = await page.evaluate(() => window.conformod.hoverMarks());
  const vuv = await page.evaluate((v) => window.conformod.vertexUv(v), id);
  assert.ok(marks.visible && Math.hypot(marks.plane[0] - vuv[0], marks.plane[1] - vuv[1]) < 1e-2, JSON.stringify([marks, vuv]));
  const onPlane = await page.evaluate((v) => window.conformod.planePoint(v), id);
  await page.mouse.move(onPlane.x, onPlane.y);
  await frames(page);
  assert.match(await text(page, '#hover'), new RegExp(`^vertex ${id}\\n`));

  // Corner picking: the same --corners string as the CLI, and the CLI's refusals word for word.
  const corners = await cornerChoice(page);
  await clickCorners(page, corners);
  const json = JSON.parse(ok('module', quad, '--corners', corners.join(','), '--json'));
  assert.equal(await text(page, '#corners-arg'), `--corners ${json.corners.join(',')}`);
  for (const bad of [[corners[0], corners[2], corners[1], corners[3]], [corners[0], corners[1], corners[1], corners[3]]]) {
    await clickCorners(page, bad);
    const r = conformod('module', quad, '--corners', bad.join(','));
    assert.equal(r.code, 4);
    assert.equal(await text(page, '#message'), cliError(r));
    assert.equal(await text(page, '#corners-arg'), '');
  }
  await page.click('#undo');
  assert.match(await text(page, '#picks'), /^p1 = \d+ {2}p2 = \d+ {2}p3 = \d+$/);
  await page.close();
});

test('a clustered display mesh (--display-triangles) keeps hover ids and corners exact', async () => {
  const html = join(tmp, 'viewer_rectangle_clustered.html');
  const fine = join(tmp, 'viewer_rectangle_fine.obj');
  ok('generate', 'rectangle', fine, '-n', '40', '--width', '1.5', '--height', '1');
  ok('view', fine, '--html', html, '--display-triangles', '300');
  const { page, errors } = await openViewer(browser, pathToFileURL(html).href);
  assert.deepEqual(errors, []);
  const note = await text(page, '#display-note');
  const m = note.match(/^Display mesh: (\d+) of (\d+) triangles/);
  assert.ok(m && Number(m[1]) < 600 && Number(m[2]) === 2 * 40 * 27, note);
  for (const id of [20 * 41 + 20, 7 * 41 + 31, 13 * 41 + 3]) {  // 41 x 28 grid, row-major: vertices (20,20), (31,7), (3,13)
    const at = await page.evaluate((v) => window.conformod.surfacePoint(v), id);
    await page.mouse.move(at.x, at.y);
    await frames(page);
    assert.match(await text(page, '#hover'), new RegExp(`^vertex ${id}\\n`));
  }
  const corners = await cornerChoice(page);
  await clickCorners(page, corners);
  const json = JSON.parse(ok('module', fine, '--corners', corners.join(','), '--json'));
  assert.equal(await text(page, '#corners-arg'), `--corners ${json.corners.join(',')}`);
  await page.close();
});

test('annulus and circle-domain pages load without errors and refuse corners like the CLI', async () => {
  for (const mesh of [annulus, domain]) {
    const html = mesh.replace(/\.obj$/, '.html');
    ok('view', mesh, '--html', html);
    const { page, errors, requests } = await openViewer(browser, pathToFileURL(html).href);
    assert.deepEqual(errors, []);
    assert.equal(requests.length, 1);
    // The page's result is `module --json`'s document: the same invariants and uncertainties, shown as x ± dx.
    const json = JSON.parse(ok('module', mesh, '--json'));
    const shown = await page.evaluate(() => window.conformod.result());
    assert.equal(shown.method, json.method);
    for (const k of ['invariants', 'uncertainty'].filter((k) => json[k]))
      json[k].forEach((x, i) => assert.ok(Math.abs(shown[k][i] - x) <= 1e-12 * Math.max(1, Math.abs(x)), `${k}[${i}]`));
    if (json.method === 'circle_domain') assert.match(await text(page, '#result'), /invariants .* ± /);
    const loops = await page.evaluate(() => window.conformod.boundaryIds());
    const ids = [loops[0][0], loops[0][5], loops[0][10], loops[0][15]];
    const at = await nearBoundary(page, loops[0][0], loops[1][0]);
    await page.mouse.click(at.x, at.y);  // one click is refused already: corners are for disks only
    await frames(page);
    const r = conformod('module', mesh, '--corners', ids.join(','));
    assert.equal(r.code, 4);
    // The same reason after the field; the page names the one corner picked so far, the CLI all four.
    const reason = (m) => m.replace(/^--corners [0-9,]+: /, '');
    const message = await text(page, '#message');
    assert.match(message, new RegExp(`^--corners ${loops[0][0]}: `));
    assert.equal(reason(message), reason(cliError(r)));
    await page.close();
  }
});

test('period-matrix pages: the canonical cycles drawn, Omega and the spectrum with brackets; bordered via the double', async () => {
  const pretzel = join(tmp, 'viewer_pretzel.obj'), html = join(tmp, 'viewer_pretzel.html');
  ok('generate', 'pretzel', pretzel, '--genus', '2', '--max-edge', '0.1');
  ok('view', pretzel, '--html', html);
  const { page, errors, requests } = await openViewer(browser, pathToFileURL(html).href);
  assert.deepEqual(errors, []);
  assert.equal(requests.length, 1);
  const json = JSON.parse(ok('module', pretzel, '--json'));
  const shown = await page.evaluate(() => window.conformod.result());
  assert.equal(shown.method, 'period_matrix');
  json.energy_spectrum.forEach((e, i) => {
    assert.ok(Math.abs(shown.energy_spectrum[i].energy - e.energy) <= 1e-12 * e.energy, `E${i + 1}`);
    assert.deepEqual(shown.energy_spectrum[i].bounds, e.bounds);
  });
  assert.deepEqual(shown.homology_cycles.map((c) => c.name), ['a1', 'a2', 'b1', 'b2']);
  const panel = await text(page, '#result');
  assert.match(panel, /class {4}genus2\/0/);
  assert.match(panel, /reduced Omega \(genus 2/);
  assert.match(panel, new RegExp(`E1 = ${Number(json.energy_spectrum[0].energy).toPrecision(10)}  \\[`));
  assert.match(panel, /a1, a2, b1, b2 drawn/);
  assert.match(await text(page, '#legend'), /cycle a1.*cycle b2/);
  // The cycles are on the picture: pixels of an a- and a b-cycle's colour (render/homology_basis_scene.cpp).
  const share = await surfacePixelShares(page, {  // a1 blue, a2 green; b1 red, b2 orange (unshaded line colours)
    aCycles: '(b > 170 && r < 70 && g < 120) || (g > 120 && r < 40 && b < 100)',
    bCycles: 'r > 170 && b < 70 && (g < 70 || (g > 110 && g < 170))',
  });
  console.log('cycle pixel shares', share);
  assert.ok(share.aCycles > 2e-5 && share.bCycles > 2e-5, JSON.stringify(share));  // measured 1.1e-4, 2e-4; 0 without cycles
  await page.close();

  // A bordered surface through its double, with its boundary geodesics: the basis is not drawn (it lives on the
  // double), corners are refused with the CLI's reason.
  const doubled = join(tmp, 'viewer_domain_double.html');
  ok('view', domain, '--html', doubled, '--method', 'double', '--hyperbolic-lengths');
  const d = await openViewer(browser, pathToFileURL(doubled).href);
  assert.deepEqual(d.errors, []);
  const lengths = JSON.parse(ok('module', domain, '--json', '--method', 'double', '--hyperbolic-lengths')).hyperbolic_lengths;
  const dpanel = await text(d.page, '#result');
  for (const l of lengths) assert.match(dpanel, new RegExp(`loop ${l.min_vertex}: hyperbolic length ${Number(l.length).toPrecision(8)} ± `));
  assert.match(dpanel, /on the Schottky double \(not drawn/);
  const loops = await d.page.evaluate(() => window.conformod.boundaryIds());
  const at = await nearBoundary(d.page, loops[0][0], loops[1][0]);
  await d.page.mouse.click(at.x, at.y);
  await frames(d.page);
  const ids = [loops[0][0], loops[0][5], loops[0][10], loops[0][15]];
  const r = conformod('module', domain, '--method', 'double', '--corners', ids.join(','));
  assert.equal(r.code, 4);
  const reason = (m) => m.replace(/^--corners [0-9,]+: /, '');
  assert.equal(reason(await text(d.page, '#message')), reason(cliError(r)));
  await d.page.close();
});

/// Starts `conformod serve MESH --port 0`; resolves with the port it printed.
function serve(mesh) {
  const child = spawn(cli, ['serve', mesh, '--port', '0'], { stdio: ['ignore', 'pipe', 'pipe'] });
  return new Promise((resolve, reject) => {
    let out = '';
    child.stdout.on('data', (d) => {
      out += d;
      const m = out.match(/http:\/\/127\.0\.0\.1:(\d+)\//);
      if (m) resolve({ child, port: Number(m[1]) });
    });
    child.on('exit', (code) => reject(new Error(`serve exited ${code}: ${out}`)));
  });
}

const refused = (host, port) => new Promise((resolve) => {
  const s = connect({ host, port });
  s.on('connect', () => { s.destroy(); resolve(false); });
  s.on('error', () => resolve(true));
});

test('live mode: the server recomputes the module for clicked corners, validates requests, listens on 127.0.0.1 only', async () => {
  const { child, port } = await serve(quad);
  const exited = new Promise((resolve) => child.on('exit', (code, signal) => resolve({ code, signal })));
  try {
    const base = `http://127.0.0.1:${port}/`;
    const { page, errors, requests } = await openViewer(browser, base);
    const corners = await cornerChoice(page);
    const live = [corners[1], corners[2], corners[3], corners[0]];  // not the automatic corners
    await clickCorners(page, live);
    await page.waitForFunction(() => /^recomputed/.test(document.querySelector('#message').textContent), { timeout: 10000 });
    const json = JSON.parse(ok('module', quad, '--corners', live.join(','), '--json'));
    const r = await page.evaluate(() => window.conformod.result());
    assert.deepEqual(r.corners, json.corners);
    assert.ok(Math.abs(r.module - json.module) <= 1e-12, `${r.module} vs ${json.module}`);
    assert.ok(Math.abs(r.bounds[0] - json.bounds[0]) <= 1e-12 && Math.abs(r.bounds[1] - json.bounds[1]) <= 1e-12);
    assert.match(await text(page, '#result'), new RegExp(`h = ${json.module.toPrecision(12)}`));
    // A non-cyclic order: the page refuses it itself, with the CLI's message.
    await clickCorners(page, [live[0], live[2], live[1], live[3]]);
    assert.equal(await text(page, '#message'), cliError(conformod('module', quad, '--corners', [live[0], live[2], live[1], live[3]].join(','))));
    assert.deepEqual(errors, []);
    assert.deepEqual([...new Set(requests)], [base, `${base}api/module`]);
    const token = await page.evaluate(() => JSON.parse(document.getElementById('conformod-data').textContent).token);
    await page.close();

    const post = (body, type = 'application/json', headers = { 'X-Conformod-Token': token }) =>
      fetch(`${base}api/module`, { method: 'POST', headers: { 'Content-Type': type, ...headers }, body });
    const anonymous = await post(JSON.stringify({ corners }), 'application/json', {});  // not from the page
    assert.equal(anonymous.status, 403);
    assert.match((await anonymous.json()).error, /X-Conformod-Token/);
    const cases = [
      [JSON.stringify({ corners: [0, 1, 2, 100000] }), 'application/json', 400, /out of range/],
      [JSON.stringify({ corners: [-1, 1, 2, 3] }), 'application/json', 400, /out of range/],
      [JSON.stringify({ corners: corners.slice(0, 3) }), 'application/json', 400, /exactly four corners, got 3/],
      [JSON.stringify({ corners: [0, 1, 2, 'x'] }), 'application/json', 400, /not an integer/],
      ['corners=1,2,3,4', 'application/json', 400, /not valid JSON/],
      [JSON.stringify({ corners }), 'text/plain', 400, /must be JSON/],
      [JSON.stringify({ corners }), 'application/jsonfoo', 400, /must be JSON/],
      [JSON.stringify({ corners: [corners[0], corners[2], corners[1], corners[3]] }), 'application/json', 422, /cyclic order/],
    ];
    for (const [body, type, status, message] of cases) {
      const res = await post(body, type);
      assert.equal(res.status, status, body);
      assert.match((await res.json()).error, message);
      assert.equal((await fetch(base)).status, 200);  // still serving
    }
    const huge = await post(JSON.stringify({ corners: new Array(3000).fill(1) }));
    assert.equal(huge.status, 413);
    assert.match((await huge.json()).error, /over 4096 bytes/);
    const second = conformod('serve', quad, '--port', String(port));  // the port is taken: refused, not shared
    assert.equal(second.code, 4);
    assert.match(second.stderr, /cannot listen on 127\.0\.0\.1/);
    const other = await fetch(`${base}../../etc/passwd`);
    assert.equal(other.status, 404);
    assert.equal((await post(JSON.stringify({ corners }))).status, 200);

    assert.ok(await refused('127.0.0.2', port), 'reachable on 127.0.0.2');
    assert.ok(await refused('::1', port), 'reachable on ::1');
    for (const list of Object.values(networkInterfaces()))
      for (const a of list) if (!a.internal) assert.ok(await refused(a.address, port), `reachable on ${a.address}`);
  } finally {
    child.kill('SIGINT');
  }
  assert.deepEqual(await exited, { code: 0, signal: null });  // Ctrl-C: a clean stop
});
