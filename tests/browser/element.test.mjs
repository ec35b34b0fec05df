// <cloud-view>: the custom element (dist/public/cloud-view.js) on a page of its own. It
// renders, relights when its attributes change, lives beside a second element, and frees
// its view when removed.
import { test, describe, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { readFileSync } from 'node:fs';
import { join, dirname } from 'node:path';
import { fileURLToPath } from 'node:url';
import { launch } from './harness.mjs';
import { skipNoChromium, pixelsOf, cloudFraction, diffImage, statsWhere, sameImage } from './util.mjs';

const here = dirname(fileURLToPath(import.meta.url));
const html = readFileSync(join(here, 'fixtures', 'element.html'), 'utf8');

describe('<cloud-view>', { skip: skipNoChromium }, () => {
  let b;
  before(async () => { b = await launch(); });
  after(async () => { await b?.close(); });

  // The fixture is served at the server's root (the route answers it; everything else comes
  // from dist/public), so its relative cloud-view.js is the real bundle.
  async function open() {
    const page = await b.page(520, 200);
    await page.route(b.base + 'element-test.html', (r) => r.fulfill({ contentType: 'text/html; charset=utf-8', body: html }));
    await page.goto(b.base + 'element-test.html');
    return page;
  }
  const waitReady = (page, id) => page.waitForFunction((i) => document.getElementById(i)?.hasAttribute('ready'), id,
    { timeout: 60000, polling: 100 });
  const pixels = (page, id) => pixelsOf(page, (i) => document.getElementById(i).shadowRoot.querySelector('canvas'), id);
  const changed = (x, y) => { const d = diffImage(x, y); return statsWhere(d, (i) => d[i] > 10).n / d.length; };

  test('renders, reacts to attributes, shares the page, and frees its view when removed', async (t) => {
    const page = await open();
    await waitReady(page, 'a');
    const a1 = await pixels(page, 'a');
    assert.deepEqual([a1.w, a1.h], [240, 180], 'the canvas follows the element\'s CSS size');
    const f = cloudFraction(a1);
    t.diagnostic(`element a: cloud covers ${(100 * f).toFixed(1)}%`);
    assert.ok(f > 0.1 && f < 0.9, `cloud fraction ${f}`);
    assert.deepEqual(await page.evaluate(() => {
      const v = document.getElementById('a').cloudView;
      return { light: v.state.light, camera: v.state.camera, slices: v.state.slices, jitter: v.state.jitter };
    }), { light: { kind: 'point', xyz: [40, 30, 10] }, camera: [0, -4, 2], slices: 40, jitter: 0.5 });

    // A new light: ready clears at once (re-shading), comes back, and the shadows moved.
    assert.equal(await page.evaluate(() => {
      const el = document.getElementById('a');
      el.setAttribute('light', '-40,30,10');
      return el.hasAttribute('ready');
    }), false);
    await waitReady(page, 'a');
    assert.deepEqual(await page.evaluate(() => document.getElementById('a').cloudView.state.light), { kind: 'point', xyz: [-40, 30, 10] });
    const a2 = await pixels(page, 'a');
    const c = changed(a1, a2);
    t.diagnostic(`light 40,30,10 -> -40,30,10 changed ${(100 * c).toFixed(1)}% of the pixels`);
    assert.ok(c > 0.05, `only ${(100 * c).toFixed(1)}% of pixels changed`);

    // A second element on the same page, seen from the other side.
    await page.evaluate(() => {
      const el = document.createElement('cloud-view');
      for (const [k, v] of Object.entries({ id: 'b', src: 'sample:procedural', light: '40,30,10', camera: '0,4,2', slices: '40',
        jitter: '0.5', up: 'y', controls: 'none', style: 'width:240px;height:180px' })) el.setAttribute(k, v);
      document.body.append(el);
    });
    await waitReady(page, 'b');
    const b1 = await pixels(page, 'b');
    assert.ok(cloudFraction(b1) > 0.1, 'the second element draws a cloud');
    assert.equal(await page.evaluate(() => document.getElementById('b').cloudView.state.up), 'y',
      'the up attribute wins over the sample\'s own up axis');
    assert.ok(changed(a2, b1) > 0.05, 'the second element shows its own view');
    assert.ok(sameImage(await pixels(page, 'a'), a2), 'the first element is unaffected');

    // A camera change only redraws (ready stays set) and shows a different image.
    assert.equal(await page.evaluate(() => {
      const el = document.getElementById('a');
      el.setAttribute('camera', '0,-6,3');
      return new Promise((r) => requestAnimationFrame(() => requestAnimationFrame(() => r(el.hasAttribute('ready')))));
    }), true);
    const a3 = await pixels(page, 'a');
    assert.ok(cloudFraction(a3) < cloudFraction(a2) - 0.03, 'farther away, the cloud covers less of the canvas');

    // Removing the element disposes its view without errors; the other one keeps working.
    const events = await page.evaluate(async () => {
      const el = document.getElementById('b');
      const seen = [];
      for (const type of ['error', 'ready', 'busy']) el.addEventListener(type, () => seen.push(type));
      el.remove();
      const gone = { view: el.cloudView, ready: el.hasAttribute('ready') };
      await new Promise((r) => setTimeout(r, 300));
      return { ...gone, seen };
    });
    assert.deepEqual(events, { view: null, ready: false, seen: [] });
    assert.equal(await page.evaluate(() => {
      const el = document.getElementById('a');
      el.setAttribute('light', '40,30,10');
      return el.hasAttribute('ready');
    }), false);
    await waitReady(page, 'a');
    assert.equal(changed(a3, await pixels(page, 'a')) > 0.02, true, 'the remaining element still relights');
    assert.deepEqual(page.errors, []);
    await page.context().close();
  });

  test('an element removed while loading, then put back, causes no errors and renders again', async () => {
    const page = await open();
    const seen = await page.evaluate(async () => {
      const el = document.getElementById('a');
      window.removedElement = el;
      const events = [];
      el.addEventListener('error', (e) => events.push(`error: ${e.detail?.message}`));
      // Right after the page loaded, the worker is still reading the sample (hundreds of ms).
      const wasReady = el.hasAttribute('ready');
      el.remove();
      await new Promise((r) => setTimeout(r, 500));
      return { wasReady, view: el.cloudView, events };
    });
    assert.deepEqual(seen, { wasReady: false, view: null, events: [] });
    // Put back (as when a dashboard reorders its cards): a fresh view, which renders.
    await page.evaluate(() => document.body.append(window.removedElement));
    await waitReady(page, 'a');
    assert.ok(cloudFraction(await pixels(page, 'a')) > 0.1, 'the re-attached element draws a cloud');
    assert.deepEqual(page.errors, []);
    await page.context().close();
  });
});
