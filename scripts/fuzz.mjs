// npm run fuzz: a long fuzz run of every reader test. Sets FUZZ_CASES (default 20000; the
// harness's fuzzCases() reads it, so each mutationFuzz runs that many cases instead of the CI
// count) and runs `node --test` on tests/formats/, then prints a one-line summary.
//   FUZZ_CASES=100000 npm run fuzz
import { spawn } from 'node:child_process';
import { readdirSync } from 'node:fs';
import { dirname, join } from 'node:path';
import { fileURLToPath } from 'node:url';

const root = join(dirname(fileURLToPath(import.meta.url)), '..');
const given = Number(process.env.FUZZ_CASES);
const cases = Number.isInteger(given) && given > 0 ? given : 20000;
// The files of tests/formats/ by name (what `node --test tests/formats/` runs, on every Node version).
const files = readdirSync(join(root, 'tests', 'formats')).filter((f) => f.endsWith('.test.mjs')).sort()
  .map((f) => join('tests', 'formats', f));
const t0 = performance.now();
const child = spawn(process.execPath, ['--test', '--test-reporter=tap', ...files], {
  cwd: root, env: { ...process.env, FUZZ_CASES: String(cases) }, stdio: ['ignore', 'pipe', 'inherit'],
});
const counts = { pass: 0, fail: 0, skipped: 0 };
const failed = [];
let rest = '';
child.stdout.on('data', (d) => {
  process.stdout.write(d);
  const lines = (rest + d).split('\n');
  rest = lines.pop();
  for (const l of lines) {
    const m = /^# (pass|fail|skipped) (\d+)$/.exec(l);
    if (m) counts[m[1]] = Number(m[2]);
    const f = /^not ok \d+ - (.*)$/.exec(l);
    if (f) failed.push(f[1]);
  }
});
child.on('close', (code) => {
  const s = ((performance.now() - t0) / 1000).toFixed(1);
  console.log(`fuzz: FUZZ_CASES=${cases}: ${counts.pass} passed, ${counts.fail} failed, ${counts.skipped} skipped in ${s} s`
    + (failed.length ? ` (failed: ${failed.join('; ')})` : ''));
  process.exit(code ?? 1);
});
