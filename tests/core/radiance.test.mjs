// The physical path's JS side: Core.renderPhysical (the medium array, defaults, errors, heap),
// the half-float texel conversion the RG16F texture and the CPU reference share, the tone map,
// and the shader source's constants against the core's.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { join } from 'node:path';
import { root, core } from '../helpers.mjs';

const cv = await import(join(root, 'dist', 'core', 'cloudview.js'));
const half = await import(join(root, 'dist', 'render', 'half.js'));
const tonemap = await import(join(root, 'dist', 'render', 'tonemap.js'));
const texture = await import(join(root, 'dist', 'render', 'volume-texture.js'));
const shaders = await import(join(root, 'dist', 'render', 'shaders.js'));

const sun = { kind: 'directional', xyz: [0, 0, 1] };

test('mediumArray: the documented layout and defaults', () => {
  assert.equal(cv.MEDIUM_DOUBLES, 15);
  assert.deepEqual([...cv.mediumArray({ light: sun })], [1, 0, 0, 1, 30, 0.9, 0.6, 3, 1, 4, 0.5, 0.5, 0.5, 0.15, 0.5]);
  const p = cv.mediumArray({ light: { kind: 'point', xyz: [40, 30, 10] }, ms: false, irradiance: 99 });
  assert.deepEqual([...p.subarray(0, 9)], [0, 40, 30, 10, 30, 0.9, 0.6, 7500, 0], 'a point light takes I (default E * 50^2)');
  const m = cv.mediumArray({ light: sun, sigmaT: 5, albedo: 1, g: -0.2, irradiance: 2, octaves: 8, octaveA: 0.1,
    octaveB: 0.2, octaveC: 0.3, ambient: 0, ambientOcclusion: 2 });
  assert.deepEqual([...m.subarray(4)], [5, 1, -0.2, 2, 1, 8, 0.1, 0.2, 0.3, 0, 2]);
  const t = cv.octaveTable({ light: sun });
  assert.deepEqual(t.weight, [1, 0.5, 0.25, 0.125]);
  assert.deepEqual(t.exponent, [1, 0.5, 0.25, 0.125]);
  assert.equal(cv.octaveTable({ light: sun, ms: false }).weight.length, 1);
});

test('renderPhysical: a slab lit from behind the camera matches the closed form', async () => {
  const c = await core();
  const dims = [16, 16, 2];
  const n = 16 * 16 * 2;
  const rho = new Float32Array(n).fill(0.2), T = new Float32Array(n).fill(1);
  const view = { eye: [0, 0, 3], target: [0, 0, 0], up: [0, 1, 0], slices: 400, background: [0, 0, 0] };
  const W = 5, H = 5;
  const r = c.renderPhysical(rho, T, dims, view, { light: sun, ms: false, ambient: 0 }, W, H);
  // The samples' steps add up to the slab's thickness (the first ends at its face, a last one
  // at the far face takes the rest: wasm/render.c, march_ray), so the discrete answer is the
  // continuous one.
  const p = c.phaseHG(-1, 0.6);
  assert.ok(Math.abs(p - 0.64 / (4 * Math.PI * 2.56 ** 1.5)) < 1e-15);
  const want = 0.9 * 3 * p * (1 - Math.exp(-30 * 0.2 * 0.25));
  const got = r.rgb[3 * (2 * W + 2)];
  assert.ok(Math.abs(got - want) < 1e-6 * want, `${got} vs ${want}`);
  assert.ok(r.ms >= 0);
});

test('renderPhysical: errors as CoreError, heap given back', async () => {
  const c = await core();
  const d = new Float32Array(64).fill(0.5), t = new Float32Array(64).fill(0.5);
  const view = { eye: [3, 2, 1], target: [0, 0, 0] };
  const before = c.exports.cv_sbrk(0);
  for (let i = 0; i < 20; i++) c.renderPhysical(d, t, [4, 4, 4], view, { light: sun }, 8, 8);
  assert.equal(c.exports.cv_sbrk(0), before);
  const bad = [[{ light: sun, g: 1 }, /CV_ERR_MEDIUM/], [{ light: sun, octaves: 9 }, /CV_ERR_MEDIUM/],
    [{ light: sun, sigmaT: -1 }, /CV_ERR_MEDIUM/], [{ light: { kind: 'directional', xyz: [0, 0, 0] } }, /CV_ERR_LIGHT/],
    [{ light: { kind: 'spot', xyz: [0, 0, 1] } }, /CV_ERR_KIND/], [{ light: sun, albedo: NaN }, /CV_ERR_MEDIUM/]];
  for (const [medium, re] of bad) {
    assert.throws(() => c.renderPhysical(d, t, [4, 4, 4], view, medium, 8, 8), (e) => e.name === 'CoreError' && re.test(e.message));
  }
  assert.throws(() => c.renderPhysical(d, t.subarray(1), [4, 4, 4], view, { light: sun }, 8, 8), /need 64 values/);
  assert.throws(() => c.renderPhysical(d, t, [4, 4, 4], view, { light: sun }, 0, 8), /CV_ERR_IMAGE/);
  assert.equal(c.exports.cv_sbrk(0), before);
});

test('halfBits / halfValue: exact binary16 rounding (ties to even, subnormals, limits)', () => {
  const cases = [[0, 0x0000], [1, 0x3c00], [0.5, 0x3800], [2 ** -14, 0x0400], [2 ** -24, 0x0001], [2 ** -25, 0x0000],
    [1.5 * 2 ** -25, 0x0001], [3 * 2 ** -25, 0x0002], [65504, 0x7bff], [65520, 0x7c00], [-2, 0xc000],
    [1 + 2 ** -11, 0x3c00], [1 + 3 * 2 ** -11, 0x3c02], [1 - 2 ** -12, 0x3c00], [1 / 3, 0x3555], [Infinity, 0x7c00]];
  for (const [x, h] of cases) assert.equal(half.halfBits(x), h, `halfBits(${x})`);
  assert.ok(Number.isNaN(half.halfValue(half.halfBits(NaN))));
  // Every finite non-negative half value round-trips, and rounding is to the nearest.
  for (let h = 0; h < 0x7c00; h++) assert.equal(half.halfBits(half.halfValue(h)), h);
  for (let i = 0; i < 20000; i++) {
    const x = Math.fround(Math.random() ** 8);
    const v = half.halfValue(half.halfBits(x));
    const h = half.halfBits(x), up = half.halfValue(h + 1), down = h > 0 ? half.halfValue(h - 1) : 0;
    assert.ok(Math.abs(v - x) <= Math.abs(up - x) && Math.abs(v - x) <= Math.abs(down - x), `nearest for ${x}`);
  }
  const q = half.quantizeHalf(new Float32Array([NaN, -1, 2, 0.1, 1e-9]));
  assert.deepEqual([...q].slice(0, 3), [0, 0, 1]);
  assert.ok(Math.abs(q[3] - 0.1) < 0.1 * 2 ** -11);
  assert.equal(q[4], 0);
  const packed = texture.packRG16F(new Float32Array([0.1, NaN]), new Float32Array([1e-5, 3]));
  assert.deepEqual([...packed], [half.halfBits(0.1), half.halfBits(1e-5), 0, 0x3c00]);
});

test('tone map: 1 - exp(-exposure L), then sRGB; bytes rounded', () => {
  assert.equal(tonemap.toneMap(0), 0);
  assert.equal(tonemap.toneMap(-1), 0);
  assert.equal(tonemap.toneMap(NaN), 0);
  assert.ok(Math.abs(tonemap.exposeLinear(1) - (1 - Math.exp(-1))) < 1e-15);
  assert.ok(Math.abs(tonemap.exposeLinear(0.5, 2) - (1 - Math.exp(-1))) < 1e-15);
  assert.equal(tonemap.srgbEncode(0.0031308), 12.92 * 0.0031308);
  assert.ok(Math.abs(tonemap.srgbEncode(0.5) - (1.055 * 0.5 ** (1 / 2.4) - 0.055)) < 1e-15);
  assert.equal(tonemap.srgbEncode(1), 1);
  assert.ok(tonemap.toneMap(1e9) <= 1);
  let last = -1;
  for (let L = 0; L < 20; L += 0.01) {
    const v = tonemap.toneMap(L);
    assert.ok(v >= last, 'monotonic');
    last = v;
  }
  assert.deepEqual([...tonemap.toneMapRgb8(new Float32Array([0, 1, 100]))], [0, Math.round(tonemap.toneMap(1) * 255), 255]);
  assert.throws(() => tonemap.toneMapRgb8(new Float32Array(3), -1), /exposure/);
});

test('the physical shader uses the core\'s constants and the shared tone map', () => {
  const s = shaders.PHYSICAL_FRAGMENT_SHADER;
  assert.equal(shaders.MAX_OCTAVES, cv.MEDIUM_MAX_OCTAVES);
  assert.match(s, /uniform float uOctW\[8\]/);
  assert.match(s, /max\(r2, 1e-4\)/);
  assert.ok(s.includes(tonemap.TONEMAP_GLSL), 'TONEMAP_GLSL is inlined');
  assert.match(tonemap.TONEMAP_GLSL, /1\.0 - exp\(-exposure \* max\(L, vec3\(0\.0\)\)\)/);
  assert.match(tonemap.TONEMAP_GLSL, /0\.0031308/);
  assert.match(s, /Tv < 0\.005/);
});
