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
  await buildPackageEntries(esbuild, pub);
  return entries.length;
}

/**
 * The npm package's entry points (package.json "exports"), each a list of
 * [module under src/ (no extension), the values it re-exports, the types it re-exports]:
 * '*' re-exports the whole module.
 */
export const PACKAGE_ENTRIES = {
  // import { CloudView, openGrid } from 'cloudview'
  index: [
    ['view/cloud-view', '*'],
    ['view/state', ['DEFAULT_STATE', 'parseFragment', 'formatFragment'], ['ViewState', 'ParsedState', 'Slices', 'UpAxis']],
    ['view/protocol', [], ['LoadedInfo', 'StepInfo']],
    ['view/transfer', [], ['TransferFunction']],
  ],
  // import 'cloudview/element': defines <cloud-view>; exports CloudViewElement (and CloudView)
  element: [['embed/element', '*']],
  // import { openGrid } from 'cloudview/readers'
  readers: [
    ['formats/open', ['openGrid', 'openDataset', 'openGridInDataset'], ['OpenOptions']],
    ['formats/grid', ['GridError', 'gridStats', 'MAX_VOXELS'], ['Grid', 'GridStats', 'ValueType']],
    ['formats/dataset', [], ['Dataset', 'VariableInfo', 'DatasetMetadata']],
  ],
};
// "." carries the readers too.
PACKAGE_ENTRIES.index.push(...PACKAGE_ENTRIES.readers);

/**
 * The package's entries as ESM bundles in dist/public/, beside worker.js and cloudview.wasm: the
 * view finds its worker as new URL('./worker.js', import.meta.url) and the readers' decoders the
 * wasm as ./cloudview.wasm (src/core/wasm-bytes.ts), so those two files must sit in the folder of
 * the module holding that code. Split (esm splitting), so that "." and "./element" share one
 * CloudView class; the shared chunks (cloudview-chunk-*.js) are written to the same folder, which keeps
 * import.meta.url pointing there. Each entry gets a .d.ts re-exporting the declarations tsc
 * writes to dist/types/ (typecheck()). dist/public/cloud-view.js stays the one-file element.
 */
async function buildPackageEntries(esbuild, pub) {
  const specifier = (mod, ext) => `${mod.startsWith('.') ? mod : `./${mod}`}${ext}`;
  const lines = (list, ts) => list.map(([mod, values, types = []]) => {
    const from = ts ? specifier(`../types/${mod}`, '.js') : specifier(mod, '.ts');
    if (values === '*') return `export * from '${from}';`;
    const names = [...values, ...(ts ? types.map((t) => `type ${t}`) : [])];
    return names.length ? `export { ${names.join(', ')} } from '${from}';` : '';
  }).filter(Boolean).join('\n') + '\n';
  const banner = (name) => `// cloudview/${name === 'index' ? '' : name}: generated by scripts/build.mjs (PACKAGE_ENTRIES)\n`;
  await esbuild.build({
    entryPoints: Object.fromEntries(Object.keys(PACKAGE_ENTRIES).map((name) => [name, `cloudview-entry:${name}`])),
    outdir: pub, bundle: true, splitting: true, format: 'esm', platform: 'browser', target: 'es2022',
    chunkNames: 'cloudview-chunk-[hash]', logLevel: 'warning',
    plugins: [{
      name: 'cloudview-entries',
      setup(b) {
        b.onResolve({ filter: /^cloudview-entry:/ }, (a) => ({ path: a.path.slice('cloudview-entry:'.length), namespace: 'cloudview-entry' }));
        b.onLoad({ filter: /.*/, namespace: 'cloudview-entry' }, (a) => ({
          contents: lines(PACKAGE_ENTRIES[a.path], false), loader: 'ts', resolveDir: join(root, 'src'),
        }));
      },
    }],
  });
  for (const name of Object.keys(PACKAGE_ENTRIES)) {
    writeFileSync(join(pub, `${name}.d.ts`), banner(name) + lines(PACKAGE_ENTRIES[name], true));
  }
}

/** Type-checks src/ and writes its declarations to dist/types/ (the package's .d.ts). */
function typecheck() {
  execFileSync(process.execPath, [join(root, 'node_modules', 'typescript', 'bin', 'tsc'), '-p', root,
    '--noEmit', 'false', '--declaration', '--emitDeclarationOnly', '--outDir', join(dist, 'types')], { stdio: 'inherit' });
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
