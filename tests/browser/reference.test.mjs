// The WebGL2 ray-slicer against the CPU reference renderer (Core.render, wasm/render.c): the
// same grid, shading, view and quantization, drawn in the page (SwiftShader) and in Node;
// the two 8-bit RGB images must agree to a high PSNR.
//
// Why the images can differ at all: the shader marches in float32 where the reference uses
// doubles (ray directions, sample positions t_m = (m + j) ds, texel coordinates, the box
// entry that picks the first sample m0, the pow() of the opacity correction), and the GPU's
// trilinear filter of the RG8 texture works at the sampler's own precision (hardware often
// uses fixed-point weights of 8 or so fractional bits). Both sides sample the same 8-bit
// density and light (quantize8 here, packRG8 in the worker) and round the result to 8 bits
// the same way, so what is left is a few channel values off by one (rounding at a .5
// boundary) or a few levels (a sample that lands on the other side of the box entry or the
// early-termination threshold).
//
// Threshold: measured 85 and 97 dB for the two views below (SwiftShader in Debian's
// Chromium: all but a handful of the 147456 channel values exact); 84.9 and 95.0 dB since thick
// steps are marched in parts (substeps in wasm/render.c, the same on both sides). Genuine mismatches score
// far lower on the first view (measured by perturbing the CPU side): a missing y flip 18 dB,
// the fov off by 0.5 degree 35 dB, the pixel centres shifted by half a pixel 39 dB, jitter 0
// instead of 0.5 41 dB, the light 2 units off 41 dB, a white light instead of the page's
// colour 41 dB, 90 or 101 slices instead of 100 43 and 46 dB; skipping the 8-bit
// quantization on the CPU side gives 61 dB. 50 dB catches all the sample-position, camera
// and shading errors and leaves ~35 dB of margin for another rasterizer's precision.
import { test, describe, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { readFileSync } from 'node:fs';
import { join } from 'node:path';
import { root, fixtures, core, readNrrdFile } from '../helpers.mjs';
import { launch, waitReady, canvasPixels } from './harness.mjs';
import { skipNoChromium, cloudFraction, psnr, flipToRgb } from './util.mjs';
import { startPhysical, cpuPhysical as cpuReference, drawOnce, checkPsnr } from './physical-page.mjs';

const { boxHalf } = await import(join(root, 'dist', 'core', 'voxel-size.js'));

const MIN_PSNR_DB = 50;
const W = 256, H = 192;

const rgba = (rgb) => Array.from({ length: (rgb.length / 3) * 4 }, (_, i) => (i % 4 === 3 ? 255 : rgb[(i >> 2) * 3 + (i % 4)]));

describe('WebGL vs CPU reference', { skip: skipNoChromium }, () => {
  let b, c, mod;
  before(async () => {
    b = await launch();
    c = await core();
    mod = {
      procedural: await import(join(root, 'dist', 'formats', 'procedural.js')),
      cloudview: await import(join(root, 'dist', 'core', 'cloudview.js')),
      transfer: await import(join(root, 'dist', 'view', 'transfer.js')),
      png: await import(join(root, 'dist', 'cli', 'png.js')),
    };
  });
  after(async () => { await b?.close(); });

  /** Opens the page on `fragment`, optionally loads a grid file into it, draws once more
   * synchronously and returns the page's image and the state and background it used. */
  async function gpuImage(fragment, file) {
    const page = await b.page(W, H);
    await page.goto(b.base + '#' + fragment);
    await waitReady(page);
    if (file) {
      // The link's camera, up axis and light stay for this file (keep): a new file resets them otherwise.
      await page.evaluate(([bytes, name]) => cloudview.view.load({ bytes: new Uint8Array(bytes), name }, undefined, false,
        { keep: { camera: true, up: true, zscale: true, light: true } }), [Array.from(file.bytes), file.name]);
      await waitReady(page);
    }
    const { state, background, dims } = await page.evaluate(() => {
      cloudview.view.drawNow();
      // The page gives CloudView no background, so this is the constructor's default.
      return { state: cloudview.view.state, background: cloudview.view.background, dims: cloudview.view.stats.dims };
    });
    const img = await canvasPixels(page);
    assert.deepEqual(page.errors, []);
    await page.context().close();
    assert.deepEqual([img.w, img.h], [W, H]);
    assert.ok(Array.isArray(background) && background.length === 3, 'the view\'s background colour');
    return { img, state, background, dims };
  }

  /** The same view on the CPU: transfer function, shading, 8-bit quantization, Core.render. */
  function cpuImage(values, dims, state, background) {
    const { applyTransfer } = mod.transfer;
    const { quantize8 } = mod.cloudview;
    const density = applyTransfer(state.tf, values); // the worker's step; the unit ramp is clamp(v, 0, 1)
    c.sanitize(density);
    const shaded = c.shadeThesis(density, dims, state.light, state.order);
    const up = state.up === 'y' ? [0, 1, 0] : [0, 0, 1];
    assert.equal(typeof state.slices, 'number', 'a fixed slice count');
    const view = { eye: state.camera, target: state.target, up, fovDeg: state.fov, slices: state.slices,
      jitter: state.jitter, lightColor: state.color, lightIntensity: state.intensity, background };
    // The texture holds round(clamp(x) * 255) of density and of the light fraction I.
    const image = c.render(quantize8(density), quantize8(shaded.intensity), dims, view, W, H);
    return mod.png.toRgb8(image.rgb);
  }

  function compare(t, name, gpu, cpu) {
    t.diagnostic(`${name}: cloud covers ${(100 * cloudFraction({ w: W, h: H, data: rgba(gpu) })).toFixed(1)}% of the image`);
    checkPsnr(t, name, gpu, cpu, W, H, MIN_PSNR_DB, null); // images kept only when under the bound
  }

  test('procedural 64^3 sample, point light', async (t) => {
    const fragment = 'model=thesis&src=sample:procedural&light=40,30,10&camera=0,-3.5,1.5&target=0,0,0&up=z&fov=50&slices=100&jitter=0.5';
    const { img, state, background } = await gpuImage(fragment);
    assert.ok(cloudFraction(img) > 0.2, 'the cloud fills a good part of the view');
    assert.deepEqual(state.light, { kind: 'point', xyz: [40, 30, 10] });
    const values = mod.procedural.proceduralCloud(64, 64, 64, 7); // DEFAULT_SAMPLES.procedural
    compare(t, 'procedural', flipToRgb(img), cpuImage(values, [64, 64, 64], state, background));
  });

  test('non-cubic grid (64x32x16), sun, y up, off-centre target, coloured light', async (t) => {
    const path = join(fixtures, 'grids', 'cluster64x32x16.nrrd');
    const fragment = 'model=thesis&src=sample:procedural&sun=1,2,-3&camera=2.2,1.2,-2&target=0.1,0,0.05&up=y&fov=40&slices=80'
      + '&jitter=0.25&color=1,0.9,0.8&intensity=1.2';
    const { img, state, background, dims } = await gpuImage(fragment, { bytes: readFileSync(path), name: 'cluster64x32x16.nrrd' });
    assert.deepEqual(dims, [64, 32, 16]);
    assert.equal(state.up, 'y');
    assert.deepEqual(state.light, { kind: 'directional', xyz: [1, 2, -3] });
    assert.ok(cloudFraction(img) > 0.05, 'the cloud is in view');
    const grid = await readNrrdFile(path);
    compare(t, 'cluster64x32x16', flipToRgb(img), cpuImage(grid.data, grid.dims, state, background));
  });
});

// ---- the physical path: PHYSICAL_FRAGMENT_SHADER against cv_render_physical ----------------
// Same idea as above: the page's VolumeRenderer (dist/render/renderer.js, loaded as a module
// into a blank page on a server of dist/) draws with DrawParams.medium from an RG16F texture
// (packRG16F), and Core.renderPhysical draws the same view from the same half-float values
// (quantizeHalf); both tone-map with src/render/tonemap.ts's operator and round to 8 bits.
// The transmittance T only has to be the same on both sides (these tests are about the
// renderer, not a model): the thesis model's transmittance for the first view, and a march
// toward the sun (Beer-Lambert, trilinear density, quarter-voxel steps) for the second, whose
// deep shadows (T down to ~1e-8) exercise the octave sum's T^(c^i) and half-float subnormals.
//
// Where float32 meets double here: the same ray and sample positions as the thesis path, plus
// exp() of the optical depth, pow() of T for each octave and the HG denominator's sqrt(), all in
// float on the GPU; the tone map's exp() and sRGB pow() before the 8-bit rounding. Half-float
// texels are exact on both sides (the same bits), so what is left is again a few channel values
// a level or two off.
//
// Threshold: measured 91 and 100 dB for the two views below (SwiftShader in Debian's Chromium:
// 4 and 1 of 147456 channel values differ); 91.4 and 96.8 dB since thick steps are marched in
// parts, and 96.8 dB for the flat-voxel deck (on the CPU side, jitter 0.45 instead of 0.4 gives
// 53.6 dB there, 151 slices instead of 150 52.7 dB). Perturbing the CPU side of the first view: no sRGB
// curve 12 dB, ms off 24, 3 octaves instead of 4 39, exposure 1.05 39, the light 2 units off 43,
// fov 50.5 46, I +5% 47, background +0.01 47, g 0.55 49, albedo 0.88 51, ambient 0.16 53,
// occlusion q 0.6 53, octave c 0.55 54, 101 slices 56, jitter 0.4 56, sigma_t +5% 57, an 8-bit
// texture instead of half floats 69. Smooth radiance makes small errors score higher than on
// the thesis path, so this path's threshold is 60 dB: it catches every sample-position, camera,
// medium and tone-map error above and leaves ~30 dB for another rasterizer's precision.
const MIN_PHYSICAL_PSNR_DB = 60;
describe('WebGL vs CPU reference, physical radiance', { skip: skipNoChromium }, () => {
  let env, c, mod;
  before(async () => { ({ c, mod } = env = await startPhysical(['procedural', 'cloudview', 'texture'])); });
  after(async () => { await env?.close(); });

  /** Draws once with VolumeRenderer and DrawParams.medium in a blank page (RGBA, bottom-up). */
  async function gpuPhysical(dims, texels, camera, params, spacing) {
    const img = await drawOnce(env.b, env.base, W, H, dims, texels, camera, params, spacing);
    assert.deepEqual([img.w, img.h], [W, H]);
    return img;
  }

  function cpuPhysical(density, T, dims, camera, params, multiscatter, spacing) {
    // The page's sky (DrawParams.sky) on the CPU: the ground at the bottom of the box along up.
    const sky = params.sky ? { ...params.sky, groundLevel: -boxHalf(dims, spacing)[params.sky.up.findIndex((v) => v !== 0)] } : undefined;
    return cpuReference(c, density, T, dims, camera, params, W, H, { spacing, multiscatter, sky });
  }

  function compare(t, name, gpu, cpu) {
    t.diagnostic(`${name}: cloud covers ${(100 * cloudFraction({ w: W, h: H, data: rgba(gpu) })).toFixed(1)}% of the image`);
    return checkPsnr(t, name, gpu, cpu, W, H, MIN_PHYSICAL_PSNR_DB);
  }

  test('procedural 64^3, point light, defaults, thesis transmittance', async (t) => {
    const dims = [64, 64, 64];
    const density = mod.procedural.proceduralCloud(64, 64, 64, 7);
    c.sanitize(density);
    const light = { kind: 'point', xyz: [40, 30, 10] };
    const T = c.shadeThesis(density, dims, light, 'radix').transmittance; // a stand-in model
    const camera = { eye: [0, -3.5, 1.5], target: [0, 0, 0], up: [0, 0, 1], fovDeg: 50 };
    const params = { slices: 100, lod: 0, jitter: 0.5, lightColor: [1, 1, 1], lightIntensity: 1,
      background: [0.3, 0.45, 0.7], medium: { light }, exposure: 1 };
    const gpu = flipToRgb(await gpuPhysical(dims, mod.texture.packRG16F(density, T), camera, params));
    assert.ok(cloudFraction({ w: W, h: H, data: rgba(gpu) }) > 0.2, 'the cloud fills a good part of the view');
    compare(t, 'physical-procedural', gpu, cpuPhysical(density, T, dims, camera, params));
  });

  // The page's sky and ground behind a thin cloud (DrawParams.sky) against cv_render_physical_sky:
  // a camera a little above the box's bottom sees sky, cloud and ground.
  test('sky and ground behind the cloud (cv_render_physical_sky)', async (t) => {
    const dims = [48, 48, 24];
    const density = mod.procedural.proceduralCloud(48, 48, 24, 5);
    c.sanitize(density);
    const light = { kind: 'directional', xyz: [0.5, 0.3, 0.8] };
    const medium = { light, sigmaT: 8, albedo: 0.9, g: 0.6, irradiance: 3, ambient: 0.2 };
    const T = c.shadePhysical(density, dims, light, medium.sigmaT).transmittance;
    const camera = { eye: [0.4, -3.2, -0.2], target: [0, 0, 0.1], up: [0, 0, 1], fovDeg: 60 };
    const sky = { up: [0, 0, 1], zenith: [0.2, 0.35, 0.7], horizon: [0.6, 0.7, 0.8], groundAlbedo: [0.16, 0.16, 0.13] };
    const params = { slices: 80, lod: 0, jitter: 0.5, lightColor: [1, 0.95, 0.9], lightIntensity: 1,
      background: [0, 0, 0], medium, exposure: 1.2, sky };
    const gpu = flipToRgb(await gpuPhysical(dims, mod.texture.packRG16F(density, T), camera, params));
    const cpu = cpuPhysical(density, T, dims, camera, params);
    compare(t, 'physical-sky-ground', gpu, cpu);
    // sky above, ground below: the top row is bluer than the bottom row
    const px = (img, y) => { const o = 3 * (y * W + 2); return [img[o], img[o + 1], img[o + 2]]; };
    const top = px(cpu, 0), bottom = px(cpu, H - 1);
    assert.ok(top[2] > top[0] && bottom[2] <= bottom[0] + 2, `sky ${top} over ground ${bottom}`);
  });

  test('non-cubic grid (64x32x16), sun, y up, deep shadows, custom medium', async (t) => {
    const path = join(fixtures, 'grids', 'cluster64x32x16.nrrd');
    const grid = await readNrrdFile(path);
    const density = grid.data.slice();
    c.sanitize(density);
    const light = { kind: 'directional', xyz: [-2, 1, 1.5] }; // from the side and behind: shadows in view
    const medium = { light, sigmaT: 40, albedo: 0.95, g: 0.3, irradiance: 4, octaves: 3, octaveA: 0.6, octaveB: 0.55,
      octaveC: 0.45, ambient: 0.25, ambientOcclusion: 1 };
    const T = marchTransmittance(density, grid.dims, light, medium.sigmaT);
    let min = 1;
    for (const v of T) if (v > 0 && v < min) min = v;
    assert.ok(min < 1e-6, `deep shadows (min T ${min})`);
    const camera = { eye: [2.2, 1.2, -2], target: [0.1, 0, 0.05], up: [0, 1, 0], fovDeg: 40 };
    const params = { slices: 80, lod: 0, jitter: 0.25, lightColor: [1, 0.9, 0.8], lightIntensity: 1.2,
      background: [0.2, 0.3, 0.5], medium, exposure: 1.5 };
    const gpu = flipToRgb(await gpuPhysical(grid.dims, mod.texture.packRG16F(density, T), camera, params));
    assert.ok(cloudFraction({ w: W, h: H, data: rgba(gpu) }) > 0.05, 'the cloud is in view');
    compare(t, 'physical-cluster64x32x16', gpu, cpuPhysical(density, T, grid.dims, camera, params));
  });

  // Flat voxels (a forecast grid's proportions: 32 x 32 x 8 voxels of 1000 x 1000 x 50 m) at a
  // grazing angle, optically thick (up to ~40 per step): both sides take the ray's own step (one
  // thin level per sample, rayStep / ray_step) and march the thick steps in parts (substeps).
  test('flat voxels at a grazing angle, optically thick: ray step and substeps', async (t) => {
    const dims = [32, 32, 8], spacing = [1000, 1000, 50];
    const profile = [0, 0.3, 0.7, 1, 0.8, 0.5, 0.2, 0];
    const density = new Float32Array(32 * 32 * 8), T = new Float32Array(density.length);
    for (let k = 0, q = 0; k < 8; k++) for (let j = 0; j < 32; j++) for (let i = 0; i < 32; i++, q++) {
      const bx = Math.sin((Math.PI * (i + 0.5)) / 32), by = Math.sin((Math.PI * (j + 0.5)) / 32);
      density[q] = profile[k] * bx * by;
      T[q] = Math.exp(-(7 - k)); // lit steeply from above
    }
    const light = { kind: 'directional', xyz: [0.3, 0.2, 1] };
    const camera = { eye: [0.35, -3, 0.55], target: [0, 0, 0], up: [0, 0, 1], fovDeg: 40 };
    const params = { slices: 150, lod: 0, jitter: 0.4, lightColor: [1, 1, 1], lightIntensity: 1,
      background: [0.3, 0.45, 0.7], medium: { light, sigmaT: 2000 }, exposure: 1.5 };
    const gpu = flipToRgb(await gpuPhysical(dims, mod.texture.packRG16F(density, T), camera, params, spacing));
    assert.ok(cloudFraction({ w: W, h: H, data: rgba(gpu) }) > 0.2, 'the deck fills a good part of the view');
    compare(t, 'physical-flat-voxels', gpu, cpuPhysical(density, T, dims, camera, params, undefined, spacing));
  });

  // ms 'volume': the multiple-scattering volume (Core.shadeMultiscatter) in a second, RGBA16F
  // texture (M0, M1 vector; packRG16FWithVolume) against renderPhysical's multiscatter argument,
  // at a cloud's optical depth (sigma_t 300, albedo 0.99999, g 0.85), the sun low and behind
  // the cloud so that the view sees both the forward (M1 . w > 0) and the lit side.
  test('procedural 64^3, sun, ms volume (second texture, RGBA16F)', async (t) => {
    const dims = [64, 64, 64];
    const density = mod.procedural.proceduralCloud(64, 64, 64, 7);
    c.sanitize(density);
    const light = { kind: 'directional', xyz: [0.6, 0.7, 0.35] };
    const medium = { light, sigmaT: 300, albedo: 0.99999, g: 0.85, irradiance: 3, ms: 'volume', ambient: 0.05 };
    const T = c.shadePhysical(density, dims, light, medium.sigmaT).transmittance;
    const M = c.shadeMultiscatter(density, T, dims, light, medium.sigmaT, medium.albedo, medium.g, { level: 0 }).multiscatter;
    const camera = { eye: [0.5, -3.4, 1.2], target: [0, 0, 0], up: [0, 0, 1], fovDeg: 50 };
    const params = { slices: 100, lod: 0, jitter: 0.5, lightColor: [1, 1, 1], lightIntensity: 1,
      background: [0.3, 0.45, 0.7], medium, exposure: 1 };
    const gpu = flipToRgb(await gpuPhysical(dims, mod.texture.packRG16FWithVolume(density, T, M), camera, params));
    assert.ok(cloudFraction({ w: W, h: H, data: rgba(gpu) }) > 0.2, 'the cloud fills a good part of the view');
    compare(t, 'physical-ms-volume', gpu, cpuPhysical(density, T, dims, camera, params, M));
    // the volume term is there: without it (ms 0) the image is much darker
    const single = cpuPhysical(density, T, dims, camera, { ...params, medium: { ...medium, ms: false } });
    const r = psnr(gpu, single);
    t.diagnostic(`ms volume vs single scattering: ${r.db.toFixed(1)} dB`);
    assert.ok(r.db < 40, 'the multiple-scattering volume changes the image');
  });
});

/** The light's transmittance at each voxel centre: exp(-sigma_t * integral of rho) toward the
 * light, trilinear rho (clamp to edge) at quarter-voxel steps to the box's face. */
function marchTransmittance(rho, dims, light, sigmaT) {
  const [nx, ny, nz] = dims, h = 2 / Math.max(nx, ny, nz);
  const e = [nx * h / 2, ny * h / 2, nz * h / 2];
  const cl = (v, n) => (v < 0 ? 0 : v > n - 1 ? n - 1 : v);
  const at = (i, j, k) => rho[cl(i, nx) + nx * (cl(j, ny) + ny * cl(k, nz))];
  const tri = (x, y, z) => {
    const u = (x + e[0]) / h - 0.5, v = (y + e[1]) / h - 0.5, w = (z + e[2]) / h - 0.5;
    const i = Math.floor(u), j = Math.floor(v), k = Math.floor(w), fx = u - i, fy = v - j, fz = w - k;
    let s = 0;
    for (let q = 0; q < 8; q++) {
      const wt = (q & 1 ? fx : 1 - fx) * (q & 2 ? fy : 1 - fy) * (q & 4 ? fz : 1 - fz);
      if (wt) s += wt * at(i + (q & 1), j + ((q >> 1) & 1), k + ((q >> 2) & 1));
    }
    return s;
  };
  const T = new Float32Array(rho.length);
  const step = h / 4;
  for (let k = 0, q = 0; k < nz; k++) for (let j = 0; j < ny; j++) for (let i = 0; i < nx; i++, q++) {
    const p = [(i + 0.5) * h - e[0], (j + 0.5) * h - e[1], (k + 0.5) * h - e[2]];
    let d = light.kind === 'directional' ? [...light.xyz] : light.xyz.map((x, a) => x - p[a]);
    const len = Math.hypot(...d);
    d = d.map((x) => x / len);
    let tmax = light.kind === 'point' ? len : Infinity;
    for (let a = 0; a < 3; a++) {
      if (d[a] > 0) tmax = Math.min(tmax, (e[a] - p[a]) / d[a]);
      else if (d[a] < 0) tmax = Math.min(tmax, (-e[a] - p[a]) / d[a]);
    }
    let tau = 0;
    for (let t = step / 2; t < tmax; t += step) tau += tri(p[0] + t * d[0], p[1] + t * d[1], p[2] + t * d[2]) * step;
    T[q] = Math.exp(-sigmaT * tau);
  }
  return T;
}
