// The TypeScript mirrors of wasm/cloudview.h in src/core/cloudview.ts: the error codes (CV_ERR,
// whose messages are the core's own cv_error_name) and the view and medium arrays' offsets (VIEW,
// MEDIUM), each checked against the header's enums, so the two cannot drift apart.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { readFileSync } from 'node:fs';
import { join } from 'node:path';
import { root, core } from '../helpers.mjs';

const cv = await import(join(root, 'dist', 'core', 'cloudview.js'));
const { readCString } = await import(join(root, 'dist', 'core', 'wasm.js'));
const header = readFileSync(join(root, 'wasm', 'cloudview.h'), 'utf8');

/** { NAME: value } of the header's enum entries (lines `    PREFIX_NAME = value,`). */
function headerEnum(prefix) {
  const out = {};
  for (const m of header.matchAll(new RegExp(`^\\s+${prefix}_([A-Z0-9_]+) = (-?\\d+),?\\s*(/\\*|$)`, 'gm'))) out[m[1]] = Number(m[2]);
  return out;
}

test('CV_ERR is the header\'s error enum, and CoreError messages are cv_error_name', async () => {
  const c = await core();
  assert.deepEqual({ ...cv.CV_ERR }, headerEnum('CV_ERR'));
  const name = (code) => readCString(c.exports.memory, c.exports.cv_error_name(code));
  const texts = new Set();
  for (const [key, code] of Object.entries(cv.CV_ERR)) {
    const text = name(code);
    assert.ok(text.startsWith(`CV_ERR_${key}: `) && text.length > `CV_ERR_${key}: `.length + 4, text);
    assert.ok(!texts.has(text), `${key}: a name of its own`);
    texts.add(text);
    assert.equal(new cv.CoreError('cv_f', code, 'why').message, `cv_f: ${text} (why)`);
  }
  // every code the core names is in the mirror (and nothing else is named)
  for (let code = -64; code <= 64; code++) {
    const known = code === 0 || Object.values(cv.CV_ERR).includes(code);
    assert.equal(!name(code).startsWith('unknown'), known, `code ${code}: ${name(code)}`);
  }
  assert.equal(new cv.CoreError('cv_f', -99).message, 'cv_f: error -99');
  // the core's text reaches the messages of its callers
  assert.throws(() => c.shadeThesis(new Float32Array(8), [2, 2, 2], { kind: 'directional', xyz: [0, 0, 0] }, 'radix'),
    { message: `cv_shade_thesis: ${name(cv.CV_ERR.LIGHT)}` });
});

test('VIEW and MEDIUM are the header\'s offsets, and the arrays are packed by them', () => {
  assert.deepEqual({ ...cv.VIEW }, headerEnum('CV_VIEW'));
  assert.deepEqual({ ...cv.MEDIUM }, headerEnum('CV_MEDIUM'));
  assert.equal(cv.VIEW_DOUBLES, Number(/#define CV_VIEW_DOUBLES (\d+)/.exec(header)[1]));
  assert.equal(cv.MEDIUM_DOUBLES, Number(/#define CV_MEDIUM_DOUBLES (\d+)/.exec(header)[1]));
  const v = cv.renderViewArray({ eye: [1, 2, 3], target: [4, 5, 6], up: [0, 1, 0], fovDeg: 40, slices: 77, jitter: 0.25,
    lightColor: [0.1, 0.2, 0.3], lightIntensity: 2, background: [0.4, 0.5, 0.6] });
  assert.deepEqual([...v], [1, 2, 3, 4, 5, 6, 0, 1, 0, 40, 77, 0.25, 0.1, 0.2, 0.3, 2, 0.4, 0.5, 0.6]);
  assert.deepEqual([...cv.renderViewArray({ eye: [0, -4, 0], target: [0, 0, 0] })],
    [0, -4, 0, 0, 0, 0, 0, 0, 1, 50, 100, 0.5, 1, 1, 1, 1, 0, 0, 0], 'defaults');
  assert.throws(() => cv.renderViewArray({ eye: [0, -4], target: [0, 0, 0] }, 'cv_render'), /cv_render: CV_ERR_VIEW/);
  assert.throws(() => cv.renderViewArray({ eye: [0, -4, 0], target: [0, 0, 0], up: [0, 0, 1, 0] }), /CV_ERR_VIEW/);
  const m = cv.mediumArray({ light: { kind: 'point', xyz: [7, 8, 9] }, sigmaT: 11, albedo: 0.5, g: 0.3, intensity: 12,
    ms: 'volume', octaves: 3, octaveA: 0.1, octaveB: 0.2, octaveC: 0.3, ambient: 0.4, ambientOcclusion: 5 });
  const M = cv.MEDIUM;
  assert.deepEqual([m[M.KIND], m[M.LIGHT], m[M.LIGHT + 1], m[M.LIGHT + 2], m[M.SIGMA_T], m[M.ALBEDO], m[M.G], m[M.POWER], m[M.MS],
    m[M.OCTAVES], m[M.OCTAVE_A], m[M.OCTAVE_B], m[M.OCTAVE_C], m[M.AMBIENT], m[M.AO]], [0, 7, 8, 9, 11, 0.5, 0.3, 12, 2, 3, 0.1, 0.2, 0.3, 0.4, 5]);
});

test('ORDER_CODE and the scene\'s constants are the header\'s, and the binding re-exports src/core/scene.ts', async () => {
  const scene = await import(join(root, 'dist', 'core', 'scene.js'));
  const codes = Object.fromEntries(Object.entries(scene.ORDER_CODE).map(([k, v]) => [k.toUpperCase(), v]));
  assert.deepEqual(codes, headerEnum('CV_ORDER'));
  assert.deepEqual([...scene.ORDERS], Object.keys(scene.ORDER_CODE));
  const define = (name) => Number(new RegExp(`#define ${name} (\\S+)`).exec(header)[1]);
  assert.equal(scene.MEDIUM_MAX_OCTAVES, define('CV_MEDIUM_MAX_OCTAVES'));
  assert.equal(scene.MEDIUM_MIN_R2, define('CV_MEDIUM_MIN_R2'));
  assert.equal(scene.MS_BEAM_G, define('CV_MS_BEAM_G'));
  assert.equal(scene.RENDER_MAX_SLICES, define('CV_RENDER_MAX_SLICES'));
  assert.equal(scene.RENDER_MAX_PIXELS, 2 ** Number(/#define CV_RENDER_MAX_PIXELS \(1 << (\d+)\)/.exec(header)[1]));
  for (const [name, value] of Object.entries(scene)) assert.equal(cv[name], value, `cloudview.js re-exports ${name}`);
});
