// Multi-variable files and time series in the page (headless Chromium, SwiftShader): the
// variable picker (names with units and dims, as text), switching and summing variables, the
// time bar (plays: the step on screen advances; scrubbing writes `time` to the URL), links that
// open at a variable and step, several files dropped together as a series (a bad one: a banner,
// and the previous view stays), a Zarr folder (a step that cannot be read keeps the last good
// frame), and the <cloud-view> element's var and time attributes. The NetCDF-3 files are
// written here (tests/netcdf3-writer.mjs): 24x20x16, QCLOUD and QICE, 4 time steps.
import { test, describe, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { existsSync, mkdirSync, writeFileSync } from 'node:fs';
import { join } from 'node:path';
import { fixtures, tempDir } from '../helpers.mjs';
import { wrfLike, cValues } from '../netcdf3-writer.mjs';
import { launch, waitReady, canvasPixels } from './harness.mjs';
import { skipNoChromium, cloudFraction, diffImage, statsWhere, sameImage, pixelsOf } from './util.mjs';

const W = 360, H = 260;
const VIEW = 'slices=40&jitter=0.5&camera=0.2,-3.2,1.4';
const NT = 4;
const wrf = Buffer.from(wrfLike({ nt: NT }));
const realWrf = join(fixtures, 'real', 'wrf_d01_allvars_cropped.nc');

const changedShare = (a, b) => { const d = diffImage(a, b); return statsWhere(d, (i) => d[i] > 8).n / d.length; };

/** Drops several files at once, as a user would. */
async function dropFiles(page, files) {
  await page.evaluate((list) => {
    const dt = new DataTransfer();
    for (const [arr, name] of list) dt.items.add(new File([new Uint8Array(arr)], name));
    for (const type of ['dragenter', 'dragover', 'drop']) window.dispatchEvent(new DragEvent(type, { dataTransfer: dt, bubbles: true, cancelable: true }));
  }, files.map(([bytes, name]) => [Array.from(bytes), name]));
}

describe('multi-variable files and time series', { skip: skipNoChromium }, () => {
  let b;
  before(async () => { b = await launch(); });
  after(async () => { await b?.close(); });

  async function open(fragment = VIEW, { wait = true } = {}) {
    const page = await b.page(W, H);
    // The generated file, served as if it were on the site (links can then name it).
    await page.route(b.base + 'data/wrf_test.nc', (r) => r.fulfill({ body: wrf, contentType: 'application/octet-stream' }));
    await page.goto(b.base + '#' + fragment);
    if (wait) await waitReady(page);
    return page;
  }
  const state = (page) => page.evaluate(() => ({ variable: cloudview.view.state.variable, time: cloudview.view.state.time,
    selection: cloudview.view.info?.selection, shown: cloudview.view.shown, times: cloudview.view.info?.times, name: cloudview.view.info?.name }));
  const until = (page, fn, arg, timeout = 60000) => page.waitForFunction(fn, arg, { timeout, polling: 50 });
  const readyWith = (page, fn, arg) => until(page, new Function('arg', `return document.documentElement.dataset.ready === '1' && (${fn})(arg)`), arg);
  const banner = (page) => page.evaluate(() => { const e = document.getElementById('banner'); return { hidden: e.hidden, text: e.textContent }; });
  const label = (page) => page.locator('#timebar .step').textContent();

  async function openWrf(page, name = 'wrf_test.nc') {
    await page.locator('input[type=file][aria-label="open files"]').setInputFiles({ name, mimeType: 'application/octet-stream', buffer: wrf });
    await readyWith(page, (n) => cloudview.view.info?.name === n, name);
  }

  test('the variable picker lists the variables with units; switching and summing re-render', async (t) => {
    const page = await open();
    assert.equal(await page.locator('.variables').isHidden(), true, 'no picker for a single-field sample');
    assert.equal(await page.locator('#timebar').isHidden(), true, 'no time bar either');
    await openWrf(page);
    assert.equal(await page.locator('.variables').isVisible(), true);
    const options = await page.locator('.variables select option').allTextContents();
    assert.deepEqual(options, ['HGT (m) 24x20x1', `QCLOUD (kg kg-1) 24x20x16, ${NT} steps`, `QICE (kg kg-1) 24x20x16, ${NT} steps`]);
    assert.equal(await page.locator('.variables select').inputValue(), 'QCLOUD', 'the default is QCLOUD');
    assert.deepEqual(await state(page), { variable: 'QCLOUD', time: 0, selection: 'QCLOUD', shown: { selection: 'QCLOUD', time: 0 }, times: NT, name: 'wrf_test.nc' });
    const q = await canvasPixels(page);
    t.diagnostic(`QCLOUD covers ${(100 * cloudFraction(q)).toFixed(1)}%`);
    assert.ok(cloudFraction(q) > 0.02, 'QCLOUD is drawn');

    // Another variable: re-read, new transfer function for its range, re-shaded.
    await page.locator('.variables select').selectOption('QICE');
    await readyWith(page, () => cloudview.view.shown?.selection === 'QICE');
    const ice = await canvasPixels(page);
    assert.ok(changedShare(q, ice) > 0.02, `switching to QICE changed ${(100 * changedShare(q, ice)).toFixed(1)}% of the pixels`);
    const iceMax = await page.evaluate(() => cloudview.view.info.max);
    assert.ok(iceMax > 5e-4 && iceMax <= 1e-3, `QICE's range (peak 1e-3): max ${iceMax}`);
    // Only variables of the same dims are offered for a sum (not HGT).
    await page.locator('.variables details.sum summary').click();
    assert.deepEqual(await page.locator('.sum-list label').allTextContents(), [`QCLOUD (kg kg-1) 24x20x16, ${NT} steps`]);

    // Back to QCLOUD, plus QICE: the sum.
    await page.locator('.variables select').selectOption('QCLOUD');
    await readyWith(page, () => cloudview.view.shown?.selection === 'QCLOUD');
    assert.ok(sameImage(await canvasPixels(page), q), 'QCLOUD again draws the first image');
    await page.locator('.sum-list input[value=QICE]').check();
    await readyWith(page, () => cloudview.view.shown?.selection === 'QCLOUD+QICE');
    const sum = await canvasPixels(page);
    assert.ok(changedShare(q, sum) > 0.01, 'the sum differs from QCLOUD alone');
    assert.ok(cloudFraction(sum) >= cloudFraction(q), 'the sum covers at least what QCLOUD does');
    assert.equal(await page.locator('.sum-list input[value=QICE]').isChecked(), true);
    assert.match(await page.locator('.variables .hint').textContent(), /Showing the sum QCLOUD\+QICE \(kg kg-1\)/);
    await until(page, () => /(^|&)var=QCLOUD\+QICE(&|$)/.test(location.hash), null, 5000);
    assert.equal((await banner(page)).hidden, true);
    assert.deepEqual(page.errors, []);
    await page.context().close();
  });

  test('variable names and units from the file are shown as text, and left out of links', async () => {
    const page = await open();
    page.dialogs = [];
    page.on('dialog', (d) => { page.dialogs.push(d.message()); d.dismiss().catch(() => undefined); });
    const evil = '<img src=x onerror=alert(1)>';
    const bytes = wrfLike({ nt: 2, nx: 12, ny: 10, nz: 8, extra: [{ name: evil, dims: [0, 1, 2, 3], type: 'float',
      atts: [['units', 'char', '<b onmouseover=alert(2)>kg</b>']], data: cValues((t, k, j, i) => (i > 3 && i < 8 && k > 2 ? 1e-3 : 0), 2, 8, 10, 12) }] });
    await page.locator('input[type=file][aria-label="open files"]').setInputFiles({ name: 'evil.nc', mimeType: 'application/octet-stream', buffer: Buffer.from(bytes) });
    await readyWith(page, () => cloudview.view.info?.name === 'evil.nc');
    const options = await page.locator('.variables select option').allTextContents();
    assert.ok(options.includes(`${evil} (<b onmouseover=alert(2)>kg</b>) 12x10x8, 2 steps`), JSON.stringify(options));
    await page.locator('.variables select').selectOption(evil);
    await readyWith(page, (n) => cloudview.view.shown?.selection === n, evil);
    assert.equal(await page.evaluate(() => document.querySelectorAll('img, b').length), 0, 'no element made from the file\'s strings');
    await page.waitForTimeout(400);
    assert.ok(!/(^|&)var=/.test(await page.evaluate(() => location.hash)), 'a name a link cannot carry is left out of it');
    assert.deepEqual(page.dialogs, []);
    assert.deepEqual(page.errors, []);
    await page.context().close();
  });

  test('the time bar plays, scrubbing sets time in the URL, and a link opens at that step', async (t) => {
    const page = await open();
    await openWrf(page);
    assert.equal(await page.locator('#timebar').isVisible(), true);
    assert.equal(await label(page), `t = 1 / ${NT}`);
    const t0img = await canvasPixels(page);

    // Play at 8 steps/s: the step on screen advances; time four steps.
    await page.locator('#timebar select').selectOption('8');
    const run = await page.evaluate(() => new Promise((resolve) => {
      const v = cloudview.view, seen = [], cached = [];
      const start = performance.now();
      const onShade = (e) => cached.push(e.detail.cached);
      v.addEventListener('shade', onShade);
      v.addEventListener('step', function on(e) {
        seen.push([e.detail.time, Math.round(performance.now() - start)]);
        if (seen.length === 4) { v.removeEventListener('step', on); v.removeEventListener('shade', onShade); resolve({ seen, cached }); }
      });
      document.querySelector('#timebar button.play').click();
    }));
    t.diagnostic(`playing at 8 steps/s: steps on screen ${JSON.stringify(run.seen)} (ms since play); shaded ahead: ${JSON.stringify(run.cached)}`);
    assert.deepEqual(run.seen.map(([s]) => s), [1, 2, 3, 0], 'the steps advance in order and loop');
    assert.ok(run.cached.filter(Boolean).length >= 2, 'most steps come from the cache of steps shaded ahead');
    assert.equal(await page.locator('#timebar button.play').getAttribute('aria-label'), 'pause');
    await page.locator('#timebar button.play').click();
    assert.equal(await page.evaluate(() => cloudview.view.playing), false);
    await until(page, () => document.documentElement.dataset.ready === '1');

    // Scrub to step 2 (0-based): the URL says time=2 and the label t = 3 / 4.
    await page.locator('#timebar input[type=range]').fill('2');
    await readyWith(page, () => cloudview.view.shown?.time === 2);
    await until(page, () => /(^|&)time=2(&|$)/.test(location.hash), null, 5000);
    assert.equal(await label(page), `t = 3 / ${NT}`);
    const t2img = await canvasPixels(page);
    assert.ok(changedShare(t0img, t2img) > 0.01, 'step 2 looks different from step 0 (the cloud moved)');

    // The same view as a link to the file on the site, at QICE: it opens at that variable and step.
    await page.locator('.variables select').selectOption('QICE');
    await readyWith(page, () => cloudview.view.shown?.selection === 'QICE' && cloudview.view.shown.time === 2);
    const iceAt2 = await canvasPixels(page);
    const fragment = (await page.evaluate(() => cloudview.formatFragment(cloudview.view.state))).replace(/^src=dropped/, 'src=data/wrf_test.nc');
    assert.match(fragment, /&var=QICE&time=2&/);
    const linked = await open(fragment);
    assert.deepEqual(await state(linked), { variable: 'QICE', time: 2, selection: 'QICE', shown: { selection: 'QICE', time: 2 }, times: NT, name: 'wrf_test.nc' });
    assert.equal(await label(linked), `t = 3 / ${NT}`);
    assert.ok(sameImage(await canvasPixels(linked), iceAt2), 'the link draws the same image');
    assert.equal(await linked.locator('#notices > div').count(), 0);

    // A link naming a variable or step the file lacks: notices, and the defaults.
    const bad = await open(`src=data/wrf_test.nc&var=QSNOW&time=9&${VIEW}`, { wait: false });
    await until(bad, () => document.querySelectorAll('#notices > div').length >= 2);
    const notes = await bad.locator('#notices > div').allTextContents();
    assert.ok(notes.some((n) => /^Link: var: .*QSNOW.*showing QCLOUD/.test(n)), JSON.stringify(notes));
    assert.ok(notes.some((n) => /^Link: time: step 9/.test(n)), JSON.stringify(notes));
    await waitReady(bad);
    assert.deepEqual((await state(bad)).shown, { selection: 'QCLOUD', time: 0 });
    assert.deepEqual([...page.errors, ...linked.errors, ...bad.errors], []);
    for (const p of [page, linked, bad]) await p.context().close();
  });

  test('files dropped together are a time series in name order; a bad one shows a banner and the view stays', async () => {
    const page = await open();
    const steps = [2, 0, 3, 1].map((t) => [wrfLike({ nt: 1, t0: t }), `run_t${t}.nc`]);
    await dropFiles(page, steps);
    await readyWith(page, () => cloudview.view.info?.times === 4);
    const s = await state(page);
    assert.equal(s.name, 'run_t0.nc .. run_t3.nc (4 files)');
    assert.deepEqual(await page.evaluate(() => cloudview.view.info.files), ['run_t0.nc', 'run_t1.nc', 'run_t2.nc', 'run_t3.nc']);
    assert.equal(await label(page), 't = 1 / 4  run_t0.nc');
    await page.locator('#timebar input[type=range]').fill('1');
    await readyWith(page, () => cloudview.view.shown?.time === 1);
    assert.equal(await label(page), 't = 2 / 4  run_t1.nc');
    const before = await canvasPixels(page);

    // Second file without QCLOUD: a banner naming it; the series stays, and so does its image.
    await dropFiles(page, [[wrfLike({ nt: 1 }), 'next_0.nc'], [wrfLike({ nt: 1, vars: ['QICE'] }), 'next_1.nc']]);
    await until(page, () => !document.getElementById('banner').hidden);
    await waitReady(page);
    const bn = await banner(page);
    assert.match(bn.text, /next_1\.nc/);
    assert.match(bn.text, /QCLOUD/);
    const after = await state(page);
    assert.deepEqual([after.name, after.times, after.shown], [s.name, 4, { selection: 'QCLOUD', time: 1 }]);
    await page.evaluate(() => cloudview.view.drawNow());
    assert.ok(sameImage(await canvasPixels(page), before), 'the previous frame stays');
    // Still usable: the next step shows.
    await page.locator('#timebar input[type=range]').fill('2');
    await readyWith(page, () => cloudview.view.shown?.time === 2);
    assert.equal(await label(page), 't = 3 / 4  run_t2.nc');
    assert.deepEqual(page.errors, []);
    await page.context().close();
  });

  test('a Zarr folder opens as a series; a step that cannot be read keeps the last good frame', async () => {
    // cloud.zarr: float32 (t, z, y, x) 3 x 12 x 16 x 16, one chunk per step; step 2's chunk is truncated.
    const dir = join(tempDir(), 'cloud.zarr');
    mkdirSync(dir, { recursive: true });
    const [nt, nz, ny, nx] = [3, 12, 16, 16];
    writeFileSync(join(dir, '.zarray'), JSON.stringify({ zarr_format: 2, shape: [nt, nz, ny, nx], chunks: [1, nz, ny, nx],
      dtype: '<f4', compressor: null, fill_value: 0, order: 'C', filters: null }));
    for (let t = 0; t < nt; t++) {
      const v = new Float32Array(cValues((k, j, i) => Math.max(0, 1 - Math.hypot((i - 4 - 3 * t) / 4, (j - 8) / 5, (k - 6) / 4)), nz, ny, nx));
      const bytes = new Uint8Array(v.buffer);
      writeFileSync(join(dir, `${t}.0.0.0`), t === 2 ? bytes.subarray(0, 100) : bytes);
    }
    const page = await open();
    await page.locator('input[type=file][aria-label="open folder"]').setInputFiles(dir);
    await readyWith(page, () => cloudview.view.info?.format === 'zarr');
    const s = await state(page);
    assert.deepEqual([s.name, s.times, s.shown], ['cloud.zarr', 3, { selection: s.selection, time: 0 }]);
    await page.locator('#timebar input[type=range]').fill('1');
    await readyWith(page, () => cloudview.view.shown?.time === 1);
    const good = await canvasPixels(page);
    assert.ok(cloudFraction(good) > 0.01, 'step 1 is drawn');
    await page.locator('#timebar input[type=range]').fill('2');
    await until(page, () => !document.getElementById('banner').hidden);
    await waitReady(page);
    assert.match((await banner(page)).text, /cloud\.zarr/);
    assert.deepEqual((await state(page)).shown, { selection: s.selection, time: 1 });
    assert.equal((await state(page)).time, 1, 'the time goes back to the step on screen');
    assert.equal(await label(page), 't = 2 / 3');
    await page.evaluate(() => cloudview.view.drawNow());
    assert.ok(sameImage(await canvasPixels(page), good), 'the last good frame stays');
    assert.deepEqual(page.errors, []);
    await page.context().close();
  });

  test('<cloud-view var time>: opens at the attributes, and follows them', async () => {
    const page = await b.page(480, 200);
    await page.route(b.base + 'data/wrf_test.nc', (r) => r.fulfill({ body: wrf, contentType: 'application/octet-stream' }));
    await page.route(b.base + 'element-series.html', (r) => r.fulfill({ contentType: 'text/html; charset=utf-8', body:
      `<!doctype html><meta charset="utf-8"><link rel="icon" href="data:,"><script type="module" src="cloud-view.js"></script>
      <cloud-view id="a" src="data/wrf_test.nc" var="QICE" time="1" slices="40" jitter="0.5" camera="0.2,-3.2,1.4" controls="none"
        style="display:block;width:240px;height:180px"></cloud-view>` }));
    await page.goto(b.base + 'element-series.html');
    const shown = () => page.evaluate(() => document.getElementById('a').cloudView?.shown ?? null);
    const ready = () => page.waitForFunction(() => document.getElementById('a')?.hasAttribute('ready'), null, { timeout: 60000, polling: 50 });
    await ready();
    assert.deepEqual(await shown(), { selection: 'QICE', time: 1 });
    const pixels = () => pixelsOf(page, () => document.getElementById('a').shadowRoot.querySelector('canvas'));
    const a = await pixels();
    await page.evaluate(() => document.getElementById('a').setAttribute('time', '3'));
    await page.waitForFunction(() => document.getElementById('a').cloudView.shown?.time === 3, null, { timeout: 60000 });
    await ready();
    assert.ok(changedShare(a, await pixels()) > 0.01, 'step 3 looks different');
    await page.evaluate(() => document.getElementById('a').setAttribute('var', 'QCLOUD+QICE'));
    await page.waitForFunction(() => document.getElementById('a').cloudView.shown?.selection === 'QCLOUD+QICE', null, { timeout: 60000 });
    assert.equal((await shown()).time, 3, 'a new variable keeps the step');
    assert.deepEqual(page.errors, []);
    await page.context().close();
  });

  test('the real WRF file (NetCDF-4), when present: the picker lists its variables with units', { skip: !existsSync(realWrf) && 'tests/fixtures/real/wrf_d01_allvars_cropped.nc not there yet' }, async (t) => {
    const { readFileSync } = await import('node:fs');
    const page = await open();
    await page.locator('input[type=file][aria-label="open files"]').setInputFiles({ name: 'wrf_d01_allvars_cropped.nc', mimeType: 'application/octet-stream', buffer: readFileSync(realWrf) });
    await readyWith(page, () => cloudview.view.info?.name === 'wrf_d01_allvars_cropped.nc');
    const options = await page.locator('.variables select option').allTextContents();
    t.diagnostic(`${options.length} variables, e.g. ${options.slice(0, 4).join('; ')}`);
    assert.ok(options.length > 1);
    assert.ok(options.some((o) => /^QCLOUD \(kg kg-1\) /.test(o)), JSON.stringify(options.slice(0, 10)));
    assert.equal(await page.locator('.variables select').inputValue(), 'QCLOUD');
    assert.deepEqual(page.errors, []);
    await page.context().close();
  });
});
