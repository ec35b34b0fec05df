// npm test: the native C unit tests, then every tests/**/*.test.mjs with Node's test runner
// (the wasm core through the CLI's code path, the readers, and the browser tests).
import { spawnSync } from 'node:child_process';
import { readdirSync, statSync } from 'node:fs';
import { join, dirname, relative } from 'node:path';
import { fileURLToPath } from 'node:url';
import { buildNative } from './native.mjs';

const root = join(dirname(fileURLToPath(import.meta.url)), '..');

function walk(dir) {
  const out = [];
  for (const name of readdirSync(dir).sort()) {
    const p = join(dir, name);
    if (statSync(p).isDirectory()) out.push(...walk(p));
    else if (name.endsWith('.test.mjs')) out.push(p);
  }
  return out;
}

let failed = false;
const c = spawnSync(buildNative('tests/c/test_core.c', 'test_core'), [], { stdio: 'inherit' });
if (c.status !== 0) failed = true;
const r = spawnSync(buildNative('tests/c/test_render.c', 'test_render'), [], { stdio: 'inherit' });
if (r.status !== 0) failed = true;
// exact reference transmittance and bricks (wasm/exact.c, wasm/bricks.c)
const ex = spawnSync(buildNative('tests/c/test_exact.c', 'test_exact'), [], { stdio: 'inherit' });
if (ex.status !== 0) failed = true;
// physical model (wasm/physical.c): tests/c/test_physical.c
{
  const ph = spawnSync(buildNative('tests/c/test_physical.c', 'test_physical'), [], { stdio: 'inherit' });
  if (ph.status !== 0) failed = true;
}
// per-axis voxel spacing across every model and the CPU renderer: tests/c/test_spacing.c
{
  const sp = spawnSync(buildNative('tests/c/test_spacing.c', 'test_spacing'), [], { stdio: 'inherit' });
  if (sp.status !== 0) failed = true;
}

const files = walk(join(root, 'tests')).map((f) => relative(root, f));
const only = process.argv.slice(2);
const selected = only.length ? files.filter((f) => only.some((o) => f.includes(o))) : files;
const node = spawnSync(process.execPath, ['--test', '--test-concurrency=1', ...selected], { cwd: root, stdio: 'inherit' });
if (node.status !== 0) failed = true;
process.exit(failed ? 1 : 0);
