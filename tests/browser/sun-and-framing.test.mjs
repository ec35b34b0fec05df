// A new file in the page (headless Chromium): the light is the file's sun at the step shown
// (checked against the solar position computed here in Node from the file's own time and place)
// and moves with the time bar without entering the link; a file without place and time gets the
// default sun; a dropped .vdb opens y-up, framed; physical optics reach the panel.
import { test, describe, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { readFileSync } from 'node:fs';
import { join } from 'node:path';
import { fixtures, root } from '../helpers.mjs';
import { launch, waitReady } from './harness.mjs';
import { skipNoChromium } from './util.mjs';

const katrina = join(fixtures, 'real', 'ci_test_file.nc');
const vdb = join(fixtures, 'real', 'wdas_cloud_sixteenth.vdb');
const rico = join(fixtures, 'real', 'rico32x37x26.txt');
const qcloudRaw = join(fixtures, 'real', 'QCLOUD_t2_48x48x14_f32le.raw');

describe('the file sun, framing and optics in the page', { skip: skipNoChromium }, () => {
  let b;
  before(async () => { b = await launch(); });
  after(async () => { await b?.close(); });

  async function openWith(path, fragment = 'slices=30&jitter=0.5') {
    const page = await b.page(400, 300);
    await page.goto(b.base + '#' + fragment);
    await waitReady(page);
    const paths = [path].flat(), name = paths[0].split('/').pop();
    await page.locator('input[type=file][aria-label="open files"]').setInputFiles(paths);
    await page.waitForFunction((n) => document.documentElement.dataset.ready === '1' && cloudview.view.info?.name === n
      && cloudview.view.shown !== null, name, { timeout: 120000, polling: 100 });
    return page;
  }
  const view = (page) => page.evaluate(() => ({ state: cloudview.view.state, info: { suns: cloudview.view.info.suns, optics: cloudview.view.info.optics,
    format: cloudview.view.info.format }, link: cloudview.formatFragment(cloudview.view.state) }));

  test('WRF Katrina: the sun of each step, from Times and XLAT/XLONG; it follows the time bar', async () => {
    const fileTimePlace = await import(join(root, 'dist', 'sky', 'file-time-place.js'));
    const solar = await import(join(root, 'dist', 'sky', 'solar-position.js'));
    const open = await import(join(root, 'dist', 'formats', 'open.js'));
    const ds = await open.openDataset(new Uint8Array(readFileSync(katrina)), 'ci_test_file.nc');
    const tp = await fileTimePlace.fileTimePlace(ds);
    const expected = (t) => {
      const { lat, lon } = fileTimePlace.placeAt(tp.place, t);
      return solar.solarPosition(tp.times.ms[t], lat, lon).enu; // z-up: east, north, up
    };
    const page = await openWith(katrina);
    let v = await view(page);
    assert.equal(v.state.lightAuto, true);
    assert.equal(v.state.light.kind, 'directional');
    for (let a = 0; a < 3; a++) assert.ok(Math.abs(v.state.light.xyz[a] - expected(0)[a]) < 1e-9, `step 0 axis ${a}`);
    assert.equal(v.info.suns.length, 4);
    assert.doesNotMatch(v.link, /(^|&)(sun|light)=/, 'the file sun is not written into the link');
    await page.evaluate(() => cloudview.view.setState({ time: 2 }));
    await page.waitForFunction(() => cloudview.view.shown?.time === 2 && document.documentElement.dataset.ready === '1', null, { timeout: 120000 });
    v = await view(page);
    for (let a = 0; a < 3; a++) assert.ok(Math.abs(v.state.light.xyz[a] - expected(2)[a]) < 1e-9, `step 2 axis ${a}`);
    // The 18Z sun over the Gulf is high; the 12Z one is near the horizon.
    assert.ok(expected(2)[2] > 0.9 && expected(0)[2] < 0.1);
    // Physical optics reached the panel: droplets, with the WRF air density.
    assert.equal(v.info.optics.optics, 'droplets');
    assert.match(await page.locator('#panel').textContent(), /air density: WRF state/);
    // Dragging (setLight) leaves the file's sun, and the link then carries the light.
    await page.evaluate(() => cloudview.view.setLight({ kind: 'directional', xyz: [0, 1, 1] }));
    v = await view(page);
    assert.equal(v.state.lightAuto, false);
    assert.match(v.link, /(^|&)sun=0,1,1/);
    await page.context().close();
  });

  test('a file without place and time: the default sun; a .vdb opens y-up and framed; the LES gets droplets', async () => {
    const { defaultSun, enuToWorld } = await import(join(root, 'dist', 'sky', 'sun-light.js'));
    let page = await openWith(vdb);
    let v = await view(page);
    assert.equal(v.state.up, 'y', 'OpenVDB is y-up');
    assert.equal(v.info.suns[0].source, 'default');
    assert.deepEqual(v.state.light.xyz, enuToWorld(defaultSun(null).enu, 'y'));
    // Framed: the camera looks at the cloud from 25 degrees above the horizontal (y up).
    const d = v.state.camera.map((x, i) => x - v.state.target[i]);
    const elevation = Math.asin(d[1] / Math.hypot(...d)) * 180 / Math.PI;
    assert.ok(Math.abs(elevation - 25) < 0.01, `elevation ${elevation}`);
    assert.equal(v.info.optics.optics, 'density', 'the Disney cloud holds densities');
    await page.context().close();
    page = await openWith(rico);
    v = await view(page);
    assert.equal(v.state.up, 'z');
    assert.equal(v.info.optics.optics, 'droplets');
    assert.ok(v.info.optics.tauMax > 10, String(v.info.optics.tauMax));
    assert.equal(await page.locator('details.section:has(summary:text("Transfer function"))').isHidden(), true,
      'no transfer function with physical optics');
    await page.context().close();
  });

  // CloudView.groundShown: the default follows what the field is, not how many pieces it splits
  // into (the bundled Disney cloud is z-up and its stray wisps make it several clouds).
  test('the ground by default: off under the bundled Disney cloud (density, z up), on under the LES (cloud water)', async () => {
    let page = await b.page(400, 300);
    await page.goto(b.base + '#slices=30&jitter=0.5');
    await waitReady(page);
    let g = await page.evaluate(() => ({ up: cloudview.view.state.up, optics: cloudview.view.info.optics.optics,
      ground: cloudview.view.state.ground, shown: cloudview.view.groundShown }));
    assert.deepEqual(g, { up: 'z', optics: 'density', ground: null, shown: false });
    await page.context().close();
    page = await openWith(rico);
    assert.equal(await page.evaluate(() => cloudview.view.groundShown), true, 'cloud water in a z-up grid stands on the ground');
    await page.evaluate(() => cloudview.view.setState({ ground: false }));
    assert.equal(await page.evaluate(() => cloudview.view.groundShown), false, 'ground=0 turns it off');
    await page.context().close();
    page = await openWith(rico, 'slices=30&jitter=0.5&ground=0');
    assert.equal(await page.evaluate(() => cloudview.view.groundShown), false, 'a link\'s ground=0 holds for the new file');
    await page.context().close();
    // WRF QCLOUD as raw with its sidecar: kg/kg but no level heights, so the density path; still
    // cloud water in a z-up grid, so the ground is there.
    page = await openWith([qcloudRaw, qcloudRaw.replace(/\.raw$/, '.json')]);
    g = await page.evaluate(() => ({ optics: cloudview.view.info.optics.optics, quantity: cloudview.view.info.optics.quantity, shown: cloudview.view.groundShown }));
    assert.deepEqual(g, { optics: 'density', quantity: 'mixing-ratio', shown: true });
    await page.context().close();
  });
});
