// Headless Chromium (Debian's, through playwright-core) with SwiftShader WebGL2, and the
// page served from dist/public on a free loopback port.
import { existsSync } from 'node:fs';
import { join } from 'node:path';
import { root } from '../helpers.mjs';

export const CHROMIUM = process.env.CHROMIUM_PATH || '/usr/bin/chromium';
export const haveChromium = existsSync(CHROMIUM);
export const CHROMIUM_ARGS = ['--headless=new', '--no-sandbox', '--use-angle=swiftshader', '--enable-unsafe-swiftshader',
  '--disable-background-networking', '--disable-component-update', '--disable-sync', '--no-first-run',
  '--ignore-gpu-blocklist', '--enable-webgl'];

export async function launch() {
  const { chromium } = await import('playwright-core');
  const { startServer } = await import(join(root, 'scripts', 'serve.mjs'));
  const server = await startServer(0);
  const base = `http://127.0.0.1:${server.address().port}/`;
  const browser = await chromium.launch({ executablePath: CHROMIUM, args: CHROMIUM_ARGS, headless: true });
  return {
    base, browser,
    async page(width = 640, height = 480) {
      const context = await browser.newContext({ viewport: { width, height }, deviceScaleFactor: 1 });
      const page = await context.newPage();
      const errors = [];
      page.on('pageerror', (e) => errors.push(String(e)));
      page.on('console', (m) => { if (m.type() === 'error') errors.push(m.text()); });
      page.errors = errors;
      return page;
    },
    async close() {
      await browser.close();
      await new Promise((r) => server.close(r));
    },
  };
}

/** Waits for the page's data-ready flag (loaded, shaded, drawn). */
export async function waitReady(page, timeout = 60000) {
  await page.waitForFunction(() => document.documentElement.dataset.ready === '1', null, { timeout, polling: 100 });
}

/** Canvas pixels (RGBA) of the page's main view, read back through WebGL. */
export async function canvasPixels(page, selector = '#view') {
  return page.evaluate((sel) => {
    const c = document.querySelector(sel);
    const gl = c.getContext('webgl2');
    const w = gl.drawingBufferWidth, h = gl.drawingBufferHeight;
    const px = new Uint8Array(w * h * 4);
    gl.readPixels(0, 0, w, h, gl.RGBA, gl.UNSIGNED_BYTE, px);
    return { w, h, data: Array.from(px) };
  }, selector);
}
