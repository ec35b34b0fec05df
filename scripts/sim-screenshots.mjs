// Screenshots of the page's simulation as it grows: opens #src=sim:CASE in headless Chromium
// (SwiftShader), lets it run, and saves a picture at each of the given wall-clock seconds with
// the HUD's simulated time: node scripts/sim-screenshots.mjs [--case thermal|bomex] [--at 20,40,60]
// [--out DIR] [--size WxH]. Checked by eye, like scripts/screenshots.mjs.
import { mkdirSync, writeFileSync } from 'node:fs';
import { join, dirname } from 'node:path';
import { fileURLToPath } from 'node:url';
import { launch } from '../tests/browser/harness.mjs';

const root = join(dirname(fileURLToPath(import.meta.url)), '..');
const args = process.argv.slice(2);
const flag = (name, fallback) => { const i = args.indexOf(name); return i < 0 ? fallback : args[i + 1]; };
const caseName = flag('--case', 'thermal');
const at = flag('--at', '20,40,60').split(',').map(Number);
const out = flag('--out', join(root, 'build', 'screenshots'));
const [w, h] = flag('--size', '960x600').split('x').map(Number);
mkdirSync(out, { recursive: true });
const env = await launch();
try {
  const page = await env.page(w, h);
  const t0 = Date.now();
  await page.goto(`${env.base}#src=sim:${caseName}`);
  const log = [];
  for (const s of at) {
    await page.waitForTimeout(Math.max(0, s * 1000 - (Date.now() - t0)));
    const hud = await page.evaluate(() => document.getElementById('hud')?.textContent ?? '');
    const file = join(out, `sim-${caseName}-${String(s).padStart(3, '0')}s.png`);
    await page.screenshot({ path: file });
    log.push({ wall_s: s, file, hud });
    console.log(`${file}\n${hud}\n`);
  }
  writeFileSync(join(out, `sim-${caseName}.json`), JSON.stringify(log, null, 1));
  if (page.errors?.length) console.log('page errors:', page.errors);
} finally {
  await env.close?.();
  await env.browser.close();
}
