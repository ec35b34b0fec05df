// Where a scene's copies sit (src/scene/placement.ts) and how a link carries them: the `place=`
// value (x_y_z[_scale] per copy, joined by '+'), its errors, and the view state's new keys
// (src/view/state.ts: clouds, place, impostors, ground) through parseFragment / formatFragment.
// Expected values are written out here, not read back from the formatter.
import { test, describe } from 'node:test';
import assert from 'node:assert/strict';
import { join } from 'node:path';
import { root } from '../helpers.mjs';

const P = await import(join(root, 'dist', 'scene', 'placement.js'));
const S = await import(join(root, 'dist', 'view', 'state.js'));
const { parsePlacements, formatPlacements, gridPlacements } = P;

describe('place= values', () => {
  test('parse reads translations and scales; scale defaults to 1', () => {
    assert.deepEqual(parsePlacements('0_0_0+2.5_-1_0.25_0.5'), [
      { translate: [0, 0, 0], scale: 1 },
      { translate: [2.5, -1, 0.25], scale: 0.5 },
    ]);
    // A '+' in a fragment decodes to a space: both join copies.
    assert.deepEqual(parsePlacements('1_2_3 4_5_6_2'), [
      { translate: [1, 2, 3], scale: 1 },
      { translate: [4, 5, 6], scale: 2 },
    ]);
    assert.deepEqual(parsePlacements(''), []);
  });

  test('format writes x_y_z[_s] joined by +, scale 1 left out', () => {
    assert.equal(formatPlacements([{ translate: [0, 0, 0], scale: 1 }, { translate: [2.5, -1, 0.25], scale: 0.5 }]),
      '0_0_0+2.5_-1_0.25_0.5');
    assert.equal(formatPlacements([]), '');
  });

  test('round trip: format then parse gives the placements back (values of 6 significant digits)', () => {
    let seed = 17;
    const r = () => ((seed = (seed * 1103515245 + 12345) % 2 ** 31) / 2 ** 31);
    for (let n = 0; n < 200; n++) {
      const list = Array.from({ length: 1 + (n % 9) }, () => ({
        translate: [0, 1, 2].map(() => Number(((r() - 0.5) * 2 * 10 ** Math.floor(r() * 5)).toPrecision(6))),
        scale: r() < 0.3 ? 1 : Number((10 ** (r() * 6 - 3)).toPrecision(6)),
      })).map((p) => ({ ...p, scale: Math.min(P.SCALE_MAX, Math.max(P.SCALE_MIN, p.scale)) }));
      assert.deepEqual(parsePlacements(formatPlacements(list)), list, `list ${n}`);
    }
  });

  test('bad values give errors that name the copy', () => {
    const bad = [
      ['0_0_0+a_b_c', /copy 2 "a_b_c"/],
      ['0_0_0+1_2', /copy 2 "1_2"/],
      ['1_2_3_4_5_6', /copy 1 "1_2_3_4_5_6"/],
      ['0_0_0+0_0_0+1_1_1_0', /copy 3 has scale 0/],
      ['0_0_0_-2', /copy 1 has scale -2/],
      ['0_0_0_5000', /copy 1 has scale 5000/],
      ['0_0_0+0_20000_0', /copy 2 is further than 10000/],
      ['1_NaN_0', /copy 1/],
      ['1_Infinity_0', /copy 1/],
    ];
    for (const [text, message] of bad) assert.throws(() => parsePlacements(text), message, text);
  });

  test('an empty number ("1__2", "1_2_") is not a number: refused, not read as 0', () => {
    // Number('') is 0: without a check these parse as copies at (1, 0, 2) and (1, 2, 0).
    assert.throws(() => parsePlacements('1__2'), /copy 1 "1__2"/);
    assert.throws(() => parsePlacements('0_0_0+1_2_'), /copy 2 "1_2_"/);
  });

  test('at most MAX_PLACEMENTS copies', () => {
    const copies = (n) => Array.from({ length: n }, (_, i) => `${i}_0_0`).join('+');
    assert.equal(parsePlacements(copies(P.MAX_PLACEMENTS)).length, P.MAX_PLACEMENTS);
    assert.throws(() => parsePlacements(copies(P.MAX_PLACEMENTS + 1)), new RegExp(`${P.MAX_PLACEMENTS + 1} copies, at most ${P.MAX_PLACEMENTS}`));
  });

  test('gridPlacements: n copies on a centred square grid in the horizontal plane', () => {
    const g = gridPlacements(4, 3);
    assert.deepEqual(g.map((p) => p.translate), [[-1.5, -1.5, 0], [1.5, -1.5, 0], [-1.5, 1.5, 0], [1.5, 1.5, 0]]);
    // Two copies take the first row of a 2 x 2 grid (the grid, not the row, is centred); up y: the x-z plane.
    assert.deepEqual(gridPlacements(2, 2, 'y').map((p) => p.translate), [[-1, 0, -1], [1, 0, -1]]);
    assert.ok(gridPlacements(9, 1).every((p) => p.scale === 1));
  });
});

describe('turns (x_y_z_scale_turn)', () => {
  const { turnMatrix, lightForTurn, distinctTurns } = P;

  test('parse reads a fifth value as degrees about the up axis; 0 is no turn; format writes it back', () => {
    assert.deepEqual(parsePlacements('1_2_3_1_90+0_0_0_0.5_-30+4_5_6_2_0'), [
      { translate: [1, 2, 3], scale: 1, turn: 90 },
      { translate: [0, 0, 0], scale: 0.5, turn: -30 },
      { translate: [4, 5, 6], scale: 2 },
    ]);
    // The scale is written whenever a turn follows it, even at 1.
    assert.equal(formatPlacements([{ translate: [1, 2, 3], scale: 1, turn: 90 }, { translate: [0, 0, 0], scale: 0.5, turn: -30 },
      { translate: [4, 5, 6], scale: 2 }]), '1_2_3_1_90+0_0_0_0.5_-30+4_5_6_2');
    const list = [{ translate: [0.5, 0, -1], scale: 1, turn: 12.5 }, { translate: [1, 1, 1], scale: 3 }];
    assert.deepEqual(parsePlacements(formatPlacements(list)), list);
  });

  test('turns past 360 degrees either way are refused; more than MAX_TURNS distinct turns are refused', () => {
    assert.throws(() => parsePlacements('0_0_0_1_361'), /copy 1 has turn 361 degrees, expected -360 to 360/);
    assert.throws(() => parsePlacements('0_0_0+0_0_0_1_-400'), /copy 2 has turn -400/);
    const copies = (n, repeat = 1) => Array.from({ length: n * repeat }, (_, i) => `${i}_0_0_1_${10 + (i % n)}`).join('+');
    assert.equal(parsePlacements(copies(P.MAX_TURNS, 3)).length, 3 * P.MAX_TURNS, 'repeated turns share a shading');
    assert.throws(() => parsePlacements(copies(P.MAX_TURNS + 1)), new RegExp(`${P.MAX_TURNS + 1} different turns, at most ${P.MAX_TURNS}`));
  });

  test('distinctTurns: the non-zero turns in order of first use', () => {
    assert.deepEqual(distinctTurns(parsePlacements('0_0_0_1_45+1_0_0+2_0_0_1_-90+3_0_0_1_45')), [45, -90]);
    assert.deepEqual(distinctTurns([]), []);
  });

  test('turnMatrix: counter-clockwise seen from above, about z (up z) or y (up y)', () => {
    const apply = (m, v) => [0, 1, 2].map((a) => m[3 * a] * v[0] + m[3 * a + 1] * v[1] + m[3 * a + 2] * v[2]);
    const near = (a, b, what) => a.forEach((v, i) => assert.ok(Math.abs(v - b[i]) < 1e-12, `${what}: ${a} vs ${b}`));
    near(apply(turnMatrix(90, 'z'), [1, 0, 0]), [0, 1, 0], 'z up: +x to +y');
    near(apply(turnMatrix(90, 'z'), [0, 0, 1]), [0, 0, 1], 'z up: the axis stays');
    near(apply(turnMatrix(90, 'y'), [0, 0, 1]), [1, 0, 0], 'y up: +z to +x (right-handed about +y)');
    near(apply(turnMatrix(90, 'y'), [0, 1, 0]), [0, 1, 0], 'y up: the axis stays');
    near(apply(turnMatrix(30, 'z'), [2, 0, 5]), [2 * Math.cos(Math.PI / 6), 2 * Math.sin(Math.PI / 6), 5], 'z up: 30 degrees');
    assert.deepEqual(turnMatrix(0, 'z'), [1, 0, 0, 0, 1, 0, 0, 0, 1]);
  });

  test('lightForTurn: the light as the turned copy sees it (turned back), point lights about the field\'s centre', () => {
    const near = (a, b, what) => a.forEach((v, i) => assert.ok(Math.abs(v - b[i]) < 1e-12, `${what}: ${a} vs ${b}`));
    // A copy turned 90 degrees (its +x now along world +y) sees a sun in world +y along its own +x.
    near(lightForTurn({ kind: 'directional', xyz: [0, 1, 1] }, 90, 'z').xyz, [1, 0, 1], 'sun');
    near(lightForTurn({ kind: 'point', xyz: [3, 0, 2] }, 90, 'z').xyz, [0, -3, 2], 'point light');
    assert.equal(lightForTurn({ kind: 'point', xyz: [3, 0, 2] }, 90, 'z').kind, 'point');
    near(lightForTurn({ kind: 'directional', xyz: [1, 1, 0] }, 90, 'y').xyz, [0, 1, 1], 'y up: world +x seen along the copy\'s +z');
  });
});

describe('view state: clouds, place, impostors, ground', () => {
  const { parseFragment, formatFragment, DEFAULT_STATE } = S;

  test('defaults: clouds auto, no copies, impostors on, ground null (auto)', () => {
    const { state, notices } = parseFragment('#src=sample:wdas');
    assert.deepEqual(notices, []);
    assert.equal(state.clouds, 'auto');
    assert.deepEqual(state.place, []);
    assert.equal(state.impostors, true);
    assert.equal(state.ground, null);
    const link = formatFragment(state);
    for (const key of ['clouds=', 'place=', 'impostors=', 'ground=']) assert.ok(!link.includes(key), `${key} left out of ${link}`);
  });

  test('each value is read and written back', () => {
    const cases = [
      ['clouds=whole', { clouds: 'whole' }], ['clouds=split', { clouds: 'split' }], ['clouds=auto', { clouds: 'auto' }],
      ['impostors=0', { impostors: false }], ['impostors=1', { impostors: true }],
      ['ground=0', { ground: false }], ['ground=1', { ground: true }],
      ['place=1_2_3', { place: [{ translate: [1, 2, 3], scale: 1 }] }],
    ];
    for (const [fragment, want] of cases) {
      const { state, notices } = parseFragment(`src=sample:wdas&${fragment}`);
      assert.deepEqual(notices, [], fragment);
      for (const [k, v] of Object.entries(want)) assert.deepEqual(state[k], v, fragment);
      const again = parseFragment(formatFragment(state));
      assert.deepEqual(again.notices, [], `${fragment}: ${formatFragment(state)}`);
      for (const k of ['clouds', 'place', 'impostors', 'ground']) assert.deepEqual(again.state[k], state[k], `${fragment}: ${k} after a round trip`);
    }
  });

  test('a whole state round-trips, and ground stays null when absent', () => {
    const state = structuredClone(DEFAULT_STATE);
    state.src = 'sample:wdas';
    state.clouds = 'split';
    state.place = [{ translate: [0, 0, 0], scale: 1 }, { translate: [2.5, -1, 0.75], scale: 0.5 }, { translate: [-3, 4, 0], scale: 2 }];
    state.impostors = false;
    for (const ground of [null, true, false]) {
      state.ground = ground;
      const { state: back, notices } = parseFragment(formatFragment(state));
      assert.deepEqual(notices, []);
      assert.deepEqual(back, state, `ground ${ground}`);
    }
  });

  test('the link writes place= as the readable x_y_z[_s]+... value', () => {
    // placement.ts: "`_` and `+` need no escaping"; '+' reads back as a space, which
    // parsePlacements takes as '+' (as var= does for summed variables).
    const { state } = parseFragment('#src=sample:wdas&place=0_0_0+2.5_0_0_0.5&clouds=whole&impostors=0');
    const link = formatFragment(state);
    assert.ok(link.includes('&place=0_0_0+2.5_0_0_0.5'), `place=0_0_0+2.5_0_0_0.5 in ${link}`);
  });

  test('bad values become notices and keep the defaults', () => {
    const { state, notices } = parseFragment('src=sample:wdas&clouds=some&impostors=2&ground=yes&place=1_2');
    assert.equal(state.clouds, 'auto');
    assert.equal(state.impostors, true);
    assert.equal(state.ground, null);
    assert.deepEqual(state.place, []);
    assert.equal(notices.length, 4, notices.join(' | '));
    assert.ok(notices.some((n) => /^clouds: expected one of auto, whole, split/.test(n)), notices.join(' | '));
    assert.ok(notices.some((n) => /^impostors: expected 0 or 1/.test(n)));
    assert.ok(notices.some((n) => /^ground: expected 0 or 1/.test(n)));
    assert.ok(notices.some((n) => /^place: copy 1 "1_2"/.test(n)));
  });
});
