// The folders of src/ import each other one way only: the page (src/app) and the custom element
// (src/embed) are built on the view (src/view), which is built on the readers, the core and the
// renderer, the scene of clouds (src/scene) and the simulation (src/sim); the CLI on those alone. A source file that imports against this fails here.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { readdirSync, readFileSync, statSync } from 'node:fs';
import { dirname, join, relative, resolve, sep } from 'node:path';
import { root } from '../helpers.mjs';

const src = join(root, 'src');
const LOWER = ['core', 'formats', 'optics', 'render', 'scene', 'sky', 'sim'];
/** What each folder of src/ may import besides itself. */
const ALLOWED = {
  app: ['view', ...LOWER],
  embed: ['view', ...LOWER],
  view: LOWER,
  cli: LOWER,
};

function walk(dir) {
  return readdirSync(dir).flatMap((name) => {
    const p = join(dir, name);
    return statSync(p).isDirectory() ? walk(p) : p.endsWith('.ts') ? [p] : [];
  });
}

const topOf = (file) => relative(src, file).split(sep)[0];

test('src/app and src/embed import src/view, never each other; src/view imports neither', () => {
  const wrong = [];
  for (const file of walk(src)) {
    const from = topOf(file);
    const text = readFileSync(file, 'utf8');
    for (const m of text.matchAll(/(?:from\s+|import\s*\(\s*)'(\.[^']+)'/g)) {
      const to = topOf(resolve(dirname(file), m[1]));
      if (to === from) continue;
      const allowed = ALLOWED[from] ?? LOWER.filter((f) => f !== from);
      if (!allowed.includes(to)) wrong.push(`${relative(root, file)} imports ${m[1]}`);
    }
  }
  assert.deepEqual(wrong, []);
});

test('the renderer and the view take the scene types from core/scene.ts, not the wasm binding', () => {
  const wrong = [];
  for (const dir of ['render', 'view']) {
    for (const file of walk(join(src, dir))) {
      if (file.endsWith(`${sep}worker.ts`)) continue; // the shading worker runs the core
      const text = readFileSync(file, 'utf8');
      if (/from\s+'[./]*core\/cloudview\.js'/.test(text)) wrong.push(relative(root, file));
    }
  }
  assert.deepEqual(wrong, []);
});
