// The atlas of a field's clouds (src/scene/atlas.ts): packBoxes' layout, buildAtlas's copies and
// masks, tileBlock's grown and clipped blocks. Every expectation is computed here from the
// inputs (the field's texels, the labels, the bounds), never read back from the code under test:
// the only things taken from its answer are the offsets it chose, and those are checked for
// disjointness and fit first.
import { test, describe } from 'node:test';
import assert from 'node:assert/strict';
import { join } from 'node:path';
import { root } from '../helpers.mjs';

const { packBoxes, buildAtlas, tileBlock } = await import(join(root, 'dist', 'scene', 'atlas.js'));

/** A small seeded generator (mulberry32, the procedural sample's), so that a failing seed can be replayed. */
const { mulberry32: rng } = await import(join(root, 'dist', 'formats', 'procedural.js'));
const int = (r, lo, hi) => lo + Math.floor(r() * (hi - lo + 1));

/** Asserts that the boxes at `offsets` with `sizes` lie inside [0, dims) and that no two share a voxel. */
function assertPacked(sizes, { dims, offsets }, maxSide, what) {
  assert.equal(offsets.length, sizes.length, `${what}: one offset per box`);
  for (let a = 0; a < 3; a++) assert.ok(dims[a] >= 1 && dims[a] <= maxSide, `${what}: atlas side ${a} is ${dims[a]}, limit ${maxSide}`);
  sizes.forEach((s, i) => {
    for (let a = 0; a < 3; a++) {
      assert.ok(Number.isInteger(offsets[i][a]) && offsets[i][a] >= 0, `${what}: box ${i} offset ${offsets[i]}`);
      assert.ok(offsets[i][a] + s[a] <= dims[a], `${what}: box ${i} (${s} at ${offsets[i]}) leaves the atlas ${dims}`);
    }
  });
  for (let i = 0; i < sizes.length; i++) {
    for (let j = i + 1; j < sizes.length; j++) {
      const apart = [0, 1, 2].some((a) => offsets[i][a] + sizes[i][a] <= offsets[j][a] || offsets[j][a] + sizes[j][a] <= offsets[i][a]);
      assert.ok(apart, `${what}: boxes ${i} (${sizes[i]} at ${offsets[i]}) and ${j} (${sizes[j]} at ${offsets[j]}) overlap`);
    }
  }
}

describe('packBoxes', () => {
  test('random boxes never overlap and stay within maxSide (300 seeds)', (t) => {
    let packedCount = 0, refused = 0;
    for (let seed = 1; seed <= 300; seed++) {
      const r = rng(seed);
      const maxSide = int(r, 8, 96);
      const n = int(r, 1, 40);
      // Mostly small boxes, some as large as the limit on one axis.
      const sizes = Array.from({ length: n }, () => [0, 1, 2].map(() => (r() < 0.1 ? int(r, 1, maxSide) : int(r, 1, Math.max(1, maxSide >> 2)))));
      let packed;
      try {
        packed = packBoxes(sizes, maxSide);
      } catch (e) {
        // A shelf packer may refuse boxes that some packing would fit; it must say so, never
        // hand back an atlas over the limit or overlapping tiles.
        assert.match(e.message, new RegExp(`over the 3D texture limit ${maxSide}$`), `seed ${seed}: ${e.message}`);
        refused++;
        continue;
      }
      assertPacked(sizes, packed, maxSide, `seed ${seed}`);
      packedCount++;
    }
    t.diagnostic(`${packedCount} packed, ${refused} refused as over the limit`);
    // Most of these fit easily (measured: 229 of 300): the check above is not vacuous.
    assert.ok(packedCount >= 200, `only ${packedCount} of 300 packed`);
  });

  test('many equal boxes, boxes at the limit on each axis, one box', () => {
    const cases = [
      [Array.from({ length: 64 }, () => [5, 5, 5]), 32],
      [[[32, 1, 1], [1, 32, 1], [1, 1, 20], [3, 3, 3]], 32],
      [[[32, 32, 1], [32, 1, 1], [5, 5, 1]], 32],
      [[[7, 9, 11]], 11],
      [Array.from({ length: 20 }, (_, i) => [1 + (i % 7), 1 + ((3 * i) % 5), 1 + ((5 * i) % 9)]), 16],
    ];
    for (const [sizes, maxSide] of cases) assertPacked(sizes, packBoxes(sizes, maxSide), maxSide, `${sizes.length} boxes in ${maxSide}`);
  });

  // Shelf packing's limit: a box as deep as the limit fills layer 0, a box as tall as the limit
  // fills its rows, and any box left over needs a second layer, so shelves refuse 4 boxes of
  // 123 voxels in a 32^3 texture (they need 32x32x33); the fallback (first fit over corners) packs them.
  test('four small boxes fit a 32^3 texture even when three of them span it (the fallback packer)', () => {
    const sizes = [[32, 1, 1], [1, 32, 1], [1, 1, 32], [3, 3, 3]];
    assertPacked(sizes, packBoxes(sizes, 32), 32, 'spanning boxes');
    // More of the same kind: boxes spanning the limit on each axis with small ones between.
    const r = rng(7);
    for (let n = 0; n < 40; n++) {
      const many = [[32, 2, 3], [2, 32, 3], [3, 2, 32], ...Array.from({ length: 6 }, () => [int(r, 1, 8), int(r, 1, 8), int(r, 1, 8)])];
      assertPacked(many, packBoxes(many, 32), 32, `case ${n}`);
    }
  });

  test('an atlas is no bigger than the boxes need along x and y (its sides are reached by some box)', () => {
    const r = rng(99);
    const sizes = Array.from({ length: 30 }, () => [int(r, 1, 12), int(r, 1, 12), int(r, 1, 12)]);
    const { dims, offsets } = packBoxes(sizes, 64);
    for (let a = 0; a < 3; a++) {
      const reach = Math.max(...sizes.map((s, i) => offsets[i][a] + s[a]));
      assert.equal(dims[a], reach, `side ${a}: ${dims[a]}, furthest box end ${reach}`);
    }
  });

  test('a box over maxSide is refused with its size and the limit in the message', () => {
    assert.throws(() => packBoxes([[4, 4, 4], [10, 65, 3]], 64), (e) => /10x65x3/.test(e.message) && /64/.test(e.message));
    assert.throws(() => packBoxes([[65, 1, 1]], 64), /65x1x1.*64/);
  });

  test('boxes that cannot fit together are refused, not overlapped', () => {
    // 9 boxes of 8^3 in a 16^3 texture: only 8 fit.
    assert.throws(() => packBoxes(Array.from({ length: 9 }, () => [8, 8, 8]), 16), /16/);
    assertPacked(Array.from({ length: 8 }, () => [8, 8, 8]), packBoxes(Array.from({ length: 8 }, () => [8, 8, 8]), 16), 16, '8 cubes');
  });
});

describe('tileBlock', () => {
  const dims = [20, 10, 6];
  test('grows the bounds by one voxel on each side inside the grid, the start down to even', () => {
    // 3..7 -> 2..8; 2..5 -> 1..6, start 0; 1..3 -> 0..4.
    assert.deepEqual(tileBlock([3, 2, 1, 7, 5, 3], dims), { start: [2, 0, 0], size: [7, 7, 5] });
  });
  test('clips at the grid on both ends', () => {
    // Low ends at 0: no voxel -1. High ends at the last voxel: no voxel past it.
    assert.deepEqual(tileBlock([0, 0, 0, 19, 9, 5], dims), { start: [0, 0, 0], size: [20, 10, 6] });
    assert.deepEqual(tileBlock([0, 4, 5, 0, 4, 5], dims), { start: [0, 2, 4], size: [2, 4, 2] });
    assert.deepEqual(tileBlock([19, 9, 0, 19, 9, 0], dims), { start: [18, 8, 0], size: [2, 2, 2] });
  });
  test('a grid one voxel wide on an axis gives a block one voxel wide', () => {
    assert.deepEqual(tileBlock([0, 0, 0, 0, 2, 0], [1, 5, 1]), { start: [0, 0, 0], size: [1, 4, 1] });
  });
});

/** A field with three clouds (labels 1..3) in boxes one voxel apart, random texel bits. */
function field(channels, seed = 5) {
  const dims = [17, 11, 9], n = dims[0] * dims[1] * dims[2];
  const r = rng(seed);
  const texels = new Uint16Array(channels * n);
  for (let i = 0; i < texels.length; i++) texels[i] = int(r, 1, 0x7bff); // no zeros: a copied 0 would hide a miss
  const labels = new Uint32Array(n);
  // Cloud boxes (inclusive). Cloud 3's box reaches into cloud 1's (the overlap belongs to cloud
  // 3: labelled first), so each block holds voxels of another cloud, which must be masked; cloud
  // 2 touches the grid's far corner, so its block is clipped there.
  const boxes = [[3, [4, 0, 2, 9, 3, 6]], [1, [1, 1, 1, 5, 4, 3]], [2, [11, 6, 5, 16, 10, 8]]];
  const idx = (i, j, k) => i + dims[0] * (j + dims[1] * k);
  for (const [label, b] of boxes) {
    for (let k = b[2]; k <= b[5]; k++) for (let j = b[1]; j <= b[4]; j++) for (let i = b[0]; i <= b[3]; i++) {
      // Holes inside the box (label 0 there); a voxel keeps the first label it gets.
      if ((i + j + k) % 5 !== 0 && labels[idx(i, j, k)] === 0) labels[idx(i, j, k)] = label;
    }
  }
  const clouds = boxes.map(([label, bounds]) => ({ label, bounds }));
  return { dims, n, texels, labels, clouds, idx };
}

/** The block a cloud's tile must copy, computed here: bounds - 1 .. bounds + 1, clipped, the
 * start rounded down to even (the field's half-resolution texels). */
function expectedBlock(bounds, dims) {
  const lo = [0, 1, 2].map((a) => 2 * Math.floor(Math.max(0, bounds[a] - 1) / 2));
  const hi = [0, 1, 2].map((a) => Math.min(dims[a] - 1, bounds[a + 3] + 1));
  return { lo, hi };
}

describe('buildAtlas', () => {
  for (const channels of [2, 6]) {
    test(`${channels} channels: each cloud's block is copied bit for bit, other clouds' densities masked, T${channels === 6 ? ' and the multiple-scattering values' : ''} kept`, () => {
      const f = field(channels);
      const atlas = buildAtlas(f.texels, f.dims, f.clouds, f.labels, 64);
      const ad = atlas.dims, an = ad[0] * ad[1] * ad[2];
      assert.equal(atlas.texels.length, channels * an, `${channels} values per atlas voxel`);
      assert.equal(atlas.tiles.length, 3);
      const covered = new Uint8Array(an);
      let masked = 0, holes = 0;
      atlas.tiles.forEach((tile, t) => {
        const cloud = f.clouds[t];
        assert.equal(tile.label, cloud.label);
        assert.deepEqual([...tile.bounds], cloud.bounds);
        const { lo, hi } = expectedBlock(cloud.bounds, f.dims);
        assert.deepEqual(tile.start, lo, `tile ${t} start`);
        assert.deepEqual(tile.size, [0, 1, 2].map((a) => hi[a] - lo[a] + 1), `tile ${t} size`);
        for (let k = lo[2]; k <= hi[2]; k++) for (let j = lo[1]; j <= hi[1]; j++) for (let i = lo[0]; i <= hi[0]; i++) {
          const src = f.idx(i, j, k);
          const [ax, ay, az] = [i - lo[0] + tile.offset[0], j - lo[1] + tile.offset[1], k - lo[2] + tile.offset[2]];
          assert.ok(ax < ad[0] && ay < ad[1] && az < ad[2], `tile ${t} voxel ${i},${j},${k} inside the atlas`);
          const dst = ax + ad[0] * (ay + ad[1] * az);
          assert.equal(covered[dst], 0, `atlas voxel ${ax},${ay},${az} written by two tiles`);
          covered[dst] = 1;
          const own = f.labels[src] === cloud.label;
          if (!own) { masked++; if (f.labels[src] === 0) holes++; }
          const where = `tile ${t}, field voxel ${i},${j},${k}`;
          assert.equal(atlas.texels[2 * dst], own ? f.texels[2 * src] : 0, `${where}: density`);
          assert.equal(atlas.texels[2 * dst + 1], f.texels[2 * src + 1], `${where}: T`);
          if (channels === 6) {
            for (let c = 0; c < 4; c++) {
              assert.equal(atlas.texels[2 * an + 4 * dst + c], f.texels[2 * f.n + 4 * src + c], `${where}: multiple-scattering value ${c}`);
            }
          }
        }
      });
      assert.ok(masked > holes && holes > 0, `the blocks include other clouds' voxels (${masked - holes}) and empty ones (${holes})`);
      // The slot: the block's size rounded up to even (offsets even too, so the half-resolution
      // level never blends two clouds); its extra voxels repeat the block's last voxel per axis.
      atlas.tiles.forEach((tile, t) => {
        assert.deepEqual(tile.slot, tile.size.map((v) => v + (v % 2)), `tile ${t} slot`);
        assert.ok(tile.offset.every((o) => o % 2 === 0), `tile ${t} offset ${tile.offset} even`);
        for (let k = 0; k < tile.slot[2]; k++) for (let j = 0; j < tile.slot[1]; j++) for (let i = 0; i < tile.slot[0]; i++) {
          if (i < tile.size[0] && j < tile.size[1] && k < tile.size[2]) continue;
          const dst = i + tile.offset[0] + ad[0] * (j + tile.offset[1] + ad[1] * (k + tile.offset[2]));
          assert.equal(covered[dst], 0, `pad voxel of tile ${t} written by another tile`);
          covered[dst] = 1;
          const [si, sj, sk] = [Math.min(i, tile.size[0] - 1), Math.min(j, tile.size[1] - 1), Math.min(k, tile.size[2] - 1)];
          const src = f.idx(tile.start[0] + si, tile.start[1] + sj, tile.start[2] + sk);
          assert.equal(atlas.texels[2 * dst + 1], f.texels[2 * src + 1], `tile ${t} pad ${i},${j},${k}: T repeats the edge`);
        }
      });
      // Nothing outside the tiles: atlas voxels no tile owns hold zeros in every channel.
      for (let v = 0; v < an; v++) {
        if (covered[v]) continue;
        assert.equal(atlas.texels[2 * v] | atlas.texels[2 * v + 1], 0, `unowned atlas voxel ${v}`);
        if (channels === 6) for (let c = 0; c < 4; c++) assert.equal(atlas.texels[2 * an + 4 * v + c], 0);
      }
    });
  }

  test('labels null and label 0: the whole field, nothing masked', () => {
    const f = field(2, 11);
    const atlas = buildAtlas(f.texels, f.dims, [{ label: 0, bounds: [0, 0, 0, f.dims[0] - 1, f.dims[1] - 1, f.dims[2] - 1] }], null, 64);
    // The atlas is the field, each side rounded up to even (the extra voxels repeat the last layer).
    assert.deepEqual(atlas.dims, f.dims.map((v) => v + (v % 2)));
    const ad = atlas.dims;
    for (let k = 0; k < f.dims[2]; k++) for (let j = 0; j < f.dims[1]; j++) for (let i = 0; i < f.dims[0]; i++) {
      const src = f.idx(i, j, k), dst = i + ad[0] * (j + ad[1] * k);
      assert.equal(atlas.texels[2 * dst], f.texels[2 * src]);
      assert.equal(atlas.texels[2 * dst + 1], f.texels[2 * src + 1]);
    }
  });

  test('turned shadings: each cloud again per turn, copied from that shading, the variants after the field\'s', () => {
    const f = field(2);
    // Two more shadings of the same field: the same densities, other T values.
    const other = (salt) => Uint16Array.from(f.texels, (v, i) => (i % 2 ? (v * 7 + salt) & 0x7bff : v));
    const turned = { turns: [90, -45], texels: [other(1), other(2)] };
    const atlas = buildAtlas(f.texels, f.dims, f.clouds, f.labels, 64, undefined, turned);
    const n = f.clouds.length, ad = atlas.dims;
    assert.equal(atlas.tiles.length, 3 * n);
    assert.equal(atlas.clouds, n);
    assert.deepEqual(atlas.turns, [0, 90, -45]);
    const sources = [f.texels, ...turned.texels];
    const owner = new Int32Array(ad[0] * ad[1] * ad[2]).fill(-1);
    atlas.tiles.forEach((tile, t) => {
      const v = Math.floor(t / n), cloud = f.clouds[t % n];
      assert.equal(tile.label, cloud.label, `tile ${t}`);
      const { lo, hi } = expectedBlock(cloud.bounds, f.dims);
      for (let k = lo[2]; k <= hi[2]; k++) for (let j = lo[1]; j <= hi[1]; j++) for (let i = lo[0]; i <= hi[0]; i++) {
        const src = f.idx(i, j, k);
        const dst = i - lo[0] + tile.offset[0] + ad[0] * (j - lo[1] + tile.offset[1] + ad[1] * (k - lo[2] + tile.offset[2]));
        assert.equal(owner[dst], -1, `atlas voxel ${dst} written by tiles ${owner[dst]} and ${t}`);
        owner[dst] = t;
        assert.equal(atlas.texels[2 * dst + 1], sources[v][2 * src + 1], `tile ${t} (turn ${atlas.turns[v]}) voxel ${i},${j},${k}: T of its shading`);
        assert.equal(atlas.texels[2 * dst], f.labels[src] === cloud.label ? f.texels[2 * src] : 0, `tile ${t} voxel ${i},${j},${k}: density`);
      }
    });
    // The variants' T differ, so a wrong source would have been caught above.
    assert.notEqual(turned.texels[0][3], f.texels[3]);
    assert.throws(() => buildAtlas(f.texels, f.dims, f.clouds, f.labels, 64, undefined, { turns: [90], texels: [f.texels.subarray(2)] }),
      /turn 90's shading has/);
    assert.throws(() => buildAtlas(f.texels, f.dims, f.clouds, f.labels, 64, undefined, { turns: [90, 10], texels: [f.texels] }), /2 turns for 1 shadings/);
  });

  test('an atlas that needs a side over maxSide is refused', () => {
    const f = field(2);
    // Every block is more than 5 voxels wide along x (cloud 3: 3..10, cloud 1: 0..6, cloud 2: 10..16).
    assert.throws(() => buildAtlas(f.texels, f.dims, f.clouds, f.labels, 5), /texture limit 5/);
  });

  test('a texel array of the wrong length is refused, naming the counts', () => {
    const f = field(2);
    for (const len of [2 * f.n - 1, 3 * f.n, 6 * f.n + 2, 0]) {
      assert.throws(() => buildAtlas(new Uint16Array(len), f.dims, f.clouds, f.labels, 64),
        (e) => e.message.includes(String(len)) && e.message.includes('17x11x9'), `length ${len}`);
    }
    assert.throws(() => buildAtlas(f.texels, f.dims, f.clouds, new Uint32Array(f.n - 1), 64),
      (e) => e.message.includes(String(f.n - 1)) && e.message.includes(String(f.n)));
  });
});
