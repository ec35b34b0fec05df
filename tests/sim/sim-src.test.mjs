// sim:CASE links (src/sim/sim-src.ts): what they may say, what they refuse, and that a setup
// written to a link reads back the same.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { join } from 'node:path';
import { root } from '../helpers.mjs';

const { parseSimSrc, formatSimSrc } = await import(join(root, 'dist', 'sim', 'sim-src.js'));

test('defaults, seed, size and sources', () => {
  assert.deepEqual(parseSimSrc('sim:thermal'), { caseName: 'thermal', seed: 1, size: [32, 32, 48] });
  assert.deepEqual(parseSimSrc('sim:bomex,seed=7,size=32x32x75'), { caseName: 'bomex', seed: 7, size: [32, 32, 75] });
  const s = parseSimSrc('sim:thermal,src=400_500_150_0.3+1200_800_200_0.5');
  assert.equal(s.sources.length, 2);
  assert.deepEqual(s.sources[0], { x: 400, y: 500, radius: 150, heatFlux: 0.3, moistureFlux: 0.3 * 5e-4 });
});

test('a setup written to a link reads back the same', () => {
  for (const src of ['sim:thermal', 'sim:bomex,seed=3', 'sim:thermal,size=64x64x48,src=400_500_150_0.3', 'sim:dry,seed=9,size=16x16x24']) {
    assert.equal(formatSimSrc(parseSimSrc(src)), src);
  }
});

test('bad links are refused by name', () => {
  for (const [src, re] of [
    ['sim:storm', /unknown simulation case "storm"/],
    ['sim:thermal,seed=x', /bad simulation parameter "seed=x"/],
    ['sim:thermal,depth=3', /bad simulation parameter "depth=3"/],
    ['sim:thermal,size=1024x1024x512', /above .* cells/],
    ['sim:thermal,src=1_2_0_0.3', /radius > 0/],
    ['sim:thermal,src=1_2_3', /X_Y_R_H/],
    ['sim:thermal,src=1_2_3_9', /heat flux 0\.\.2/],
    ['sim:thermal;alert(1)', /a simulation is sim:CASE/],
  ]) assert.throws(() => parseSimSrc(src), re, src);
});
