// The scene's instances (src/scene/instances.ts): their world boxes, the instance table's map
// from world to atlas voxels, and the occluders found along the light. World boxes are worked
// out by hand below from the field's dims (cubic voxels: 2 / the longest side), the tight voxel
// bounds grown by half a voxel and clipped to the grid, then scaled and translated; the map is
// checked on voxel centres (voxel i of the field at (i + 0.5) h - half in the untranslated
// field, voxel i of the atlas at i + 0.5) and against the atlas's texels themselves.
import { test, describe } from 'node:test';
import assert from 'node:assert/strict';
import { join } from 'node:path';
import { root } from '../helpers.mjs';

const { buildAtlas } = await import(join(root, 'dist', 'scene', 'atlas.js'));
const I = await import(join(root, 'dist', 'scene', 'instances.js'));
const { sceneInstances, instanceTable, findOccluders, TABLE_TEXELS, MAX_OCCLUDERS } = I;

const close = (a, b, what, eps = 1e-9) => {
  assert.equal(a.length, b.length, what);
  a.forEach((v, i) => assert.ok(Math.abs(v - b[i]) <= eps, `${what}: [${a.join(', ')}] vs [${b.join(', ')}] (index ${i})`));
};

/** A 20 x 10 x 8 field with two clouds: A in [2..5, 3..9, 0..3] (reaching the y end and the z
 * start of the grid), B in [12..19, 0..4, 5..7] (reaching the x end, y start and z end). */
const DIMS = [20, 10, 8];
const CLOUDS = [{ label: 1, bounds: [2, 3, 0, 5, 9, 3] }, { label: 2, bounds: [12, 0, 5, 19, 4, 7] }];
function field() {
  const n = DIMS[0] * DIMS[1] * DIMS[2];
  const texels = new Uint16Array(2 * n), labels = new Uint32Array(n);
  for (let k = 0, q = 0; k < DIMS[2]; k++) for (let j = 0; j < DIMS[1]; j++) for (let i = 0; i < DIMS[0]; i++, q++) {
    texels[2 * q] = 1 + ((i * 7 + j * 31 + k * 131) % 30000); // distinct per voxel, never 0
    texels[2 * q + 1] = 2 + ((i * 13 + j * 17 + k * 19) % 30000);
    for (const c of CLOUDS) {
      const b = c.bounds;
      if (i >= b[0] && i <= b[3] && j >= b[1] && j <= b[4] && k >= b[2] && k <= b[5]) labels[q] = c.label;
    }
  }
  return { texels, labels, atlas: buildAtlas(texels, DIMS, CLOUDS, labels, 256) };
}

describe('sceneInstances: world boxes', () => {
  const { atlas } = field();

  test('cubic voxels, one copy where the field is: boxes by hand', () => {
    // h = 2 / 20 = 0.1 on every axis; the box's half extents are 1, 0.5, 0.4.
    // A: x 1.5..6.5, y 2.5..10 (10.5 clipped), z 0 (-0.5 clipped)..4.5 voxels.
    // B: x 11.5..20 (20.5 clipped), y 0..5.5, z 4.5..8 (8.5 clipped).
    const inst = sceneInstances(atlas, DIMS, undefined, []);
    assert.equal(inst.length, 2);
    close(inst[0].min, [-0.85, -0.25, -0.4], 'A min');
    close(inst[0].max, [-0.35, 0.5, 0.05], 'A max');
    close(inst[1].min, [0.15, -0.5, 0.05], 'B min');
    close(inst[1].max, [1, 0.05, 0.4], 'B max');
    close(inst[0].centre, [-0.6, 0.125, -0.175], 'A centre');
    assert.ok(Math.abs(inst[0].radius - Math.hypot(0.5, 0.75, 0.45) / 2) < 1e-9, `A radius ${inst[0].radius}`);
    assert.deepEqual(inst.map((x) => [x.tile, x.group, x.scale]), [[0, 0, 1], [1, 0, 1]]);
  });

  test('translated and scaled copies: translate + scale x the box about the field centre', () => {
    const inst = sceneInstances(atlas, DIMS, undefined, [{ translate: [0, 0, 0], scale: 1 }, { translate: [3, -1, 0.5], scale: 2 }]);
    assert.equal(inst.length, 4);
    assert.deepEqual(inst.map((x) => [x.tile, x.group]), [[0, 0], [1, 0], [0, 1], [1, 1]]);
    close(inst[2].min, [3 - 1.7, -1 - 0.5, 0.5 - 0.8], 'A copy 2 min');
    close(inst[2].max, [3 - 0.7, -1 + 1, 0.5 + 0.1], 'A copy 2 max');
    close(inst[3].min, [3 + 0.3, -1 - 1, 0.5 + 0.1], 'B copy 2 min');
    close(inst[3].max, [3 + 2, -1 + 0.1, 0.5 + 0.8], 'B copy 2 max');
    assert.ok(Math.abs(inst[3].radius - 2 * inst[1].radius) < 1e-9, 'a copy twice the size has twice the radius');
  });

  test('non-cubic spacing 1 : 2 : 4: voxel sizes 2/32, 4/32, 8/32 (the longest side is z: 8 x 4 = 32)', () => {
    // Half extents 0.625, 0.625, 1. A: x 1.5..6.5, y 2.5..10, z 0..4.5 voxels.
    const inst = sceneInstances(atlas, DIMS, [1, 2, 4], []);
    close(inst[0].min, [1.5 * 0.0625 - 0.625, 2.5 * 0.125 - 0.625, -1], 'A min');
    close(inst[0].max, [6.5 * 0.0625 - 0.625, 10 * 0.125 - 0.625, 4.5 * 0.25 - 1], 'A max');
  });

  test('a copy turned 90 degrees about z: its box turns (x, y) -> (-y, x) about the field centre, then moves', () => {
    // A: x -0.85..-0.35, y -0.25..0.5 turned: x -0.5..0.25, y -0.85..-0.35; z unchanged.
    const inst = sceneInstances(atlas, DIMS, undefined, [{ translate: [3, -1, 0.5], scale: 1, turn: 90 }]);
    close(inst[0].min, [3 - 0.5, -1 - 0.85, 0.5 - 0.4], 'A turned min', 1e-12);
    close(inst[0].max, [3 + 0.25, -1 - 0.35, 0.5 + 0.05], 'A turned max', 1e-12);
    close(inst[0].centre, [3 - 0.125, -1 - 0.6, 0.5 - 0.175], 'A turned centre', 1e-12);
    // 45 degrees: the axis-aligned box around the turned one (B: x 0.15..1, y -0.5..0.05).
    const c = Math.SQRT1_2;
    const b45 = sceneInstances(atlas, DIMS, undefined, [{ translate: [0, 0, 0], scale: 2, turn: 45 }])[1];
    close(b45.min, [2 * c * (0.15 - 0.05), 2 * c * (0.15 - 0.5), 0.1], 'B at 45 min', 1e-12);
    close(b45.max, [2 * c * (1 + 0.5), 2 * c * (1 + 0.05), 0.8], 'B at 45 max', 1e-12);
    // Up y: the turn is about y ((z, x) -> (x, -z) for +90: z toward x).
    const y90 = sceneInstances(atlas, DIMS, undefined, [{ translate: [0, 0, 0], scale: 1, turn: 90 }], 'y')[0];
    close(y90.min, [-0.4, -0.25, 0.35], 'A turned about y min', 1e-12);
    close(y90.max, [0.05, 0.5, 0.85], 'A turned about y max', 1e-12);
  });

  test('a turned copy reads the tiles of its turn\'s shading; a turn the atlas lacks reads the field\'s', () => {
    const f = field();
    const more = Uint16Array.from(f.texels, (v, i) => (i % 2 ? v ^ 1 : v));
    const turnedAtlas = buildAtlas(f.texels, DIMS, CLOUDS, f.labels, 256, undefined, { turns: [90], texels: [more] });
    const inst = sceneInstances(turnedAtlas, DIMS, undefined, [{ translate: [0, 0, 0], scale: 1 }, { translate: [3, 0, 0], scale: 1, turn: 90 },
      { translate: [6, 0, 0], scale: 1, turn: 30 }]);
    assert.deepEqual(inst.map((x) => [x.tile, x.group]), [[0, 0], [1, 0], [2, 1], [3, 1], [0, 2], [1, 2]]);
  });

  test('more instances than the table holds are refused with the counts', () => {
    const M = I.MAX_INSTANCES, copies = (c) => Array.from({ length: c }, (_, i) => ({ translate: [3 * i, 0, 0], scale: 1 }));
    assert.equal(sceneInstances(atlas, DIMS, undefined, copies(M / 2)).length, M);
    assert.throws(() => sceneInstances(atlas, DIMS, undefined, copies(M / 2 + 1)),
      new RegExp(`2 clouds x ${M / 2 + 1} copies = ${M + 2} instances, at most ${M}`));
  });
});

describe('instanceTable: the affine map from world to atlas voxels', () => {
  const { texels, labels, atlas } = field();
  const h = 0.1, half = [1, 0.5, 0.4];
  const placements = [
    { translate: [0, 0, 0], scale: 1 },
    { translate: [5.25, -2, 1.5], scale: 1 },
    { translate: [-3, 7, -0.5], scale: 0.25 },
    { translate: [0.1, 0.2, 0.3], scale: 3.5 },
  ];
  const inst = sceneInstances(atlas, DIMS, undefined, placements);
  const occ = inst.map((_, i) => (i === 3 ? [0, 2] : []));
  const table = instanceTable(inst, atlas, DIMS, undefined, occ);

  test('rows: box | group, box | step, 1 / scale, the tile clamp, occluders, no impostor', () => {
    assert.equal(table.length, inst.length * TABLE_TEXELS * 4);
    inst.forEach((x, r) => {
      const row = table.subarray(r * TABLE_TEXELS * 4, (r + 1) * TABLE_TEXELS * 4);
      const tile = atlas.tiles[x.tile];
      close(Array.from(row.subarray(0, 8)), [...x.min, x.group, ...x.max, 1], `row ${r} box`, 1e-6);
      assert.ok(Math.abs(row[23] - 1 / placements[x.group].scale) < 1e-6, `row ${r} extinction multiplier ${row[23]}`);
      close(Array.from(row.subarray(20, 23)), tile.offset.map((o) => o + 0.5), `row ${r} clamp min`);
      close(Array.from(row.subarray(24, 27)), tile.offset.map((o, a) => o + tile.size[a] - 0.5), `row ${r} clamp max`);
      assert.equal(row[27], -1, 'no impostor layer');
      const want = [...(occ[r] ?? []), -1, -1, -1, -1].slice(0, MAX_OCCLUDERS);
      assert.deepEqual(Array.from(row.subarray(28, 32)), want, `row ${r} occluders`);
    });
  });

  test('a voxel centre in world maps to the same voxel\'s centre in the atlas, and reads its texel', () => {
    const an = atlas.dims[0] * atlas.dims[1] * atlas.dims[2];
    let checked = 0;
    inst.forEach((x, r) => {
      const row = table.subarray(r * TABLE_TEXELS * 4, (r + 1) * TABLE_TEXELS * 4);
      const map = (p) => [0, 1, 2].map((a) => row[8 + 4 * a] * p[0] + row[9 + 4 * a] * p[1] + row[10 + 4 * a] * p[2] + row[11 + 4 * a]);
      const cloud = CLOUDS[x.tile], tile = atlas.tiles[x.tile], p = placements[x.group];
      const b = cloud.bounds;
      // The block: bounds grown by one voxel, clipped, its start down to even.
      const lo = [0, 1, 2].map((a) => 2 * Math.floor(Math.max(0, b[a] - 1) / 2)), hi = [0, 1, 2].map((a) => Math.min(DIMS[a] - 1, b[a + 3] + 1));
      for (let k = lo[2]; k <= hi[2]; k++) for (let j = lo[1]; j <= hi[1]; j++) for (let i = lo[0]; i <= hi[0]; i++) {
        const v = [i, j, k];
        const world = v.map((c, a) => p.translate[a] + p.scale * ((c + 0.5) * h - half[a]));
        const got = map(world);
        const want = v.map((c, a) => c - lo[a] + tile.offset[a] + 0.5);
        // Float32 table entries: the map's error grows with the translation over the voxel size.
        close(got, want, `copy ${x.group} cloud ${x.tile} voxel ${v}`, 2e-3);
        const [ai, aj, ak] = got.map(Math.floor);
        const src = i + DIMS[0] * (j + DIMS[1] * k), dst = ai + atlas.dims[0] * (aj + atlas.dims[1] * ak);
        assert.ok(dst < an);
        assert.equal(atlas.texels[2 * dst + 1], texels[2 * src + 1], `voxel ${v}: T read through the map`);
        assert.equal(atlas.texels[2 * dst], labels[src] === cloud.label ? texels[2 * src] : 0, `voxel ${v}: density read through the map`);
        checked++;
      }
    });
    assert.ok(checked > 500, `${checked} voxels checked`);
  });

  test('the map is linear: a world step of one voxel of the copy is one atlas voxel', () => {
    inst.forEach((x, r) => {
      const row = table.subarray(r * TABLE_TEXELS * 4, (r + 1) * TABLE_TEXELS * 4);
      const s = placements[x.group].scale;
      for (let a = 0; a < 3; a++) {
        for (let c = 0; c < 3; c++) assert.ok(Math.abs(row[8 + 4 * a + c] * s * h - (a === c ? 1 : 0)) < 1e-5, `row ${r} matrix ${a},${c}`);
      }
    });
  });
});

describe('instanceTable: turned copies', () => {
  const f = field();
  const more = Uint16Array.from(f.texels, (v, i) => (i % 2 ? v ^ 1 : v));
  const atlas = buildAtlas(f.texels, DIMS, CLOUDS, f.labels, 256, undefined, { turns: [90, -30], texels: [more, more] });
  const h = 0.1, half = [1, 0.5, 0.4];
  const placements = [{ translate: [0.5, -2, 1], scale: 1, turn: 90 }, { translate: [-3, 1, 0], scale: 0.5, turn: -30 }];
  const inst = sceneInstances(atlas, DIMS, undefined, placements);
  const table = instanceTable(inst, atlas, DIMS, undefined, inst.map(() => []));
  const rowOf = (r) => table.subarray(r * TABLE_TEXELS * 4, (r + 1) * TABLE_TEXELS * 4);
  const mapOf = (row) => (p) => [0, 1, 2].map((a) => row[8 + 4 * a] * p[0] + row[9 + 4 * a] * p[1] + row[10 + 4 * a] * p[2] + row[11 + 4 * a]);
  /** Voxel v of the field placed by p, with the turn written out (about z, counter-clockwise). */
  const placed = (v, p) => {
    const x = v.map((c, a) => (c + 0.5) * h - half[a]), r = (p.turn * Math.PI) / 180;
    const turned = [Math.cos(r) * x[0] - Math.sin(r) * x[1], Math.sin(r) * x[0] + Math.cos(r) * x[1], x[2]];
    return turned.map((c, a) => p.translate[a] + p.scale * c);
  };

  test('a voxel centre placed with its turn maps to the voxel\'s centre in its turn\'s tile, which holds that shading\'s T', () => {
    let checked = 0;
    inst.forEach((x, r) => {
      const map = mapOf(rowOf(r)), tile = atlas.tiles[x.tile], p = placements[x.group], cloud = CLOUDS[x.tile % CLOUDS.length];
      const lo = [0, 1, 2].map((a) => 2 * Math.floor(Math.max(0, cloud.bounds[a] - 1) / 2));
      for (let k = lo[2]; k < lo[2] + tile.size[2]; k++) for (let j = lo[1]; j < lo[1] + tile.size[1]; j++) for (let i = lo[0]; i < lo[0] + tile.size[0]; i++) {
        const got = map(placed([i, j, k], p));
        close(got, [i, j, k].map((c, a) => c - lo[a] + tile.offset[a] + 0.5), `copy ${x.group} cloud ${x.tile} voxel ${i},${j},${k}`, 2e-3);
        const [ai, aj, ak] = got.map(Math.floor);
        const src = i + DIMS[0] * (j + DIMS[1] * k), dst = ai + atlas.dims[0] * (aj + atlas.dims[1] * ak);
        assert.equal(atlas.texels[2 * dst + 1], more[2 * src + 1], `voxel ${i},${j},${k}: the turn's T`);
        checked++;
      }
    });
    assert.ok(checked > 500, `${checked} voxels checked`);
  });

  test('texels 13-14: the marching box in atlas voxels (the world box mapped: half a voxel around the bounds, clipped)', () => {
    inst.forEach((x, r) => {
      const row = rowOf(r), map = mapOf(row), p = placements[x.group], cloud = CLOUDS[x.tile % CLOUDS.length];
      // The corners of the box in field voxels: bounds - 0.5 .. bounds + 1.5, clipped to the grid.
      const vlo = [0, 1, 2].map((a) => Math.max(0, cloud.bounds[a] - 0.5)), vhi = [0, 1, 2].map((a) => Math.min(DIMS[a], cloud.bounds[a + 3] + 1.5));
      close(Array.from(row.subarray(52, 55)), map(placed(vlo.map((c) => c - 0.5), p)), `row ${r} box min`, 2e-3);
      close(Array.from(row.subarray(56, 59)), map(placed(vhi.map((c) => c - 0.5), p)), `row ${r} box max`, 2e-3);
    });
  });
});

describe('findOccluders', () => {
  // A small cloud in a 32^3 field (voxels 14..17: a box 5 voxels = 0.3125 wide, bounding
  // sphere radius 0.27), so that copies a few units apart have disjoint spheres.
  const n = 32, nv = n * n * n;
  const texels = new Uint16Array(2 * nv);
  const atlas = buildAtlas(texels, [n, n, n], [{ label: 0, bounds: [14, 14, 14, 17, 17, 17] }], null, 256);
  const make = (translations) => sceneInstances(atlas, [n, n, n], undefined, translations.map((t) => ({ translate: t, scale: 1 })));
  const sun = { kind: 'directional', xyz: [0, 0, 1] };

  test('sun straight above: a copy above is the occluder, not the other way; one to the side is nobody\'s', () => {
    const inst = make([[0, 0, 0], [0, 0, 3], [3, 0, 0]]);
    assert.ok(inst[0].radius < 0.3, `radius ${inst[0].radius}`);
    assert.deepEqual(findOccluders(inst, sun), [[1], [], []]);
    // Any length of the sun vector: a direction.
    assert.deepEqual(findOccluders(inst, { kind: 'directional', xyz: [0, 0, 40] }), [[1], [], []]);
  });

  test('the sun tilted 45 degrees toward +x: the copy up and to +x is the occluder', () => {
    const inst = make([[0, 0, 0], [0, 0, 3], [3, 0, 3]]);
    assert.deepEqual(findOccluders(inst, { kind: 'directional', xyz: [1, 0, 1] }), [[2], [], []]);
  });

  test('a point light between two copies: neither shadows the other; above both: the upper one shadows the lower', () => {
    const inst = make([[0, 0, 0], [0, 0, 3]]);
    assert.deepEqual(findOccluders(inst, { kind: 'point', xyz: [0, 0, 1.5] }), [[], []]);
    assert.deepEqual(findOccluders(inst, { kind: 'point', xyz: [0, 0, 6] }), [[1], []]);
    assert.deepEqual(findOccluders(inst, { kind: 'point', xyz: [0, 0, -3] }), [[], [0]]);
  });

  test('nearest first, at most MAX_OCCLUDERS', () => {
    const inst = make([[0, 0, 0], [0, 0, 5], [0, 0, 2], [0, 0, 4], [0, 0, 1], [0, 0, 3], [0, 0, 6]]);
    const occ = findOccluders(inst, sun);
    assert.equal(MAX_OCCLUDERS, 4);
    assert.deepEqual(occ[0], [4, 2, 5, 3], 'the copies at z = 1, 2, 3, 4');
    assert.deepEqual(occ[6], [], 'the top copy');
  });

  test('the clouds of one copy never occlude each other (they were shaded together)', () => {
    const clouds = [{ label: 1, bounds: [14, 14, 2, 17, 17, 5] }, { label: 2, bounds: [14, 14, 26, 17, 17, 29] }];
    const labels = new Uint32Array(nv);
    const two = buildAtlas(texels, [n, n, n], clouds, labels, 256);
    const inst = sceneInstances(two, [n, n, n], undefined, [{ translate: [0, 0, 0], scale: 1 }, { translate: [0, 0, 4], scale: 1 }]);
    // Copy 0: tiles 0 (low), 1 (high); copy 1 the same, 4 units up. Cloud 0's copy-1 instance
    // (index 2) sits above cloud 1 of copy 0 and both of copy 0's are below copy 1's.
    const occ = findOccluders(inst, sun);
    assert.deepEqual(occ[0].sort(), [2, 3]);
    assert.deepEqual(occ[1].sort(), [2, 3]);
    assert.deepEqual(occ[2], []);
    assert.deepEqual(occ[3], []);
  });
});
