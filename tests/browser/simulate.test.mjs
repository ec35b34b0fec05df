// The page's simulation (src/app/simulate.ts, src/sim/sim-worker.ts) in headless Chromium:
// a link sim:thermal starts the LES in its worker, a cumulus appears on screen within 60 s
// of wall time, the link keeps saying sim:thermal, pause stops the clock, and a bad sim link
// is refused by name.
import { test, describe, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { launch, canvasPixels } from './harness.mjs';
import { skipNoChromium, cloudFraction, diffImage } from './util.mjs';

const W = 320, H = 240;

describe('simulate', { skip: skipNoChromium }, () => {
  let b;
  before(async () => { b = await launch(); });
  after(async () => { await b?.close(); });
  const hud = (page) => page.locator('#hud').textContent();
  const simTime = (text) => Number(/t ([0-9.]+) (s|h)/.exec(text)?.[1] ?? NaN) * (/t [0-9.]+ h/.test(text) ? 3600 : 1);

  test('sim:thermal grows a visible cumulus within 60 s of pressing start', async () => {
    const page = await b.page(W, H);
    const t0 = Date.now();
    await page.goto(b.base + '#src=sim:thermal');
    // the HUD reports cloud cover from the simulation; the canvas shows the cloud
    await page.waitForFunction(() => /cloud cover 0\.0*[1-9]/.test(document.getElementById('hud')?.textContent ?? ''), null, { timeout: 60000, polling: 250 });
    const seconds = (Date.now() - t0) / 1000;
    await page.waitForTimeout(3000); // a few more fields: the cloud grows past a few voxels
    const img = await canvasPixels(page);
    const frac = cloudFraction(img);
    assert.ok(frac > 0.003, `cloud pixels ${frac}`);
    const text = await hud(page);
    assert.match(text, /sim {6}thermal 32x32x48/);
    console.log(`# cumulus on screen after ${seconds.toFixed(1)} s wall (SwiftShader); ${text.split('\n').filter((l) => /steps\/s|cloud cover/.test(l)).join(' | ').replace(/\s+/g, ' ')}`);
    assert.match(await page.evaluate(() => location.hash), /src=sim(:|%3A)thermal/);
    // pause: the simulated time stops
    await page.locator('button', { hasText: 'Pause' }).click();
    await page.waitForTimeout(1500);
    const t1 = simTime(await hud(page));
    await page.waitForTimeout(2000);
    assert.equal(simTime(await hud(page)), t1);
    assert.deepEqual(page.errors, []);
  });

  test('while running the light is swept on the GPU; paused, the wasm shades: the same image (octave MS in both)', async () => {
    const page = await b.page(W, H);
    await page.goto(b.base + '#src=sim:thermal&ms=1');
    await page.waitForFunction(() => /cloud cover 0\.0*[1-9]/.test(document.getElementById('hud')?.textContent ?? ''), null, { timeout: 60000, polling: 250 });
    await page.waitForFunction(() => /gpu sweep/.test(document.getElementById('hud')?.textContent ?? ''), null, { timeout: 30000 });
    // Camera moves while the simulation runs (SwiftShader: CPU numbers, not a GPU's).
    const frames = await page.evaluate(async () => {
      const v = globalThis.cloudview.view, ms = [];
      const c0 = v.state.camera;
      for (let i = 0; i < 30; i++) {
        const a = i * 0.05;
        v.setState({ camera: [c0[0] * Math.cos(a) - c0[1] * Math.sin(a), c0[0] * Math.sin(a) + c0[1] * Math.cos(a), c0[2]] });
        const t0 = performance.now();
        await new Promise((r) => requestAnimationFrame(() => requestAnimationFrame(r)));
        ms.push(performance.now() - t0);
      }
      ms.sort((x, y) => x - y);
      return { median: ms[15], p90: ms[27] };
    });
    console.log(`# camera moves while simulating, ${W}x${H}, SwiftShader: median ${frames.median.toFixed(1)} ms per frame (two rAF), p90 ${frames.p90.toFixed(1)} ms`);
    await page.locator('button', { hasText: 'Pause' }).click();
    await page.waitForFunction(() => !/gpu sweep/.test(document.getElementById('hud')?.textContent ?? '') && document.documentElement.dataset.ready === '1', null, { timeout: 30000 });
    await page.waitForTimeout(500);
    const wasm = await canvasPixels(page);
    await page.evaluate(() => globalThis.cloudview.view.setLiveShading(true));
    await page.waitForFunction(() => /gpu sweep/.test(document.getElementById('hud')?.textContent ?? '') && document.documentElement.dataset.ready === '1', null, { timeout: 30000 });
    await page.waitForTimeout(500);
    const gpu = await canvasPixels(page);
    const d = diffImage(wasm, gpu);
    let max = 0, sum = 0;
    for (const v of d) { max = Math.max(max, v); sum += v; }
    console.log(`# GPU-swept vs wasm-shaded frame of the same field: max ${max}, mean ${(sum / d.length).toFixed(3)} levels`);
    assert.ok(cloudFraction(gpu) > 0.003, 'a cloud on screen');
    // T differs at float rounding; the wasm path stores it as RG16F half floats (~1e-3 relative)
    assert.ok(max <= 4 && sum / d.length < 0.2, `max ${max}, mean ${sum / d.length}`);
  });

  test('a bad sim link is refused by name', async () => {
    const page = await b.page(W, H);
    await page.goto(b.base + '#src=sim:storm');
    await page.waitForFunction(() => (document.getElementById('notices')?.textContent ?? '') + (document.getElementById('banner')?.textContent ?? '') !== '', null, { timeout: 30000 });
    const text = await page.evaluate(() => document.getElementById('notices').textContent + document.getElementById('banner').textContent);
    assert.match(text, /unknown simulation case "storm"/);
  });
});
