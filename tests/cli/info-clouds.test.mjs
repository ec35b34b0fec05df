// cloudview info --clouds (src/core/clouds.ts over wasm/clouds.c): the count of separate
// clouds and the largest ones, against a flood fill written here, on a real LES field and on
// hand-made grids; and its flag errors.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { join } from 'node:path';
import { writeFileSync } from 'node:fs';
import { fixtures, readNrrdFile, runCli, spawnCli, tempDir } from '../helpers.mjs';

const { writeNrrd } = await import('../../dist/formats/nrrd.js');

/** Flood fill (26 or 6 neighbours) of values > 0 after clamping: the count and the sizes, largest first. */
function flood(data, [nx, ny, nz], conn) {
  const seen = new Uint8Array(data.length), sizes = [];
  const on = (v) => { const x = data[v]; return x === x && Math.min(1, Math.max(0, x)) > 0; };
  for (let s = 0; s < data.length; s++) {
    if (!on(s) || seen[s]) continue;
    let size = 0;
    const stack = [s];
    seen[s] = 1;
    while (stack.length) {
      const v = stack.pop(); size++;
      const i = v % nx, j = Math.floor(v / nx) % ny, k = Math.floor(v / (nx * ny));
      for (let dk = -1; dk <= 1; dk++) for (let dj = -1; dj <= 1; dj++) for (let di = -1; di <= 1; di++) {
        const m = (di !== 0) + (dj !== 0) + (dk !== 0);
        if (!m || (conn === 6 && m !== 1)) continue;
        const a = i + di, b = j + dj, c = k + dk;
        if (a < 0 || a >= nx || b < 0 || b >= ny || c < 0 || c >= nz) continue;
        const u = a + nx * (b + ny * c);
        if (on(u) && !seen[u]) { seen[u] = 1; stack.push(u); }
      }
    }
    sizes.push(size);
  }
  return sizes.sort((a, b) => b - a);
}

test('two blobs touching at a corner: one cloud 26-connected, two 6-connected', async () => {
  const dims = [4, 4, 4], data = new Float32Array(64);
  data[0] = 1; data[1 + 4 + 16] = 0.5; data[63] = 0.2;
  const file = join(tempDir(), 'blobs.nrrd');
  writeFileSync(file, writeNrrd({ dims, data }));
  const a = await runCli(['info', file, '--clouds', '--json']);
  assert.equal(a.code, 0);
  assert.equal(a.json.clouds.count, 2); // (0,0,0)-(1,1,1) joined at a corner; (3,3,3) alone
  assert.deepEqual(a.json.clouds.largest.map((c) => c.voxels), [2, 1]);
  assert.deepEqual(a.json.clouds.largest[0].box, [0, 0, 0, 1, 1, 1]);
  const b = await runCli(['info', file, '--clouds', '--connectivity', '6', '--json']);
  assert.equal(b.json.clouds.count, 3);
});

test('a real LES field: the count and sizes agree with a flood fill', async () => {
  const file = join(fixtures, 'real', 'rico32x37x26_lwc.nrrd'); // RICO LES liquid water (see LICENSE-rico.txt)
  const grid = await readNrrdFile(file);
  for (const conn of [26, 6]) {
    const r = await runCli(['info', file, '--clouds', '--connectivity', String(conn), '--json']);
    assert.equal(r.code, 0);
    const sizes = flood(grid.data, grid.dims, conn);
    assert.ok(sizes.length > 3, `several clouds (${sizes.length})`);
    assert.equal(r.json.clouds.count, sizes.length, `${conn}-connected`);
    assert.deepEqual(r.json.clouds.largest.map((c) => c.voxels), sizes.slice(0, 5));
  }
});

test('--threshold and --connectivity are checked and need --clouds', () => {
  const file = join(fixtures, 'grids', 'sphere32.nrrd');
  assert.match(spawnCli(['info', file, '--threshold', '0.5']).stderr, /go with --clouds/);
  assert.match(spawnCli(['info', file, '--clouds', '--connectivity', '18']).stderr, /--connectivity must be 6 or 26/);
  assert.match(spawnCli(['info', file, '--clouds', '--threshold', '1']).stderr, /--threshold must be a number in \[0, 1\)/);
});
