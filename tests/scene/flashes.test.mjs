// Flashes: point lights besides the main light (src/scene/flashes.ts). The link's `flash=` value
// (x_y_z_I per flash, joined by '+'), its errors (each names the flash at fault), the view
// state's `flash` key through parseFragment / formatFragment (src/view/state.ts), and the
// flashes' transmittance texture packFlashT (src/render/volume-texture.ts: up to four T per
// voxel as RGBA16F bits, 1 in the channels without a flash). Expected values are written out
// here, and the half-float bits are decoded by a decoder of this file's own (not half.ts).
import { test, describe } from 'node:test';
import assert from 'node:assert/strict';
import { join } from 'node:path';
import { root } from '../helpers.mjs';

const F = await import(join(root, 'dist', 'scene', 'flashes.js'));
const S = await import(join(root, 'dist', 'view', 'state.js'));
const V = await import(join(root, 'dist', 'render', 'volume-texture.js'));
const { parseFlashes, formatFlashes } = F;

/** IEEE 754 binary16 bits -> number, written from the format's definition. */
function decodeHalf(h) {
  assert.ok(Number.isInteger(h) && h >= 0 && h <= 0xffff, `16-bit pattern ${h}`);
  const sign = h >> 15 ? -1 : 1;
  const exponent = (h >> 10) & 31, fraction = h & 1023;
  if (exponent === 31) return fraction ? NaN : sign * Infinity;
  if (exponent === 0) return sign * fraction / 1024 * 2 ** -14; // subnormal
  return sign * (1 + fraction / 1024) * 2 ** (exponent - 15);
}

describe('flash= values', () => {
  test('parse reads x_y_z_intensity per flash, joined by "+" (or the space a link decodes "+" to)', () => {
    assert.deepEqual(parseFlashes('0.1_-0.2_0.3_5'), [{ xyz: [0.1, -0.2, 0.3], intensity: 5 }]);
    assert.deepEqual(parseFlashes('0_0_0_1+2.5_-1_0.25_40+-3_4_1e-3_0'), [
      { xyz: [0, 0, 0], intensity: 1 },
      { xyz: [2.5, -1, 0.25], intensity: 40 },
      { xyz: [-3, 4, 0.001], intensity: 0 },
    ]);
    assert.deepEqual(parseFlashes('1_2_3_4 5_6_7_8'), [{ xyz: [1, 2, 3], intensity: 4 }, { xyz: [5, 6, 7], intensity: 8 }]);
    assert.deepEqual(parseFlashes(''), []);
    // The limits themselves are allowed.
    assert.deepEqual(parseFlashes(`${F.FLASH_MAX_COORD}_-${F.FLASH_MAX_COORD}_0_${F.FLASH_MAX_INTENSITY}`),
      [{ xyz: [1e4, -1e4, 0], intensity: 1e9 }]);
  });

  test('format writes x_y_z_I joined by "+", 6 significant digits', () => {
    assert.equal(formatFlashes([{ xyz: [0, 0, 0], intensity: 1 }, { xyz: [2.5, -1, 0.25], intensity: 40 }]), '0_0_0_1+2.5_-1_0.25_40');
    assert.equal(formatFlashes([{ xyz: [1 / 3, -2 / 3, 1e-7], intensity: 123456789 }]), '0.333333_-0.666667_1e-7_123457000');
    assert.equal(formatFlashes([]), '');
  });

  test('round trip: format then parse gives the flashes back (values of 6 significant digits)', () => {
    let seed = 5;
    const r = () => ((seed = (seed * 1103515245 + 12345) % 2 ** 31) / 2 ** 31);
    for (let n = 0; n < 300; n++) {
      const list = Array.from({ length: 1 + (n % F.MAX_FLASHES) }, () => ({
        xyz: [0, 1, 2].map(() => Number(((r() - 0.5) * 2 * 10 ** (r() * 8 - 4)).toPrecision(6))),
        intensity: r() < 0.1 ? 0 : Number((10 ** (r() * 13 - 4)).toPrecision(6)),
      }));
      const text = formatFlashes(list);
      assert.doesNotMatch(text, /e\+/, `no exponent with a "+" (it would split a flash): ${text}`);
      assert.deepEqual(parseFlashes(text), list, `list ${n}: ${text}`);
    }
  });

  test('bad values give errors that name the flash', () => {
    const bad = [
      ['1_2_3', /flash 1 "1_2_3"/],
      ['0_0_0_1+1_2_3_4_5', /flash 2 "1_2_3_4_5"/],
      ['1__2_3', /flash 1 "1__2_3"/],
      ['0_0_0_1+0_0_0_1+1_2_3_', /flash 3 "1_2_3_"/],
      ['0_0_0_1+a_b_c_d', /flash 2 "a_b_c_d"/],
      ['1_NaN_0_1', /flash 1/],
      ['1_Infinity_0_1', /flash 1/],
      ['0_0_0_-2', /flash 1 has intensity -2/],
      ['0_0_0_1+0_0_0_2e9', /flash 2 has intensity 2000000000/],
      ['0_0_0_1+0_20000_0_1', /flash 2 is further than 10000/],
      ['-10001_0_0_1', /flash 1 is further than 10000/],
      ['0_0_0_1+1_1_1_1+2_2_2_2+3_3_3_3', /4 flashes, at most 3/],
    ];
    for (const [text, message] of bad) {
      assert.throws(() => parseFlashes(text), (e) => e instanceof Error && /^flash: /.test(e.message) && message.test(e.message), text);
    }
  });
});

describe('the view state\'s flash key', () => {
  const flashes = [{ xyz: [0.1, -0.25, 0.5], intensity: 12 }, { xyz: [-2, 0, 1.5], intensity: 0.75 }];

  test('default: no flashes, and no flash key in the link', () => {
    assert.deepEqual(S.DEFAULT_STATE.flashes, []);
    assert.doesNotMatch(S.formatFragment(S.DEFAULT_STATE), /(^|&)flash=/);
    assert.deepEqual(S.parseFragment('').state.flashes, []);
  });

  test('formatFragment keeps "+" literal and parseFragment reads the flashes back', () => {
    const state = { ...structuredClone(S.DEFAULT_STATE), flashes };
    const link = S.formatFragment(state);
    const value = link.split('&').find((p) => p.startsWith('flash='));
    assert.equal(value, 'flash=0.1_-0.25_0.5_12+-2_0_1.5_0.75', link);
    const back = S.parseFragment('#' + link);
    assert.deepEqual(back.notices, []);
    assert.deepEqual(back.state.flashes, flashes);
    // The whole state survives (the flash key next to the others).
    assert.deepEqual(back.state, S.parseFragment(S.formatFragment(back.state)).state);
  });

  test('a link written by hand: "+" and its encoding %2B both join flashes', () => {
    const want = [{ xyz: [1, 2, 3], intensity: 4 }, { xyz: [5, 6, 7], intensity: 8 }];
    assert.deepEqual(S.parseFragment('flash=1_2_3_4+5_6_7_8').state.flashes, want);
    assert.deepEqual(S.parseFragment('flash=1_2_3_4%2B5_6_7_8').state.flashes, want);
  });

  test('a bad flash value is a notice naming the flash, and the flashes stay the default', () => {
    const r = S.parseFragment('sun=0,0,1&flash=0_0_0_1+1__2_3');
    assert.deepEqual(r.state.flashes, []);
    assert.equal(r.notices.length, 1, r.notices.join('; '));
    assert.match(r.notices[0], /flash 2 "1__2_3"/);
    assert.deepEqual(r.state.light, { kind: 'directional', xyz: [0, 0, 1] }, 'the other keys are read');
  });
});

describe('packFlashT', () => {
  test('each T in its own channel, 1 in the channels without a flash', () => {
    const n = 5;
    const t0 = Float32Array.from([0, 0.25, 0.5, 0.75, 1]);
    const t1 = Float32Array.from([1, 0.125, 2 ** -20, 0.875, 0.0625]);
    for (const ts of [[], [t0], [t0, t1], [t0, t1, t0], [t1, t0, t1, t0]]) {
      const bits = V.packFlashT(ts, n);
      assert.ok(bits instanceof Uint16Array);
      assert.equal(bits.length, 4 * n);
      for (let i = 0; i < n; i++) {
        for (let c = 0; c < 4; c++) {
          const got = decodeHalf(bits[4 * i + c]);
          if (c >= ts.length) { assert.equal(got, 1, `voxel ${i} channel ${c} (no flash)`); continue; }
          const want = ts[c][i];
          // half floats hold 11 significant bits; these values are exact in binary16 (2^-20: subnormal)
          assert.equal(got, want, `${ts.length} flashes: voxel ${i} channel ${c}`);
        }
      }
    }
  });

  test('values that half floats round: within half an ulp', () => {
    const n = 64;
    const t = Float32Array.from({ length: n }, (_, i) => Math.exp(-i / 4));
    const bits = V.packFlashT([t], n);
    for (let i = 0; i < n; i++) {
      const got = decodeHalf(bits[4 * i]), want = t[i];
      const ulp = want >= 2 ** -14 ? 2 ** (Math.floor(Math.log2(want)) - 10) : 2 ** -24;
      assert.ok(Math.abs(got - want) <= ulp / 2, `voxel ${i}: ${got} for ${want}`);
      for (let c = 1; c < 4; c++) assert.equal(decodeHalf(bits[4 * i + c]), 1);
    }
  });

  test('clamps to [0, 1] (NaN to 0)', () => {
    const t = Float32Array.from([-0.5, -0, 1.5, Infinity, -Infinity, NaN, 1e-30]);
    const bits = V.packFlashT([t, t], t.length);
    const want = [0, 0, 1, 1, 0, 0, 0];
    for (let i = 0; i < t.length; i++) {
      for (const c of [0, 1]) {
        const got = decodeHalf(bits[4 * i + c]);
        assert.ok(Object.is(got, want[i]) || (want[i] === 0 && got === 0), `value ${t[i]} channel ${c}: ${got}`);
        assert.ok(got >= 0 && got <= 1);
      }
    }
  });

  test('refuses a wrong length and more than 4 transmittances', () => {
    const n = 3, ok = new Float32Array(n).fill(0.5);
    assert.throws(() => V.packFlashT([new Float32Array(n + 1)], n), /packFlashT: 4 values for 3 voxels/);
    assert.throws(() => V.packFlashT([ok, new Float32Array(n - 1)], n), /packFlashT: 2 values for 3 voxels/);
    assert.throws(() => V.packFlashT([ok, ok, ok, ok, ok], n), /5 transmittances, at most 4/);
    assert.equal(V.packFlashT([ok, ok, ok, ok], n).length, 4 * n);
  });
});
