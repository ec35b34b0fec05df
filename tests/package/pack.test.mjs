// The npm package as a dashboard author gets it: `npm pack` of this repository (the build must
// exist), the tarball extracted into node_modules/cloudview of a scratch host project (no
// network, no npm install), and then
//   - what the tarball holds: the entries of package.json "exports", their .d.ts, worker.js and
//     cloudview.wasm beside them, the CLI; no sources, tests, node_modules or source maps; its size;
//   - a TypeScript host type-checks against the .d.ts (moduleResolution bundler and nodenext);
//   - under Node: the readers open a zstd HDF5 file (the wasm found from the package), the element
//     module imports without a DOM, the CLI runs from the package;
//   - in Chromium: a host page bundled with esbuild (`import { CloudView } from 'cloudview'`,
//     `import 'cloudview/element'`), with worker.js and cloudview.wasm copied beside its bundle
//     as README "Embedding" says, draws a cloud in a <cloud-view> and in a CloudView on a canvas
//     and reads the HDF5 file on the main thread; and a static copy of the package's
//     dist/public/ (no bundler) draws a <cloud-view>.
import { test, describe, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { spawnSync } from 'node:child_process';
import { copyFileSync, cpSync, existsSync, mkdirSync, readFileSync, statSync, writeFileSync } from 'node:fs';
import { createServer } from 'node:http';
import { createRequire } from 'node:module';
import { extname, join, normalize, sep } from 'node:path';
import { root, fixtures, tempDir } from '../helpers.mjs';
import { CHROMIUM, CHROMIUM_ARGS } from '../browser/harness.mjs';
import { skipNoChromium, pixelsOf, cloudFraction } from '../browser/util.mjs';

/** The tarball's limits: packed (what `npm install` downloads) and unpacked. */
const MAX_PACKED = 1024 * 1024;
const MAX_UNPACKED = 3 * 1024 * 1024;

const H5 = join(fixtures, 'codec-stores', 'h5_zstd.h5');
/** What h5_zstd.h5's variable l1 holds (tests/fixtures/codec-stores/cases.json), x fastest. */
const h5Expected = () => {
  const b = readFileSync(join(fixtures, 'codec-stores', 'expected', '8531624d37e7.f32'));
  return new Float32Array(b.buffer, b.byteOffset, b.byteLength / 4);
};
const sum = (a) => a.reduce((s, v) => s + v, 0);

const run = (cmd, args, cwd) => {
  const r = spawnSync(cmd, args, { cwd, encoding: 'utf8', timeout: 120000, env: { ...process.env, npm_config_update_notifier: 'false' } });
  assert.equal(r.status, 0, `${cmd} ${args.join(' ')}: ${r.error ?? ''}${r.stderr}${r.stdout}`);
  return r.stdout;
};

describe('the npm package (npm pack, installed into a host project)', () => {
  let packed; // npm pack --json's entry: filename, size, unpackedSize, files
  let host; // the scratch host project
  let pkgDir; // host/node_modules/cloudview

  before(() => {
    const exports = JSON.parse(readFileSync(join(root, 'package.json'), 'utf8')).exports;
    for (const target of Object.values(exports).flatMap((e) => typeof e === 'string' ? [e] : Object.values(e))) {
      assert.ok(existsSync(join(root, target)), `${target} (package.json exports) is missing: run \`npm run build\` first`);
    }
    const out = tempDir();
    const npm = process.platform === 'win32' ? 'npm.cmd' : 'npm';
    [packed] = JSON.parse(run(npm, ['pack', '--json', '--ignore-scripts', '--pack-destination', out], root));
    host = tempDir();
    pkgDir = join(host, 'node_modules', 'cloudview');
    mkdirSync(pkgDir, { recursive: true });
    run('tar', ['-xzf', join(out, packed.filename), '-C', pkgDir, '--strip-components=1'], host);
    writeFileSync(join(host, 'package.json'), JSON.stringify({ name: 'host', private: true, type: 'module' }));
  });

  test('the tarball: the exported entries, their types, worker and wasm; no sources, tests, maps; size', (t) => {
    const files = packed.files.map((f) => f.path);
    t.diagnostic(`${packed.filename}: ${packed.size} bytes packed, ${packed.unpackedSize} unpacked, ${files.length} files`);
    for (const f of ['package.json', 'README.md', 'LICENSE', 'bin/cloudview.js', 'dist/cli/main.js', 'dist/cloudview.wasm',
      'dist/public/index.js', 'dist/public/index.d.ts', 'dist/public/element.js', 'dist/public/element.d.ts',
      'dist/public/readers.js', 'dist/public/readers.d.ts', 'dist/public/worker.js', 'dist/public/cloudview.wasm',
      'dist/public/cloud-view.js', 'dist/types/view/cloud-view.d.ts', 'dist/types/embed/element.d.ts']) {
      assert.ok(files.includes(f), `${f} is in the tarball`);
    }
    // Every chunk the entries import is there (they are hashed names).
    for (const entry of ['index.js', 'element.js', 'readers.js']) {
      const text = readFileSync(join(pkgDir, 'dist', 'public', entry), 'utf8');
      for (const m of text.matchAll(/from\s*"\.\/([^"]+)"|import\s*"\.\/([^"]+)"/g)) {
        assert.ok(files.includes(`dist/public/${m[1] ?? m[2]}`), `${entry} imports ${m[1] ?? m[2]}, which is in the tarball`);
      }
    }
    const bad = files.filter((f) => /^(src|tests|wasm|scripts|bench|docs|node_modules|build|public)\//.test(f)
      || f.includes('/node_modules/') || f.endsWith('.map') || f.endsWith('.ts') && !f.endsWith('.d.ts')
      || /^dist\/(app|embed|view)\//.test(f) || /^dist\/public\/(app\.js|index\.html|embed\.html|style\.css|samples\/)/.test(f));
    assert.deepEqual(bad, [], 'no sources, tests, dependencies, source maps or page files');
    assert.ok(packed.size <= MAX_PACKED, `packed ${packed.size} bytes, limit ${MAX_PACKED}`);
    assert.ok(packed.unpackedSize <= MAX_UNPACKED, `unpacked ${packed.unpackedSize} bytes, limit ${MAX_UNPACKED}`);
  });

  test('a TypeScript host type-checks against the package\'s .d.ts (bundler and nodenext resolution)', () => {
    const tsc = join(root, 'node_modules', 'typescript', 'bin', 'tsc');
    writeFileSync(join(host, 'check.ts'), `
import { CloudView, openGrid, GridError, DEFAULT_STATE, type Grid, type CloudViewOptions, type ViewState } from 'cloudview';
import { CloudViewElement } from 'cloudview/element';
import { openDataset, type OpenOptions } from 'cloudview/readers';
const el: CloudViewElement | null = document.querySelector('cloud-view');
const view: CloudView | null | undefined = el?.cloudView;
const options: CloudViewOptions = { controls: 'none', workerUrl: new URL('./worker.js', location.href), state: { slices: 40 } };
const state: ViewState = { ...DEFAULT_STATE };
CloudViewElement.workerUrl = '/static/worker.js';
export async function show(canvas: HTMLCanvasElement, bytes: Uint8Array): Promise<number> {
  const o: OpenOptions = { variable: 'l1' };
  const grid: Grid = await openGrid(bytes, 'a.h5', o);
  const v = view ?? new CloudView(canvas, options);
  const info = await v.setVolume(grid.data, grid.dims);
  const ds = await openDataset(bytes, 'a.h5');
  v.setState({ light: state.light });
  return info.dims[0] + ds.variables.length + (new GridError('f', 'x', 'y', 'z', 'w') instanceof Error ? 1 : 0);
}
`);
    for (const [module, moduleResolution] of [['esnext', 'bundler'], ['nodenext', 'nodenext']]) {
      writeFileSync(join(host, 'tsconfig.json'), JSON.stringify({
        compilerOptions: { target: 'es2022', module, moduleResolution, lib: ['es2022', 'dom', 'dom.iterable'], types: [],
          strict: true, noEmit: true, skipLibCheck: false },
        files: ['check.ts'],
      }));
      const r = spawnSync(process.execPath, [tsc, '-p', host], { cwd: host, encoding: 'utf8', timeout: 120000 });
      assert.equal(r.status, 0, `tsc (${moduleResolution}): ${r.stdout}${r.stderr}`);
    }
  });

  test('under Node: the readers (and their wasm) from the package, the element module without a DOM, the CLI', () => {
    const script = `
import { readFileSync } from 'node:fs';
const readers = await import('cloudview/readers');
const main = await import('cloudview');
const element = await import('cloudview/element');
const grid = await readers.openGrid(new Uint8Array(readFileSync(${JSON.stringify(H5)})), 'h5_zstd.h5', { variable: 'l1' });
let sum = 0;
for (const v of grid.data) sum += v;
console.log(JSON.stringify({ dims: grid.dims, sum, same: main.openGrid === readers.openGrid,
  view: typeof main.CloudView, element: typeof element.CloudViewElement, shared: element.CloudView === main.CloudView }));
`;
    writeFileSync(join(host, 'node-check.mjs'), script);
    const got = JSON.parse(run(process.execPath, ['node-check.mjs'], host).trim().split('\n').at(-1));
    const expected = h5Expected();
    assert.deepEqual(got.dims, [16, 12, 10]);
    assert.ok(Math.abs(got.sum - sum(expected)) <= 1e-6 * Math.abs(sum(expected)), `sum ${got.sum} vs ${sum(expected)}`);
    assert.deepEqual([got.same, got.view, got.element, got.shared], [true, 'function', 'function', true]);
    const info = JSON.parse(run(process.execPath, [join(pkgDir, 'bin', 'cloudview.js'), 'info', join(fixtures, 'grids', 'torus32.nrrd'), '--json'], host)
      .trim().split('\n').at(-1));
    assert.deepEqual(info.dims, [32, 32, 32]);
  });

  describe('in Chromium', { skip: skipNoChromium }, () => {
    let browser, server, base;
    const bundled = () => join(host, 'www');
    const staticDir = () => join(host, 'static');

    before(async () => {
      // The bundled host page: main.js bundled by esbuild from the installed package, then
      // worker.js and cloudview.wasm copied beside the bundle (found through the package's exports).
      const www = bundled();
      mkdirSync(www, { recursive: true });
      writeFileSync(join(host, 'main.js'), HOST_MAIN);
      const esbuild = await import('esbuild');
      const result = await esbuild.build({
        absWorkingDir: host, entryPoints: ['main.js'], outdir: www, bundle: true, format: 'esm', platform: 'browser',
        target: 'es2022', logLevel: 'silent', metafile: true,
      });
      assert.deepEqual(result.errors, []);
      const inputs = Object.keys(result.metafile.inputs);
      assert.ok(inputs.some((f) => f.startsWith('node_modules/cloudview/dist/public/')), `bundled from the package: ${inputs.join(', ')}`);
      const req = createRequire(join(host, 'package.json'));
      for (const f of ['worker.js', 'cloudview.wasm']) copyFileSync(req.resolve(`cloudview/${f}`), join(www, f));
      // And a second copy elsewhere, for the element whose worker-url names it.
      mkdirSync(join(www, 'vendor'));
      for (const f of ['worker.js', 'cloudview.wasm']) copyFileSync(req.resolve(`cloudview/${f}`), join(www, 'vendor', f));
      writeFileSync(join(www, 'index.html'), HOST_HTML);
      copyFileSync(H5, join(www, 'h5_zstd.h5'));
      // The static copy: the package's dist/public/ as it is, under cloudview/, and a page.
      mkdirSync(staticDir(), { recursive: true });
      cpSync(join(pkgDir, 'dist', 'public'), join(staticDir(), 'cloudview'), { recursive: true });
      writeFileSync(join(staticDir(), 'index.html'), STATIC_HTML);

      server = await serve({ '/bundled/': www, '/static/': staticDir() });
      base = `http://127.0.0.1:${server.address().port}`;
      const { chromium } = await import('playwright-core');
      browser = await chromium.launch({ executablePath: CHROMIUM, args: CHROMIUM_ARGS, headless: true });
    });
    after(async () => {
      await browser?.close();
      if (server) await new Promise((r) => server.close(r));
    });

    async function open(path) {
      const context = await browser.newContext({ viewport: { width: 600, height: 300 }, deviceScaleFactor: 1 });
      const page = await context.newPage();
      const errors = [];
      const requests = [];
      page.on('pageerror', (e) => errors.push(String(e)));
      page.on('console', (m) => { if (m.type() === 'error') errors.push(m.text()); });
      page.on('requestfailed', (r) => errors.push(`${r.url()}: ${r.failure()?.errorText}`));
      page.on('response', (r) => { requests.push(new URL(r.url()).pathname); if (r.status() >= 400) errors.push(`${r.url()}: HTTP ${r.status()}`); });
      page.on('worker', (w) => requests.push(`worker ${new URL(w.url()).pathname}`));
      await page.goto(base + path);
      return { page, errors, requests };
    }
    const elementCanvas = () => (i) => document.getElementById(i).shadowRoot.querySelector('canvas');
    /** Waits until fn(arg) is true in the page; fails at once, naming them, when errors come first. */
    async function until(opened, fn, arg, what) {
      const end = Date.now() + 90000;
      for (;;) {
        assert.deepEqual(opened.errors, [], `errors while waiting for ${what}`);
        if (await opened.page.evaluate(fn, arg)) return;
        assert.ok(Date.now() < end, `timed out waiting for ${what}`);
        await new Promise((r) => setTimeout(r, 100));
      }
    }
    const waitElement = (opened, id) => until(opened, (i) => document.getElementById(i)?.hasAttribute('ready'), id, `<cloud-view id=${id}> ready`);

    test('an esbuild-bundled host page: <cloud-view> and a CloudView draw a cloud, the readers run on the main thread', async (t) => {
      const opened = await open('/bundled/index.html');
      const { page, errors, requests } = opened;
      await until(opened, () => window.host?.done, null, 'the host script');
      const h = await page.evaluate(() => window.host);
      assert.deepEqual(h.errors, []);
      await waitElement(opened, 'el');
      await waitElement(opened, 'el2');
      await until(opened, () => window.apiView?.ready, null, 'the CloudView ready');
      assert.deepEqual([h.defined, h.shared, h.sameReaders, h.gridError], [true, true, true, true],
        'one <cloud-view> definition and one CloudView class across "cloudview" and "cloudview/element"');
      assert.deepEqual(h.h5.dims, [16, 12, 10]);
      const expected = sum(h5Expected());
      assert.ok(Math.abs(h.h5.sum - expected) <= 1e-6 * Math.abs(expected), `zstd HDF5 on the main thread: sum ${h.h5.sum} vs ${expected}`);
      const el = cloudFraction(await pixelsOf(page, elementCanvas(), 'el'));
      const api = cloudFraction(await pixelsOf(page, () => document.getElementById('api')));
      t.diagnostic(`bundled host: <cloud-view> cloud covers ${(100 * el).toFixed(1)}%, CloudView ${(100 * api).toFixed(1)}%`);
      assert.ok(el > 0.05 && el < 0.95, `<cloud-view> cloud fraction ${el}`);
      assert.ok(api > 0.05 && api < 0.95, `CloudView cloud fraction ${api}`);
      assert.ok(requests.includes('worker /bundled/worker.js'), `the worker beside the bundle: ${requests.join(', ')}`);
      assert.ok(requests.includes('/bundled/cloudview.wasm'), 'the wasm beside the bundle');
      const el2 = cloudFraction(await pixelsOf(page, elementCanvas(), 'el2'));
      assert.ok(el2 > 0.05 && el2 < 0.95, `<cloud-view worker-url> cloud fraction ${el2}`);
      assert.ok(requests.includes('worker /bundled/vendor/worker.js') && requests.includes('/bundled/vendor/cloudview.wasm'),
        `worker-url="vendor/worker.js": the worker and the wasm from there: ${requests.join(', ')}`);
      assert.deepEqual(errors, []);
      await page.context().close();
    });

    test('a static copy of dist/public/ (no bundler): <cloud-view> draws a cloud', async (t) => {
      const opened = await open('/static/index.html');
      const { page, errors, requests } = opened;
      await waitElement(opened, 'el');
      const f = cloudFraction(await pixelsOf(page, elementCanvas(), 'el'));
      t.diagnostic(`static copy: cloud covers ${(100 * f).toFixed(1)}%`);
      assert.ok(f > 0.05 && f < 0.95, `cloud fraction ${f}`);
      assert.equal(await page.evaluate(() => window.sameClass()), true);
      assert.ok(requests.includes('worker /static/cloudview/worker.js'), `worker found beside the module: ${requests.join(', ')}`);
      assert.deepEqual(errors, []);
      await page.context().close();
    });
  });
});

const ELEMENT = '<cloud-view id="el" src="sample:procedural" light="40,30,10" camera="0,-4,2" slices="40" jitter="0.5" '
  + 'controls="none" style="width:240px;height:180px"></cloud-view>';

const HOST_HTML = `<!doctype html>
<meta charset="utf-8"><link rel="icon" href="data:,"><title>host</title>
${ELEMENT}
${ELEMENT.replace('id="el"', 'id="el2" worker-url="vendor/worker.js"')}
<canvas id="api" style="width:240px;height:180px;display:block"></canvas>
<script type="module" src="main.js"></script>
`;

// The host's own code, as a dashboard author writes it (bundled by esbuild).
const HOST_MAIN = `
import { CloudView, openGrid, GridError } from 'cloudview';
import { CloudViewElement } from 'cloudview/element';
import * as readers from 'cloudview/readers';

const host = { errors: [] };
window.host = host;
function blob(n) {
  const d = new Float32Array(n * n * n);
  for (let z = 0; z < n; z++) for (let y = 0; y < n; y++) for (let x = 0; x < n; x++) {
    const r2 = ((x - n / 2) ** 2 + (y - n / 2) ** 2 + (z - n / 2) ** 2) / (n / 2.5) ** 2;
    d[(z * n + y) * n + x] = Math.max(0, 1 - r2);
  }
  return d;
}
try {
  const el = document.getElementById('el');
  host.defined = customElements.get('cloud-view') === CloudViewElement;
  host.shared = el instanceof CloudViewElement && el.cloudView instanceof CloudView;
  host.sameReaders = readers.openGrid === openGrid;
  const bytes = new Uint8Array(await (await fetch('h5_zstd.h5')).arrayBuffer());
  const grid = await openGrid(bytes, 'h5_zstd.h5', { variable: 'l1' });
  let sum = 0;
  for (const v of grid.data) sum += v;
  host.h5 = { dims: grid.dims, sum };
  host.gridError = await openGrid(new Uint8Array(4), 'bad.nrrd').then(() => false, (e) => e instanceof GridError);
  const view = new CloudView(document.getElementById('api'), { controls: 'none', state: { slices: 40, jitter: 0.5, sky: false } });
  view.addEventListener('error', (e) => host.errors.push(e.detail?.message ?? 'error'));
  await view.setVolume(blob(32), [32, 32, 32], 'blob');
  window.apiView = view;
} catch (e) {
  host.errors.push(String(e?.stack ?? e));
}
host.done = true;
`;

const STATIC_HTML = `<!doctype html>
<meta charset="utf-8"><link rel="icon" href="data:,"><title>static</title>
<script type="module">
import { CloudView } from './cloudview/index.js';
import './cloudview/element.js';
window.sameClass = () => document.getElementById('el').cloudView instanceof CloudView;
</script>
${ELEMENT}
`;

const MIME = { '.html': 'text/html; charset=utf-8', '.js': 'text/javascript; charset=utf-8', '.wasm': 'application/wasm',
  '.json': 'application/json', '.h5': 'application/octet-stream' };

/** A static server on a free loopback port: URL prefix -> folder. */
function serve(mounts) {
  const srv = createServer((req, res) => {
    const path = decodeURIComponent(new URL(req.url, 'http://x').pathname);
    const prefix = Object.keys(mounts).find((p) => path.startsWith(p));
    const file = prefix && normalize(join(mounts[prefix], path.slice(prefix.length)));
    if (!file || !file.startsWith(mounts[prefix] + sep) || !existsSync(file) || statSync(file).isDirectory()) {
      res.writeHead(404).end('not found');
      return;
    }
    res.writeHead(200, { 'content-type': MIME[extname(file)] ?? 'application/octet-stream' }).end(readFileSync(file));
  });
  return new Promise((resolve) => srv.listen(0, '127.0.0.1', () => resolve(srv)));
}
