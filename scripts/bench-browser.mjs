// Render-side benchmark in headless Chromium (SwiftShader, so CPU-bound: compare rows, not
// absolute numbers): frame ms against slice count on a 128^3 grid, what the half-resolution
// texture level saves and costs (PSNR), and the re-shade time while dragging the light; then
// the physical model's sun sweep on the GPU (src/render/gpu-sweep.ts) against the wasm sweep
// (browser-sweep.json / .md; --sweep-only runs just that part); and the page's simulation
// (browser-simulate.json / .md; --sim-only): frame times of camera moves while the thermal LES
// runs (GPU sweep) and while it is paused (wasm shading), at --size.
//   node scripts/bench-browser.mjs [--size WxH] [--out DIR] [--sweep-only | --sim-only]
import { mkdirSync, writeFileSync } from 'node:fs';
import { join } from 'node:path';
import { launch, waitReady, haveChromium } from '../tests/browser/harness.mjs';
import { openSweepPage } from '../tests/browser/gpu-sweep-page.mjs';

const arg = (name, fallback) => {
  const i = process.argv.indexOf(name);
  return i > 0 ? process.argv[i + 1] : fallback;
};
const [W, H] = arg('--size', '480x360').split('x').map(Number);
const outDir = arg('--out', 'bench/results');
if (!haveChromium) {
  console.error('bench-browser: skipped: /usr/bin/chromium not found (apt-get install chromium)');
  process.exit(process.argv.includes('--require') ? 1 : 0);
}

/** GPU vs wasm sweep, median ms, on the procedural cloud at 64^3 and 128^3, two suns. */
async function sweepBench() {
  const page = await openSweepPage(h);
  const lights = [{ kind: 'directional', xyz: [0.3, 0.2, 1] }, { kind: 'directional', xyz: [1, 0.4, 0.3] }];
  const rows = [];
  for (const [n, repeats] of [[64, 9], [128, 5]]) {
    const r = await page.evaluate(([n, k, l]) => window.sweepPage.bench(n, k, l), [n, repeats, lights]);
    if (!r) throw new Error('bench-browser: no GPU sweep (EXT_color_buffer_float or OES_texture_float_linear missing)');
    rows.push(...r);
  }
  if (page.errors.length) throw new Error(`bench-browser: page errors: ${page.errors.join('; ')}`);
  await page.context().close();
  const md = ['Sun sweep of the physical model (sigma_t 30, procedural cloud), median ms in headless Chromium: the GPU numbers are '
    + 'SwiftShader (WebGL2 on the CPU), not a GPU. wasm: the cv_shade_physical call (Core.shadePhysical\'s ms). GPU: '
    + 'GpuSweep.sweep() until a one-texel readback of T returns (one draw per slab, plus one per z layer for a sun along x). '
    + 'Upload: the R32F density (clamp, texSubImage3D, one-texel readback).', '',
    '| grid | sun (sweep axis) | wasm ms | GPU ms | GPU / wasm | density upload ms |', '|---|---|---:|---:|---:|---:|',
    ...rows.map((r) => `| ${r.n}^3 | ${r.light.join(',')} (${r.axis}) | ${r.wasmMs.toFixed(1)} | ${r.gpuMs.toFixed(1)} | ${(r.gpuMs / r.wasmMs).toFixed(2)} | ${r.uploadMs.toFixed(1)} |`)].join('\n');
  console.log(md);
  mkdirSync(outDir, { recursive: true });
  writeFileSync(join(outDir, 'browser-sweep.json'), JSON.stringify({ date: new Date().toISOString(), renderer: 'SwiftShader', rows }, null, 1) + '\n');
  writeFileSync(join(outDir, 'browser-sweep.md'), md + '\n');
}

/** Camera moves (one orbit step per animation frame) while the simulation runs and paused. */
async function simBench() {
  const page = await h.page(W, H);
  await page.goto(h.base + '#src=sim:thermal');
  await page.waitForFunction(() => /cloud cover 0\.0*[1-9]/.test(document.getElementById('hud')?.textContent ?? ''), null, { timeout: 90000, polling: 250 });
  await page.waitForTimeout(3000);
  const orbit = () => page.evaluate(async () => {
    const v = globalThis.cloudview.view, c0 = v.state.camera, dt = [];
    let last = await new Promise((r) => requestAnimationFrame(r));
    for (let i = 0; i < 60; i++) {
      const a = i * 0.03;
      v.setState({ camera: [c0[0] * Math.cos(a) - c0[1] * Math.sin(a), c0[0] * Math.sin(a) + c0[1] * Math.cos(a), c0[2]] });
      const t = await new Promise((r) => requestAnimationFrame(r));
      dt.push(t - last);
      last = t;
    }
    dt.sort((x, y) => x - y);
    return { median: dt[30], p90: dt[54], shadeMs: v.stats.shadeMs, shadeGpu: v.stats.shadeGpu };
  });
  const hudLine = async (re) => ((await page.locator('#hud').textContent()).split('\n').find((l) => re.test(l)) ?? '').trim();
  const running = await orbit();
  const simRate = await hudLine(/steps\/s/);
  await page.locator('button', { hasText: 'Pause' }).click();
  await page.waitForFunction(() => document.documentElement.dataset.ready === '1' && !/gpu sweep/.test(document.getElementById('hud')?.textContent ?? ''), null, { timeout: 60000 });
  const paused = await orbit();
  await page.context().close();
  const fps = (ms) => (1000 / ms).toFixed(0);
  const md = [`The page's simulation (thermal 32x32x48) at ${W}x${H} in headless Chromium: SwiftShader (WebGL2 on the CPU), not a GPU; `
    + 'the simulation worker and the shading worker share the same 2 cores. Frame: the time between animation frames while the camera orbits one step per frame (median, 90th percentile of 60).', '',
    '| state | shading | frame ms (median) | fps | p90 ms | last shade ms |', '|---|---|---:|---:|---:|---:|',
    `| running (${simRate.replace(/\s+/g, ' ')}) | ${running.shadeGpu ? 'GPU sweep (queue time), octave MS' : 'wasm'} | ${running.median.toFixed(1)} | ${fps(running.median)} | ${running.p90.toFixed(1)} | ${running.shadeMs.toFixed(1)} |`,
    `| paused | ${paused.shadeGpu ? 'GPU sweep' : 'wasm, MS volume'} | ${paused.median.toFixed(1)} | ${fps(paused.median)} | ${paused.p90.toFixed(1)} | ${paused.shadeMs.toFixed(1)} |`].join('\n');
  console.log(md);
  mkdirSync(outDir, { recursive: true });
  writeFileSync(join(outDir, 'browser-simulate.json'), JSON.stringify({ date: new Date().toISOString(), renderer: 'SwiftShader', size: [W, H], running, paused, simRate }, null, 1) + '\n');
  writeFileSync(join(outDir, 'browser-simulate.md'), md + '\n');
}

const h = await launch();
try {
  const sweepOnly = process.argv.includes('--sweep-only'), simOnly = process.argv.includes('--sim-only');
  if (!sweepOnly && !simOnly) await renderBench();
  if (!simOnly) await sweepBench();
  if (!sweepOnly) await simBench();
} finally {
  await h.close();
}

async function renderBench() {
  const page = await h.page(W, H);
  await page.goto(`${h.base}#src=sample:procedural128&camera=0,-3.2,1.4&light=40,30,30&jitter=0.5&slices=100&lod=1`);
  await waitReady(page, 180000);
  const result = await page.evaluate(async () => {
    const view = window.cloudview.view;
    const median = (xs) => { const s = [...xs].sort((a, b) => a - b); return s[s.length >> 1]; };
    const time = (choice, n = 7) => { view.drawNow(choice); const t = []; for (let i = 0; i < n; i++) t.push(view.drawNow(choice)); return median(t); };
    const pixels = (choice) => {
      view.drawNow(choice);
      const gl = view.canvas.getContext('webgl2');
      const px = new Uint8Array(gl.drawingBufferWidth * gl.drawingBufferHeight * 4);
      gl.readPixels(0, 0, gl.drawingBufferWidth, gl.drawingBufferHeight, gl.RGBA, gl.UNSIGNED_BYTE, px);
      return px;
    };
    const psnr = (a, b) => {
      let se = 0, n = 0;
      for (let i = 0; i < a.length; i += 4) for (let c = 0; c < 3; c++) { const d = a[i + c] - b[i + c]; se += d * d; n++; }
      return se === 0 ? Infinity : 10 * Math.log10((255 * 255) / (se / n));
    };
    const slices = [];
    const reference = pixels({ slices: 400, lod: 0 });
    for (const s of [20, 50, 100, 200, 400]) {
      slices.push({ slices: s, lod0Ms: time({ slices: s, lod: 0 }), lod1Ms: time({ slices: s, lod: 1 }),
        psnrVs400: psnr(pixels({ slices: s, lod: 0 }), reference), lod1PsnrVsLod0: psnr(pixels({ slices: s, lod: 1 }), pixels({ slices: s, lod: 0 })) });
    }
    // Re-shade while dragging: the view switches to half resolution when a full shade is slow.
    const shade = () => new Promise((resolve) => view.addEventListener('shade', (e) => resolve(e.detail), { once: true }));
    const drag = [];
    view.setDragging(true);
    for (let i = 0; i < 4; i++) {
      const p = shade();
      view.setLight({ kind: 'point', xyz: [40 * Math.cos(i), 40 * Math.sin(i), 30] });
      drag.push(await p);
    }
    const p = shade();
    view.setDragging(false);
    const release = await p;
    return { slices, drag, release, dims: view.stats.dims, textureBytes: view.stats.textureBytes };
  });
  const rows = result.slices.map((r) => `| ${r.slices} | ${r.lod0Ms.toFixed(1)} | ${r.lod1Ms.toFixed(1)} | ${(r.lod0Ms / r.lod1Ms).toFixed(2)} | ${r.psnrVs400.toFixed(1)} | ${r.lod1PsnrVsLod0.toFixed(1)} |`);
  const md = [`Frame ms in headless Chromium (SwiftShader, CPU), ${W}x${H}, procedural 128^3 grid:`, '',
    '| slices | full-res texture ms | half-res texture ms | speed-up | PSNR vs 400 slices (dB) | half-res PSNR vs full-res (dB) |',
    '|---:|---:|---:|---:|---:|---:|', ...rows, '',
    `Re-shade while dragging: ${result.drag.map((d) => `${d.ms.toFixed(0)} ms${d.half ? ' (half res ' + d.dims.join('x') + ')' : ''}`).join(', ')}; on release ${result.release.ms.toFixed(0)} ms at ${result.release.dims.join('x')}.`].join('\n');
  console.log(md);
  mkdirSync(outDir, { recursive: true });
  writeFileSync(join(outDir, 'browser-render.json'), JSON.stringify({ date: new Date().toISOString(), size: [W, H], ...result }, null, 1) + '\n');
  writeFileSync(join(outDir, 'browser-render.md'), md + '\n');
  await page.context().close();
}
