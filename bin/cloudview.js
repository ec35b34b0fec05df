#!/usr/bin/env node
// Entry point of `npx cloudview`: builds dist/ first when it is missing or older than the
// sources (as `npm run build` would), then runs the compiled CLI.
import { spawnSync } from 'node:child_process';
import { fileURLToPath } from 'node:url';

const build = fileURLToPath(new URL('../scripts/build.mjs', import.meta.url));
const built = spawnSync(process.execPath, [build, '--if-needed'], { stdio: ['ignore', 'ignore', 'inherit'] });
if (built.status !== 0) {
  process.stderr.write('cloudview: the build failed; run `npm run build` to see why\n');
  process.exit(1);
}
const { main } = await import(new URL('../dist/cli/main.js', import.meta.url).href);
process.exitCode = await main(process.argv.slice(2));
