// Shared by the browser tests of the physical shaders (flashes, haze, ground-shadow, scene,
// reference): Chromium with the core and a server of dist/ (the modules' origin for
// scene-page.mjs's blank page), the CPU reference of a page view (Core.renderPhysical on the
// same half-float values as the page's RG16F texels), one VolumeRenderer frame in a fresh page,
// and writing images to PNG files.
import assert from 'node:assert/strict';
import { join } from 'node:path';
import { writeFileSync, mkdtempSync, mkdirSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { root, core, tempDir } from '../helpers.mjs';
import { launch, canvasPixels } from './harness.mjs';
import { psnr, flipToRgb } from './util.mjs';
import { scenePage } from './scene-page.mjs';

const dist = (...p) => import(join(root, 'dist', ...p));
const { quantizeHalf, quantizeHalfSigned } = await dist('render', 'half.js');
const { toneMapRgb8 } = await dist('render', 'tonemap.js');
const { encodePng } = await dist('cli', 'png.js');

/** dist/ modules the tests load by name (mod.texture, mod.atlas, ...). */
const MODULES = {
  texture: ['render', 'volume-texture.js'], half: ['render', 'half.js'], tonemap: ['render', 'tonemap.js'],
  atlas: ['scene', 'atlas.js'], instances: ['scene', 'instances.js'], clouds: ['core', 'clouds.js'],
  grid: ['formats', 'grid.js'], procedural: ['formats', 'procedural.js'], cloudview: ['core', 'cloudview.js'],
  png: ['cli', 'png.js'],
  placement: ['scene', 'placement.js'],
};

/** Launches Chromium, loads the core and starts a server of dist/ on a free port. Returns
 * { b, c, server, base, mod (the named dist/ modules), close() }. */
export async function startPhysical(names) {
  const b = await launch();
  let server;
  try {
    const c = await core();
    const { startServer } = await import(join(root, 'scripts', 'serve.mjs'));
    server = await startServer(0, '127.0.0.1', join(root, 'dist'));
    const base = `http://127.0.0.1:${server.address().port}/`;
    const mod = {};
    for (const name of names) mod[name] = await dist(...MODULES[name]);
    return {
      b, c, server, base, mod,
      async close() { await b.close(); await new Promise((r) => server.close(r)); },
    };
  } catch (e) {
    await b.close();
    if (server) await new Promise((r) => server.close(r));
    throw e;
  }
}

/** Density of spherical blobs [i, j, k, r] (voxels) in a grid: 1 - (d/r)^2 inside each. */
export function blobs(D, list) {
  const rho = new Float32Array(D[0] * D[1] * D[2]);
  for (let k = 0, q = 0; k < D[2]; k++) for (let j = 0; j < D[1]; j++) for (let i = 0; i < D[0]; i++, q++) {
    let v = 0;
    for (const [x, y, z, r] of list) { const d = Math.hypot(i - x, j - y, k - z) / r; if (d < 1) v = Math.max(v, 1 - d * d); }
    rho[q] = v;
  }
  return rho;
}

/**
 * Core.renderPhysical's linear RGB (rows from the top) of the page's view (camera, DrawParams)
 * from the same half-float density and T (and multiscatter volume) as the page's texels.
 * opts: medium and background (default: params'), spacing, multiscatter, sky (with groundLevel).
 */
export function cpuPhysicalLinear(c, density, T, dims, camera, params, W, H, opts = {}) {
  const { medium = params.medium, background = params.background, spacing, multiscatter, sky } = opts;
  const view = { eye: camera.eye, target: camera.target, up: camera.up, fovDeg: camera.fovDeg, slices: params.slices,
    jitter: params.jitter, lightColor: params.lightColor, lightIntensity: params.lightIntensity, background };
  return c.renderPhysical(quantizeHalf(density), quantizeHalf(T), dims, view, medium, W, H, spacing,
    multiscatter ? quantizeHalfSigned(multiscatter) : undefined, sky).rgb;
}

/** The same, tone-mapped with the shaders' operator at params.exposure: 8-bit RGB rows from the top. */
export function cpuPhysical(c, density, T, dims, camera, params, W, H, opts) {
  return toneMapRgb8(cpuPhysicalLinear(c, density, T, dims, camera, params, W, H, opts), params.exposure);
}

/** Draws once with VolumeRenderer and DrawParams in a fresh blank W x H page of `base`; returns
 * the canvas pixels { w, h, data } (RGBA, bottom-up). No page errors. */
export async function drawOnce(b, base, W, H, dims, texels, camera, params, spacing) {
  const page = await scenePage(b, base, W, H);
  await page.evaluate(async ([dims, texels, camera, params, spacing]) => {
    const { VolumeRenderer } = await import('/render/renderer.js');
    const canvas = document.getElementById('view');
    const gl = canvas.getContext('webgl2', { antialias: false, preserveDrawingBuffer: true, alpha: false });
    const r = new VolumeRenderer(gl);
    r.setVolume(dims, Uint16Array.from(texels), spacing ?? undefined);
    r.draw(camera, params, canvas.width, canvas.height);
    gl.finish();
  }, [dims, Array.from(texels), camera, params, spacing ?? null]);
  const img = await canvasPixels(page);
  assert.deepEqual(page.errors, []);
  await page.context().close();
  return img;
}

/** Writes W x H images { label: RGB rows from the top, or RGBA bottom-up } to
 * dir/name.label.png and says where in a diagnostic. */
export function writeImages(t, dir, name, images, W, H) {
  mkdirSync(dir, { recursive: true });
  for (const [label, data] of Object.entries(images)) {
    const rgb = data.length === W * H * 3 ? data : flipToRgb({ w: W, h: H, data });
    writeFileSync(join(dir, `${name}.${label}.png`), encodePng(W, H, rgb));
  }
  t.diagnostic(`images written to ${dir}`);
}

/** keep(t, name, images, failed): writes the images of a failed check to a new temporary folder
 * `prefix`*, and every check's to $`envVar` when that is set. */
export function imageKeeper(envVar, prefix, W, H) {
  return (t, name, images, failed) => {
    if (!failed && !process.env[envVar]) return;
    writeImages(t, process.env[envVar] || mkdtempSync(join(tmpdir(), prefix)), name, images, W, H);
  };
}

/** PSNR of the GPU image against the CPU reference (RGB rows from the top) with a diagnostic;
 * both images go to a temporary folder when under `min` dB, or always when $keepEnv is set
 * (keepEnv null: only then). Asserts at least `min` dB; returns psnr's result. */
export function checkPsnr(t, name, gpu, cpu, W, H, min, keepEnv = 'CLOUDVIEW_KEEP_IMAGES') {
  const r = psnr(gpu, cpu);
  t.diagnostic(`${name}: PSNR ${r.db.toFixed(1)} dB over RGB, ${r.off} of ${gpu.length} channel values differ, max |diff| ${r.max}`);
  if (!(r.db >= min) || (keepEnv && process.env[keepEnv])) writeImages(t, tempDir(), name, { gpu, cpu }, W, H);
  assert.ok(r.db >= min, `${name}: PSNR ${r.db.toFixed(2)} dB < ${min} dB`);
  return r;
}
