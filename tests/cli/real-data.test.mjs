// Every real file the project carries (tests/fixtures/real) and, when present, every file in
// ../shared/data/real, through `cloudview info --json` and `shade`: dims, units, spacing
// (true proportions) and value ranges as the files' sidecar JSON / data README state them —
// numbers written down from those independent sources, not from the readers.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { existsSync } from 'node:fs';
import { join, resolve } from 'node:path';
import { fixtures, root, runCli } from '../helpers.mjs';

const shared = resolve(root, '../shared/data/real');
const real = join(fixtures, 'real');

// dims [nx, ny, nz]; spacing checked as ratios (dx : dy : dz) where the source states them.
const CASES = [
  { file: join(real, 'ci_test_file.nc'), args: ['--time', '2'], format: 'netcdf4', variable: 'QCLOUD', units: 'kg kg-1', dims: [48, 48, 14], times: 4,
    dxdy: [10000, 10000], max: 0.0013983792159706354, levels: true },
  { file: join(real, 'wrf_d01_allvars_cropped.nc'), format: 'netcdf4', variable: 'QCLOUD', units: 'kg kg-1', dims: [10, 8, 27], levels: true },
  { file: join(real, 'wdas_cloud_sixteenth.vdb'), format: 'openvdb', variable: 'density', dims: [126, 86, 154], cubic: true, max: 1 },
  { file: join(real, 'wdas_cloud_sixteenth.nvdb'), format: 'nanovdb', variable: 'density', dims: [126, 86, 154], cubic: true, max: 1 },
  { file: join(real, 'rico32x37x26.txt'), format: 'les-text', variable: 'lwc', units: 'g m-3', dims: [32, 37, 26], spacing: [20, 20, 40] },
  { file: join(shared, 'wrf_katrina_wrfpython/ci_test_file.nc'), args: ['--time', '2'], format: 'netcdf4', dims: [48, 48, 14], max: 0.0013983792159706354, units: 'kg kg-1', dxdy: [10000, 10000], levels: true },
  { file: join(shared, 'wrf_katrina_wrfpython/ci_test_file_classic.nc'), args: ['--time', '2'], format: 'netcdf3', dims: [48, 48, 14], max: 0.0013983792159706354, units: 'kg kg-1', dxdy: [10000, 10000], levels: true },
  { file: join(shared, 'wrf_salem/wrf_d01_allvars_cropped.nc'), format: 'netcdf4', dims: [10, 8, 27], units: 'kg kg-1', levels: true },
  { file: join(shared, 'wdas_cloud/wdas_cloud_sixteenth.vdb'), format: 'openvdb', dims: [126, 86, 154], cubic: true },
  { file: join(shared, 'wdas_cloud/wdas_cloud_sixteenth.nvdb'), format: 'nanovdb', dims: [126, 86, 154], cubic: true },
  { file: join(shared, 'les_at3d/les_stcu.txt'), format: 'les-text', dims: [64, 64, 16], units: 'g m-3', max: 4.264400005340576, dxdy: [55, 55] },
  { file: join(shared, 'les_at3d/rico122x106x39.txt'), format: 'les-text', dims: [122, 106, 39], units: 'g m-3', spacing: [20, 20, 40] },
  { file: join(shared, 'les_at3d/rico32x37x26.txt'), format: 'les-text', dims: [32, 37, 26], units: 'g m-3', spacing: [20, 20, 40] },
];

const close = (a, b, rel = 1e-6) => Math.abs(a - b) <= rel * Math.max(Math.abs(a), Math.abs(b), 1e-30);

for (const c of CASES) {
  const label = c.file.startsWith(shared) ? `../shared/${c.file.slice(shared.length + 1)}` : c.file.slice(root.length + 1);
  test(`info and shade: ${label}`, { skip: existsSync(c.file) ? false : 'not present' }, async () => {
    const r = await runCli(['info', c.file, ...(c.args ?? []), '--json']);
    assert.equal(r.code, 0, r.lines.join('\n'));
    const j = r.json;
    assert.equal(j.format, c.format);
    assert.deepEqual(j.dims, c.dims);
    if (c.variable) assert.equal(j.variable, c.variable);
    if (c.units) assert.equal(j.units, c.units);
    if (c.times) assert.equal(j.times, c.times);
    if (c.max !== undefined) assert.ok(close(j.max, c.max), `max ${j.max} vs ${c.max}`);
    assert.ok(j.min >= 0, `min ${j.min}`);
    if (c.cubic) assert.ok(j.spacing[0] === j.spacing[1] && j.spacing[1] === j.spacing[2], `cubic spacing ${j.spacing}`);
    if (c.spacing) c.spacing.forEach((s, a) => assert.ok(close(j.spacing[a], s, 1e-3), `spacing ${j.spacing} vs ${c.spacing}`));
    if (c.dxdy) assert.deepEqual(j.spacing.slice(0, 2), c.dxdy);
    if (c.levels) {
      // WRF: rising heights in metres, eta levels thinner at the bottom than at the top; over the
      // sea (Katrina) the lowest mass level is tens of metres up (salem's crop is on the Tibetan
      // plateau, HGT ~4800 m, so there it is ~5 km).
      const L = j.levels;
      assert.ok(Array.isArray(L) && L.length === c.dims[2], 'levels listed');
      for (let k = 1; k < L.length; k++) assert.ok(L[k] > L[k - 1]);
      assert.ok(L[1] - L[0] < (L[L.length - 1] - L[L.length - 2]) / 3, `gaps ${L[1] - L[0]} .. ${L[L.length - 1] - L[L.length - 2]}`);
      if (c.dxdy) assert.ok(L[0] > 5 && L[0] < 200, `lowest level ${L[0]} m`);
    }
    // shade with true proportions: the summary names the spacing; WRF levels are resampled.
    const s = await runCli(['shade', c.file, ...(c.args ?? []), '--sun', '0.3,0.2,1', '--model', 'physical', '--json']);
    assert.equal(s.code, 0, s.lines.join('\n'));
    assert.ok(s.json.max <= 1 && s.json.min >= 0);
    if (c.levels) {
      assert.ok(s.json.resampled, 'uneven levels were resampled');
      assert.ok(s.json.dims[2] > c.dims[2]);
    }
    if (c.cubic) assert.equal(s.json.spacing, null);
    else if (c.dxdy || c.spacing) assert.ok(Array.isArray(s.json.spacing), 'shaded with the file spacing');
  });
}
