// Opens tests/browser/fixtures/gpu-sweep.html (window.sweepPage: the GPU sweep beside the
// wasm sweep), with the compiled modules of dist/ served under /dist/ (not bundled: the page
// imports dist/render/gpu-sweep.js and its dependencies as they are).
import { readFile } from 'node:fs/promises';
import { join, normalize, extname, sep } from 'node:path';
import { root } from '../helpers.mjs';

const TYPES = { '.html': 'text/html; charset=utf-8', '.js': 'text/javascript; charset=utf-8', '.wasm': 'application/wasm' };

function serveFrom(dir, prefix) {
  return async (route) => {
    const path = normalize(decodeURIComponent(new URL(route.request().url()).pathname.slice(prefix.length)));
    const file = join(dir, path);
    if (!file.startsWith(dir + sep)) return route.fulfill({ status: 404, body: '' });
    try {
      return route.fulfill({ status: 200, body: await readFile(file), contentType: TYPES[extname(file)] ?? 'application/octet-stream' });
    } catch {
      return route.fulfill({ status: 404, body: '' });
    }
  };
}

/** A page of the harness's browser (launch()) on the sweep fixture, ready to call. */
export async function openSweepPage(h) {
  const page = await h.page(160, 120);
  await page.route(h.base + 'dist/**', serveFrom(join(root, 'dist'), '/dist/'));
  await page.route(h.base + 'gpu-sweep/**', serveFrom(join(root, 'tests', 'browser', 'fixtures'), '/gpu-sweep/'));
  await page.goto(h.base + 'gpu-sweep/gpu-sweep.html');
  await page.waitForFunction(() => window.sweepReady === true || undefined, null, { timeout: 60000, polling: 100 });
  return page;
}
