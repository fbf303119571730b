// Browser test of report.html: headless Chromium (Debian's) driven by playwright-core.
//
//   node report_browser_test.mjs --demo PATH/report_demo --out DIR --modules NODE_MODULES
//                                [--chromium /usr/bin/chromium]
//
// Writes the fixture's demo report into DIR/run, opens it from the file system and checks
// what a person would see: no console errors, no network requests, a 3-D canvas that is not
// blank, a replay that advances and changes the picture, every plot with all of its series.
// Also opens a report with no frames and no plots, and one SVG figure.
// Keeps DIR/report.png (the whole page), DIR/replay.png and DIR/figure-tip-position.png.
// Exits 77 (CTest: skipped) when Chromium is not installed.

import { after, before, test } from 'node:test';
import assert from 'node:assert/strict';
import { spawnSync } from 'node:child_process';
import fs from 'node:fs';
import { createRequire } from 'node:module';
import path from 'node:path';
import { pathToFileURL } from 'node:url';

function parse_args(argv) {
  const args = { chromium: '/usr/bin/chromium' };
  for (let i = 0; i < argv.length; i += 2) {
    const key = argv[i].replace(/^--/, '');
    if (!['demo', 'out', 'modules', 'chromium'].includes(key) || argv[i + 1] === undefined) {
      console.error(`report_browser_test: bad argument ${argv[i]}`);
      process.exit(2);
    }
    args[key] = path.resolve(argv[i + 1]);
  }
  for (const key of ['demo', 'out', 'modules']) {
    if (!args[key]) {
      console.error(`report_browser_test: --${key} is required`);
      process.exit(2);
    }
  }
  return args;
}

const args = parse_args(process.argv.slice(2));
if (!fs.existsSync(args.chromium)) {
  console.log(`SKIP: ${args.chromium} not found (apt-get install chromium)`);
  process.exit(77);
}
const { chromium } = createRequire(path.join(args.modules, 'x.js'))('playwright-core');

const run_dir = path.join(args.out, 'run');
fs.rmSync(run_dir, { recursive: true, force: true });
fs.mkdirSync(args.out, { recursive: true });
const demo = spawnSync(args.demo, [run_dir], { encoding: 'utf8' });
if (demo.status !== 0) {
  console.error(`report_demo failed (${demo.status}): ${demo.stderr}`);
  process.exit(1);
}
const report_url = pathToFileURL(path.join(run_dir, 'report.html')).href;

let browser, page;
const console_errors = [];
const requests = [];

// Statistics of a canvas: share of pixels unlike the top-left (background) pixel, number of
// distinct colours (quantised), a hash of the picture, and pixel counts near given colours.
async function canvas_stats(selector, colours = []) {
  return page.evaluate(([sel, cols]) => {
    const c = document.querySelector(sel);
    if (!c) return null;
    const o = document.createElement('canvas');
    o.width = c.width;
    o.height = c.height;
    const g = o.getContext('2d');
    g.drawImage(c, 0, 0);
    const d = g.getImageData(0, 0, o.width, o.height).data;
    const rgb = cols.map((h) => [1, 3, 5].map((i) => parseInt(h.slice(i, i + 2), 16)));
    const near = cols.map(() => 0);
    const seen = new Set();
    let differ = 0, hash = 2166136261;
    const [r0, g0, b0] = [d[0], d[1], d[2]];
    for (let i = 0; i < d.length; i += 4) {
      const r = d[i], gg = d[i + 1], b = d[i + 2];
      if (Math.abs(r - r0) + Math.abs(gg - g0) + Math.abs(b - b0) > 12) differ++;
      seen.add(((r >> 3) << 10) | ((gg >> 3) << 5) | (b >> 3));
      hash = Math.imul(hash ^ (r + 3 * gg + 7 * b), 16777619) >>> 0;
      rgb.forEach(([cr, cg, cb], k) => {
        if (Math.abs(r - cr) + Math.abs(gg - cg) + Math.abs(b - cb) < 60) near[k]++;
      });
    }
    return { width: o.width, height: o.height, differ: differ / (d.length / 4), colours: seen.size, hash, near };
  }, [selector, colours]);
}

async function seek(t) {
  await page.evaluate((time) => {
    const r = window.tendrilReport;
    r.store.pause();
    r.store.seek(time);
    r.viewer.render_now();
  }, t);
}

before(async () => {
  browser = await chromium.launch({
    executablePath: args.chromium,
    headless: true,
    // Root in a container: no sandbox. WebGL falls back to SwiftShader (no GPU here); forcing
    // --use-angle=swiftshader would also move compositing to it and slow frames to a crawl.
    args: ['--no-sandbox', '--enable-unsafe-swiftshader', '--disable-dev-shm-usage'],
  });
  page = await browser.newPage({ viewport: { width: 1440, height: 1000 }, deviceScaleFactor: 1 });
  page.on('console', (msg) => { if (msg.type() === 'error') console_errors.push(msg.text()); });
  page.on('pageerror', (err) => console_errors.push(`uncaught: ${err.message}`));
  page.on('request', (req) => requests.push(req.url()));
  await page.goto(report_url, { waitUntil: 'load' });
  await page.waitForFunction(() => window.tendrilReport && window.tendrilReport.ready, null, { timeout: 20000 });
});

after(async () => {
  if (browser) await browser.close();
});

test('the 3-D canvas is not blank: robot, obstacles and grid are drawn', async () => {
  await seek(0);
  const s = await canvas_stats('#viewer canvas.viewer-canvas');
  assert.ok(s, 'no 3-D canvas');
  assert.ok(s.width > 300 && s.height > 300, `canvas ${s.width} x ${s.height}`);
  assert.ok(s.differ > 0.02, `only ${(100 * s.differ).toFixed(2)} % of the pixels differ from the background`);
  assert.ok(s.colours > 40, `only ${s.colours} distinct colours`);
});

test('the replay advances when played and the picture changes with time', async () => {
  await seek(0);
  const first = await canvas_stats('#viewer canvas.viewer-canvas');
  const t0 = await page.evaluate(() => window.tendrilReport.store.t);
  await page.click('#controls .btn.play');
  // Software rendering on a shared machine: wait for progress rather than a fixed time.
  await page.waitForFunction(() => window.tendrilReport.store.t > 0.5 && window.tendrilReport.viewer.shown_frame() > 10,
    null, { timeout: 20000 }).catch(() => {});
  const state = await page.evaluate(() => ({
    t: window.tendrilReport.store.t,
    playing: window.tendrilReport.store.playing,
    slider: Number(document.querySelector('#controls .time-slider').value),
    clock: document.querySelector('#controls .clock').textContent,
    frame: window.tendrilReport.viewer.shown_frame(),
  }));
  assert.ok(state.t > t0 + 0.3, `time went from ${t0} to ${state.t} s while playing`);
  assert.ok(state.slider > 0.3, `slider at ${state.slider}`);
  assert.ok(state.frame > 10, `3-D view shows frame ${state.frame}`);
  assert.match(state.clock, /^t = \d+\.\d{3} s/);
  const end = await page.evaluate(() => window.tendrilReport.store.t1);
  await seek(end);
  const last = await canvas_stats('#viewer canvas.viewer-canvas');
  assert.notEqual(last.hash, first.hash, 'the picture at the end equals the one at the start');
  // At the end segment 2 presses on the sphere: its contact markers and labels are shown.
  const labels = await page.$$eval('.scene-anchor', (els) =>
    els.filter((e) => e.style.display !== 'none' && e.querySelector('.scene-label.contact'))
      .map((e) => e.textContent));
  assert.ok(labels.includes('seg2 (plant)'), `contact labels: ${labels}`);
  await page.screenshot({ path: path.join(args.out, 'replay.png'), clip: await page.locator('#replay').boundingBox() });
});

test('each plot has its series, drawn, with a legend entry and units', async () => {
  const data = await page.evaluate(() => window.tendrilReport.data.plots.map((p) => ({
    id: p.id, names: p.series.map((s) => s.name), colours: p.series.map((s) => s.colour),
    units: p.series.map((s) => s.unit),
  })));
  assert.ok(data.length >= 3, `${data.length} plots`);
  for (const [i, plot] of data.entries()) {
    const sel = `figure.plot[data-plot="${plot.id}"]`;
    const legend = await page.$$eval(`${sel} .u-legend .u-series .u-label`, (els) => els.map((e) => e.textContent));
    assert.deepEqual(legend, ['time', ...plot.names], `legend of plot ${plot.id}`);
    // uPlot draws its axes on the canvas: read their labels from the chart.
    const axis_labels = await page.evaluate((k) => window.tendrilReport.plots[k].axes.map((a) => a.label), i);
    assert.equal(axis_labels[0], 'time [s]');
    // The unit, possibly SI-prefixed (m -> mm), closes the y label.
    for (const unit of plot.units) {
      assert.ok(new RegExp(`[\\[ ](|n|\u00b5|m|k|M|G)${unit.replace(/[.*+?^${}()|[\]\\]/g, '\\$&')}[\\],]`).test(axis_labels[1]),
        `unit ${unit} on the y axis of ${plot.id}: ${axis_labels[1]}`);
    }
    // Each series alone (the others hidden, as a click on the legend does) leaves pixels of its
    // colour on the canvas: series that lie on top of each other are checked too.
    for (const [k, name] of plot.names.entries()) {
      await page.evaluate(([p, only, n]) => {
        const u = window.tendrilReport.plots[p];
        for (let j = 1; j <= n; ++j) u.setSeries(j, { show: j === only + 1 });
      }, [i, k, plot.names.length]);
      const s = await canvas_stats(`${sel} canvas`, [plot.colours[k]]);
      assert.ok(s, `plot ${plot.id} has no canvas`);
      assert.ok(s.near[0] > 30, `series ${name} of ${plot.id}: ${s.near[0]} pixels of its colour ${plot.colours[k]}`);
    }
    await page.evaluate(([p, n]) => {
      const u = window.tendrilReport.plots[p];
      for (let j = 1; j <= n; ++j) u.setSeries(j, { show: true });
    }, [i, plot.names.length]);
  }
});

test('clicking a plot moves the replay to that time', async () => {
  await seek(0);
  const over = page.locator('figure.plot .u-over').first();
  const box = await over.boundingBox();
  await over.click({ position: { x: box.width * 0.5, y: box.height * 0.5 } });
  const t = await page.evaluate(() => window.tendrilReport.store.t);
  const t1 = await page.evaluate(() => window.tendrilReport.store.t1);
  assert.ok(Math.abs(t - 0.5 * t1) < 0.05 * t1, `clicked the middle, replay at ${t} of ${t1} s`);
});

test('the page made no network request and logged no console error', async () => {
  await page.screenshot({ path: path.join(args.out, 'report.png'), fullPage: true });
  const others = requests.filter((u) => u !== report_url && !u.startsWith('data:') && !u.startsWith('blob:'));
  assert.deepEqual(others, [], 'requests other than the page itself');
  assert.deepEqual(console_errors, [], 'console errors');
  console.log(`screenshots: ${path.join(args.out, 'report.png')}, ${path.join(args.out, 'replay.png')}`);
});

// report_demo --MODE into args.out/MODE, opened in a new page that collects its console errors.
async function open_demo(mode, width, height) {
  const dir = path.join(args.out, mode);
  fs.rmSync(dir, { recursive: true, force: true });
  const made = spawnSync(args.demo, [`--${mode}`, dir], { encoding: 'utf8' });
  assert.equal(made.status, 0, made.stderr);
  const p = await browser.newPage({ viewport: { width, height } });
  const errors = [];
  p.on('console', (msg) => { if (msg.type() === 'error') errors.push(msg.text()); });
  p.on('pageerror', (err) => errors.push(`uncaught: ${err.message}`));
  await p.goto(pathToFileURL(path.join(dir, 'report.html')).href);
  await p.waitForFunction(() => window.tendrilReport && window.tendrilReport.ready, null, { timeout: 20000 });
  return { p, errors };
}

test('a report with no frames and no plots opens cleanly and says so', async () => {
  const { p, errors } = await open_demo('minimal', 1200, 900);
  assert.match(await p.textContent('#viewer'), /no robot shapes/);
  assert.match(await p.textContent('#plots'), /no signals/);
  assert.match(await p.textContent('#results'), /run\.ticks/);
  assert.deepEqual(errors, []);
  await p.close();
});

test('a summary page (an experiment) has no replay, draws its plots and shows its rows as a table', async () => {
  const { p, errors } = await open_demo('summary', 1300, 1000);
  assert.equal(await p.locator('#replay').count(), 0, 'no replay panel');
  assert.equal(await p.locator('#events').count(), 0, 'no empty events panel');
  assert.equal(await p.locator('#plots .plot canvas').count() >= 2, true, 'both plots drawn');
  assert.equal(await p.locator('#table table.rows tbody tr').count(), 40);
  assert.match(await p.textContent('#table'), /<0\.5>/, 'cells are text, escaped');
  assert.deepEqual(errors, []);
  await p.screenshot({ path: path.join(args.out, 'summary.png'), fullPage: true });
  await p.close();
});

test('a static SVG figure opens and shows its curves', async () => {
  const svg_path = path.join(run_dir, 'figures', 'tip-position.svg');
  const fig = await browser.newPage({ viewport: { width: 760, height: 440 } });
  await fig.goto(pathToFileURL(svg_path).href);
  const n = await fig.$$eval('path.series', (els) => els.filter((e) => e.getTotalLength() > 100).length);
  assert.equal(n, 3, 'tip x, y, z curves');
  await fig.screenshot({ path: path.join(args.out, 'figure-tip-position.png') });
  await fig.close();
});
