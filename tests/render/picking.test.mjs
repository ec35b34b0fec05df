// groundFraction (src/render/picking.ts): a pixel's ray to the ground of the box, in the
// renderer's camera convention (horizontal fov), against hand-computed geometry.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { join } from 'node:path';
import { root } from '../helpers.mjs';

const { groundFraction } = await import(join(root, 'dist', 'render', 'picking.js'));
const cam = { eye: [0, 0, 5], target: [0, 0, 0], up: [0, 1, 0], fovDeg: 50 };

test('looking straight down, the centre pixel is the middle of the ground', () => {
  const f = groundFraction(cam, 49.5, 49.5, 100, 100, [1, 1, 0.5], 2);
  assert.ok(Math.abs(f[0] - 0.5) < 1e-12 && Math.abs(f[1] - 0.5) < 1e-12, String(f));
});

test('the right edge is tan(fov/2) x the height to the right; the top row is +y', () => {
  // ground at z = -0.5, 5.5 below the eye; the right edge pixel's centre at (2 (99.5) / 100 - 1) tan 25 deg
  const x = 5.5 * (2 * 99.5 / 100 - 1) * Math.tan(25 * Math.PI / 180);
  const f = groundFraction(cam, 99, 49.5, 100, 100, [3, 3, 0.5], 2);
  assert.ok(Math.abs(f[0] - (x + 3) / 6) < 1e-12, `${f[0]} vs ${(x + 3) / 6}`);
  const top = groundFraction(cam, 49.5, 0, 100, 100, [3, 3, 0.5], 2);
  assert.ok(top[1] > 0.5, 'screen up is +y here');
});

test('a ray above the horizon or off the footprint picks nothing', () => {
  const level = { eye: [0, -5, 0], target: [0, 0, 0], up: [0, 0, 1], fovDeg: 50 };
  assert.equal(groundFraction(level, 50, 10, 100, 100, [1, 1, 1], 2), null); // above the horizon
  assert.equal(groundFraction(cam, 99, 49.5, 100, 100, [1, 1, 0.5], 2), null); // beyond the box
});
