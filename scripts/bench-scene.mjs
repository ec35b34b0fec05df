// The scene of many clouds in headless Chromium (SwiftShader: WebGL2 on the CPU, so compare rows
// of one run, not absolute numbers): frame ms against the number of copies of a real cloud (the
// bundled Disney cloud, 1, 10 and 100 copies on a grid) with and without impostors; 10 copies
// with 0 to 8 distinct turns (each one more shading: shade ms, atlas bytes, frame ms); the
// impostor's image error against the full march of the same view, and how it grows as the
// camera turns away from where the impostor was captured (what IMPOSTOR_DEFAULTS.maxDeg is
// chosen from); then a real LES field (the RICO cumulus field in ../shared, when it is there, or
// --les FILE) drawn whole and split into its clouds. Writes bench/results/scene.json and scene.md.
//   node scripts/bench-scene.mjs [--size WxH] [--out DIR] [--repeats N] [--les FILE]
import { existsSync, mkdirSync, readFileSync, writeFileSync } from 'node:fs';
import { join } from 'node:path';
import { launch, waitReady, haveChromium } from '../tests/browser/harness.mjs';

const arg = (name, fallback) => {
  const i = process.argv.indexOf(name);
  return i > 0 ? process.argv[i + 1] : fallback;
};
const [W, H] = arg('--size', '480x300').split('x').map(Number);
const outDir = arg('--out', 'bench/results');
const repeats = Number(arg('--repeats', '5'));
if (!haveChromium) {
  console.error('bench-scene: skipped: /usr/bin/chromium not found (apt-get install chromium)');
  process.exit(process.argv.includes('--require') ? 1 : 0);
}

const median = (a) => { const s = [...a].sort((x, y) => x - y); return s.length % 2 ? s[(s.length - 1) / 2] : (s[s.length / 2 - 1] + s[s.length / 2]) / 2; };

const h = await launch();
const page = await h.page(W, H);
await page.goto(h.base + '#src=sample:wdas&clouds=whole');
await waitReady(page, 120000);

/** n copies of the cloud on a grid 2.5 world units apart (y up: the x-z plane), the camera
 * above and beside the grid so that every copy is in view. */
async function frames(n, impostors, single = false) {
  return page.evaluate(async ([n, impostors, repeats, single]) => {
    const v = globalThis.cloudview.view;
    const side = Math.ceil(Math.sqrt(n)), spacing = 2.5;
    const place = Array.from({ length: n }, (_, c) => ({ translate: [((c % side) - (side - 1) / 2) * spacing, 0, (Math.floor(c / side) - (side - 1) / 2) * spacing], scale: 1 }));
    const reach = Math.max(1.5, (side * spacing) / 2);
    v.setState({ place: single ? [] : place, clouds: 'whole', impostors, ground: true, camera: [reach * 1.2, reach * 1.3, reach * 2.2], target: [0, 0, 0], fov: 50 });
    // A re-shade (if any) has landed once the view is ready again.
    while (!v.ready) await new Promise((r) => setTimeout(r, 50));
    // Until every impostor is captured (at most 8 a frame), so that the frames timed draw them.
    for (let i = 0; i < 40; i++) { v.drawNow(); if (i > 0 && !(v.stats.scene?.captured > 0)) break; }
    const ms = [];
    for (let i = 0; i < repeats; i++) ms.push(v.drawNow());
    return { ms, scene: v.stats.scene };
  }, [n, impostors, repeats, single]);
}

const rows = [];
{
  // The baseline: the field itself, one volume, drawn by the single-volume renderer.
  const r = await frames(1, false, true);
  rows.push({ copies: 1, renderer: 'single volume', impostors: false, frameMs: median(r.ms), samples: r.ms, instances: 0, impostorsDrawn: 0 });
}
for (const n of [1, 10, 100]) {
  for (const impostors of [false, true]) {
    const r = await frames(n, impostors);
    rows.push({ copies: n, renderer: 'scene', impostors, frameMs: median(r.ms), samples: r.ms, instances: r.scene?.instances ?? 0, impostorsDrawn: r.scene?.impostors ?? 0 });
    console.error(`bench-scene: ${n} copies, impostors ${impostors}: ${median(r.ms).toFixed(1)} ms (${r.scene?.impostors ?? 0} impostors)`);
  }
}

/** Ten copies on the grid with k distinct turns (copy c turned by (c mod (k + 1)) 360 / (k + 1)
 * degrees about y): each turn is one more shading of the field (shade ms, atlas bytes). */
const turned = [];
for (const k of [0, 1, 3, 8]) {
  const r = await page.evaluate(async ([k, repeats]) => {
    const v = globalThis.cloudview.view;
    const n = 10, side = Math.ceil(Math.sqrt(n)), spacing = 2.5;
    const place = Array.from({ length: n }, (_, c) => ({ translate: [((c % side) - (side - 1) / 2) * spacing, 0, (Math.floor(c / side) - (side - 1) / 2) * spacing],
      scale: 1, ...(c % (k + 1) ? { turn: (c % (k + 1)) * (360 / (k + 1)) } : {}) }));
    const reach = Math.max(1.5, (side * spacing) / 2);
    v.setState({ place, clouds: 'whole', impostors: false, ground: true, camera: [reach * 1.2, reach * 1.3, reach * 2.2], target: [0, 0, 0], fov: 50 });
    await new Promise((r) => setTimeout(r, 50));
    while (!v.ready) await new Promise((r) => setTimeout(r, 50));
    const ms = [];
    for (let i = 0; i < repeats; i++) ms.push(v.drawNow());
    return { ms, scene: v.stats.scene, shadeMs: v.stats.shadeMs };
  }, [k, repeats]);
  turned.push({ turns: k, shadings: r.scene?.shadings ?? 0, shadeMs: r.shadeMs, textureBytes: r.scene?.textureBytes ?? 0, frameMs: median(r.ms), samples: r.ms });
  console.error(`bench-scene: 10 copies, ${k} turns: shade ${r.shadeMs?.toFixed(0)} ms, ${((r.scene?.textureBytes ?? 0) / 2 ** 20).toFixed(1)} MiB, frame ${median(r.ms).toFixed(1)} ms`);
}

/** One far copy: the impostor's image against the full march, as the camera turns about the
 * copy's centre by `deg` after the capture. Error: RMSE of 8-bit sRGB over the pixels where
 * either image differs from the background, and the largest difference. */
async function impostorError(deg) {
  return page.evaluate(async (deg) => {
    const v = globalThis.cloudview.view, gl = v.canvas.getContext('webgl2');
    const grab = () => { const w = gl.drawingBufferWidth, hh = gl.drawingBufferHeight, px = new Uint8Array(w * hh * 4); gl.readPixels(0, 0, w, hh, gl.RGBA, gl.UNSIGNED_BYTE, px); return px; };
    // 40 world units away in a 20 degree view: the cloud's bounding sphere spans ~40 pixels of
    // radius at 480 pixels, under the 48 that make an impostor.
    const eye0 = [8, 10, 38];
    v.setState({ place: [{ translate: [0, 0, 0], scale: 1 }], clouds: 'whole', impostors: true, camera: eye0, target: [0, 0, 0], fov: 20 });
    while (!v.ready) await new Promise((r) => setTimeout(r, 50));
    v.drawNow();
    // Turn the camera about the cloud's centre (y up) by deg.
    const a = (deg * Math.PI) / 180;
    const eye = [eye0[0] * Math.cos(a) + eye0[2] * Math.sin(a), eye0[1], -eye0[0] * Math.sin(a) + eye0[2] * Math.cos(a)];
    const opts = v.impostorOptions, saved = { ...opts };
    opts.maxDeg = 1e9; // keep the impostor captured at eye0
    v.setState({ camera: eye });
    v.drawNow();
    const imp = grab(), impostors = v.stats.scene?.impostors ?? 0;
    v.setState({ impostors: false });
    v.drawNow();
    const full = grab();
    Object.assign(opts, saved);
    const bg = [full[0], full[1], full[2]];
    let se = 0, n = 0, max = 0;
    for (let i = 0; i < full.length; i += 4) {
      const differs = (px) => Math.abs(px[i] - bg[0]) + Math.abs(px[i + 1] - bg[1]) + Math.abs(px[i + 2] - bg[2]) > 6;
      if (!differs(full) && !differs(imp)) continue;
      for (let c = 0; c < 3; c++) { const d = imp[i + c] - full[i + c]; se += d * d; max = Math.max(max, Math.abs(d)); }
      n += 3;
    }
    return { rmse: Math.sqrt(se / Math.max(1, n)), max, pixels: n / 3, impostors };
  }, deg);
}

const errors = [];
for (const deg of [0, 1, 2, 4, 8, 16]) {
  const e = await impostorError(deg);
  errors.push({ deg, ...e });
  console.error(`bench-scene: impostor turned ${deg} deg: RMSE ${e.rmse.toFixed(2)} /255 over ${e.pixels} px (max ${e.max}, ${e.impostors} impostors)`);
}
/** A real field of separate clouds (an LES dump), whole and split, impostors on and off. */
const lesFile = arg('--les', join('..', 'shared', 'data', 'real', 'les_at3d', 'rico122x106x39.txt'));
const les = [];
if (existsSync(lesFile)) {
  const r = await page.evaluate(async ([name, bytes, repeats]) => {
    const v = globalThis.cloudview.view;
    v.setState({ place: [], ground: null, impostors: true });
    await v.load(new File([new Uint8Array(bytes)], name));
    const settle = async (st) => {
      v.setState(st);
      await new Promise((r) => setTimeout(r, 50));
      while (!v.ready) await new Promise((r) => setTimeout(r, 50));
      for (let i = 0; i < 40; i++) { v.drawNow(); if (i > 0 && !(v.stats.scene?.captured > 0)) break; }
    };
    const out = [];
    for (const [label, st] of [['whole (one volume)', { clouds: 'whole' }], ['split, impostors off', { clouds: 'auto', impostors: false }], ['split, impostors on', { clouds: 'auto', impostors: true }]]) {
      await settle(st);
      const ms = [];
      for (let i = 0; i < repeats; i++) ms.push(v.drawNow());
      out.push({ label, ms, scene: v.stats.scene, ground: v.groundShown });
    }
    return out;
  }, [lesFile.split('/').pop(), Array.from(readFileSync(lesFile)), repeats]);
  for (const x of r) {
    les.push({ label: x.label, frameMs: median(x.ms), samples: x.ms, instances: x.scene?.instances ?? 0, impostorsDrawn: x.scene?.impostors ?? 0, ground: x.ground });
    console.error(`bench-scene: ${lesFile}: ${x.label}: ${median(x.ms).toFixed(1)} ms`);
  }
}
if (page.errors.length) throw new Error(`bench-scene: page errors: ${page.errors.join('; ')}`);
await page.context().close();
await h.close();

const base = rows[0].frameMs;
const md = [`Scene of copies of the Disney cloud (sample:wdas, ms volume, sky and ground on), ${W}x${H}, median of ${repeats} frames `
  + '(CloudView.drawNow: one pixel read back) in headless Chromium. SwiftShader: WebGL2 on the CPU, not a GPU.', '',
  '| copies | renderer | impostors | instances | drawn as impostors | frame ms | vs single volume |', '|---:|---|---|---:|---:|---:|---:|',
  ...rows.map((r) => `| ${r.copies} | ${r.renderer} | ${r.impostors ? 'on' : 'off'} | ${r.instances} | ${r.impostorsDrawn} | ${r.frameMs.toFixed(1)} | ${(r.frameMs / base).toFixed(2)} |`),
  '', 'Turned copies: the 10 copies above (impostors off), k distinct turns about the vertical; each turn shades the field once more (the light as that copy sees it) '
  + 'and adds its tiles to the atlas. Shade: the worker\'s time for all the shadings (wasm, one thread).', '',
  '| distinct turns | shadings | shade ms | scene texture MiB | frame ms |', '|---:|---:|---:|---:|---:|',
  ...turned.map((r) => `| ${r.turns} | ${r.shadings} | ${r.shadeMs.toFixed(0)} | ${(r.textureBytes / 2 ** 20).toFixed(1)} | ${r.frameMs.toFixed(1)} |`),
  '', 'Impostor error: one cloud 40 world units away (20 degree field of view), its impostor captured, the camera then turned about the cloud by the angle; '
  + 'against the full march of the same view: RMSE and largest difference of 8-bit sRGB over the pixels where either image is not background.', '',
  '| turned (deg) | RMSE (/255) | max | pixels |', '|---:|---:|---:|---:|',
  ...errors.map((e) => `| ${e.deg} | ${e.rmse.toFixed(2)} | ${e.max} | ${e.pixels} |`),
  ...(les.length ? ['', `A real LES field: ${lesFile.split('/').pop()} at the page's defaults (its first view, the ground with the clouds' shadows when split), same size and renderer.`, '',
    '| drawn | instances | drawn as impostors | frame ms | vs whole |', '|---|---:|---:|---:|---:|',
    ...les.map((r) => `| ${r.label} | ${r.instances} | ${r.impostorsDrawn} | ${r.frameMs.toFixed(1)} | ${(r.frameMs / les[0].frameMs).toFixed(2)} |`)] : [])].join('\n');
console.log(md);
mkdirSync(outDir, { recursive: true });
writeFileSync(join(outDir, 'scene.json'), JSON.stringify({ date: new Date().toISOString(), renderer: 'SwiftShader', size: [W, H], rows, turned, impostorError: errors, les }, null, 1) + '\n');
writeFileSync(join(outDir, 'scene.md'), md + '\n');
