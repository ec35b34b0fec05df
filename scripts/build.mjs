// Builds the project: the C core to WebAssembly (clang and wasm-ld from @yowasp/clang, run
// inside Node: no system compiler, no Emscripten), and the TypeScript sources to dist/.
//   node scripts/build.mjs              build everything
//   node scripts/build.mjs --if-needed  skip when dist/ is newer than every input (buildInputs())
import { readFileSync, writeFileSync, mkdirSync, readdirSync, statSync, existsSync, rmSync, cpSync, copyFileSync, renameSync, realpathSync } from 'node:fs';
import { join, dirname, relative, resolve } from 'node:path';
import { fileURLToPath } from 'node:url';
import { execFileSync } from 'node:child_process';

const root = join(dirname(fileURLToPath(import.meta.url)), '..');
const finalDist = join(root, 'dist');
const stamp = join(finalDist, '.build-stamp');
// Build into a fresh folder beside dist/ and swap it in at the end, so that a failed build
// leaves the last good one and a running test never sees a half-written dist/.
const dist = join(root, `.dist-build-${process.pid}`);

import { CORE_SOURCES, WASM_ONLY, CORE_HEADERS, C_FLAGS } from './c-config.mjs';

function walk(dir, ext) {
  if (!existsSync(dir)) return [];
  const out = [];
  for (const name of readdirSync(dir)) {
    const p = join(dir, name);
    if (statSync(p).isDirectory()) out.push(...walk(p, ext));
    else if (ext.some((e) => name.endsWith(e))) out.push(p);
  }
  return out;
}

function newestMtime(files) {
  return Math.max(0, ...files.map((f) => statSync(f).mtimeMs));
}

async function buildWasm() {
  const { runClang } = await import('@yowasp/clang');
  const files = {};
  // The in-memory file tree clang sees: a source in a subfolder (les/les.c) is a nested object.
  for (const f of [...CORE_SOURCES, ...WASM_ONLY, ...CORE_HEADERS]) {
    const parts = f.split('/');
    let dir = files;
    for (const p of parts.slice(0, -1)) dir = dir[p] ??= {};
    dir[parts.at(-1)] = readFileSync(join(root, 'wasm', f), 'utf8');
  }
  const args = ['clang', '--target=wasm32-wasip1', ...C_FLAGS, '-msimd128', '-nostartfiles',
    '-Wl,--no-entry', '-Wl,--strip-debug', ...CORE_SOURCES, ...WASM_ONLY, '-lm', '-o', 'cloudview.wasm'];
  const out = await runClang(args, files);
  const wasm = out['cloudview.wasm'];
  if (!wasm) throw new Error('clang produced no cloudview.wasm');
  const mod = await WebAssembly.compile(wasm);
  const imports = WebAssembly.Module.imports(mod);
  if (imports.length) {
    throw new Error(`cloudview.wasm must have no imports, has: ${imports.map((i) => `${i.module}.${i.name}`).join(', ')}`);
  }
  writeFileSync(join(dist, 'cloudview.wasm'), wasm);
  return wasm.length;
}

async function buildTs() {
  const esbuild = await import('esbuild');
  const entries = walk(join(root, 'src'), ['.ts']);
  // One output file per source (no bundling) so dist/ mirrors src/ for Node and the tests.
  await esbuild.build({
    entryPoints: entries, outdir: dist, outbase: join(root, 'src'),
    format: 'esm', platform: 'neutral', target: 'es2022', bundle: false, logLevel: 'warning',
  });
  // The page, the embeddable element and the shading worker: one bundle each (no runtime
  // dependencies), next to the static files of public/ and the wasm core.
  const pub = join(dist, 'public');
  await esbuild.build({
    entryPoints: {
      app: join(root, 'src', 'app', 'main.ts'),
      worker: join(root, 'src', 'view', 'worker.ts'),
      'sim-worker': join(root, 'src', 'sim', 'sim-worker.ts'),
      'cloud-view': join(root, 'src', 'embed', 'element.ts'),
    },
    outdir: pub, bundle: true, format: 'esm', platform: 'browser', target: 'es2022',
    sourcemap: true, logLevel: 'warning',
  });
  cpSync(join(root, 'public'), pub, { recursive: true });
  copyFileSync(join(dist, 'cloudview.wasm'), join(pub, 'cloudview.wasm'));
  return entries.length;
}

function typecheck() {
  execFileSync(process.execPath, [join(root, 'node_modules', 'typescript', 'bin', 'tsc'), '-p', root], { stdio: 'inherit' });
}

/**
 * Every file the build reads, so that `--if-needed` rebuilds when any is newer than dist/: the
 * sources, the static files, and how they are built (the C flags and file lists in
 * c-config.mjs, this script, package.json, tsconfig.json).
 */
export function buildInputs(at = root) {
  return [...walk(join(at, 'src'), ['.ts']), ...walk(join(at, 'wasm'), ['.c', '.h']), ...walk(join(at, 'public'), ['']),
    join(at, 'scripts', 'build.mjs'), join(at, 'scripts', 'c-config.mjs'), join(at, 'package.json'), join(at, 'tsconfig.json')]
    .filter((f) => existsSync(f));
}

async function main() {
  const ifNeeded = process.argv.includes('--if-needed');
  if (ifNeeded && existsSync(stamp) && statSync(stamp).mtimeMs >= newestMtime(buildInputs())) {
    process.exit(0);
  }
  rmSync(dist, { recursive: true, force: true });
  mkdirSync(dist, { recursive: true });
  process.on('exit', () => rmSync(dist, { recursive: true, force: true }));
  const t0 = performance.now();
  const bytes = await buildWasm();
  const count = await buildTs();
  typecheck();
  writeFileSync(join(dist, '.build-stamp'), new Date().toISOString());
  const old = `${finalDist}.old-${process.pid}`;
  if (existsSync(finalDist)) renameSync(finalDist, old);
  renameSync(dist, finalDist);
  rmSync(old, { recursive: true, force: true });
  console.log(`build: cloudview.wasm ${bytes} bytes, ${count} TypeScript modules, ${((performance.now() - t0) / 1000).toFixed(1)} s (${relative(process.cwd(), finalDist) || '.'})`);
}

// Run as a script it builds; imported (the tests read buildInputs), it builds nothing.
if (process.argv[1] && realpathSync(resolve(process.argv[1])) === fileURLToPath(import.meta.url)) await main();
