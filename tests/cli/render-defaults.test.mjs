// cloudview render's medium defaults for a density field are the page's (issue 9): cloud
// droplets' albedo and g and the multiple-scattering volume, the values the page's
// scattering() and DEFAULT_STATE use, so a CLI render reproduces the page's look.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { join } from 'node:path';
import { fixtures, root, runCli, tempDir } from '../helpers.mjs';

test('a density field renders with the page\'s scattering defaults', async () => {
  const { DEFAULT_STATE, scattering } = await import(join(root, 'dist', 'view', 'state.js'));
  const page = scattering(DEFAULT_STATE);
  const out = join(tempDir(), 'a.png');
  const r = await runCli(['render', join(fixtures, 'grids', 'sphere32.nrrd'), '--model', 'physical', '--sun', '0,0,1', '--camera', '0,-4,1', '--size', '32x32', '-o', out]);
  assert.equal(r.code, 0);
  const line = r.lines.find((l) => /medium:/.test(l));
  assert.ok(line, r.lines.join('\n'));
  assert.match(line, new RegExp(`albedo ${page.albedo}, g ${page.g}, multiple-scattering volume`));
  assert.equal(DEFAULT_STATE.ms, 'volume');
});
