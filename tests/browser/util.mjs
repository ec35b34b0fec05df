// Pixel statistics and page actions shared by the browser tests. Images are { w, h, data }
// with RGBA bytes, rows bottom-up as WebGL's readPixels returns them (flip where it matters).
import { test } from 'node:test';
import { haveChromium, CHROMIUM } from './harness.mjs';

/** Set (to anything but '', 0 or false) by CI services: CI=true on GitHub Actions, GitLab, ... */
export const underCi = !['', '0', 'false'].includes((process.env.CI ?? '').toLowerCase());

/**
 * The `skip` option for every browser suite: a clear message when Chromium is missing. Under CI
 * a missing Chromium fails instead (the browser tests are all that guards the shaders): each
 * browser test file then has one failing test saying so.
 */
export const skipNoChromium = haveChromium ? false
  : `Chromium not found at ${CHROMIUM} (set CHROMIUM_PATH, or apt-get install chromium); browser tests skipped`;
if (!haveChromium && underCi) {
  test('Chromium is there (required under CI)', () => {
    throw new Error(`Chromium not found at ${CHROMIUM} and CI=${process.env.CI}: under CI the browser tests must run, not skip `
      + '(apt-get install chromium, or set CHROMIUM_PATH)');
  });
}

/** Pixels of a canvas found by a function run in the page (e.g. one inside a shadow root). */
export async function pixelsOf(page, find, arg) {
  const handle = await page.evaluateHandle(find, arg);
  try {
    return await handle.evaluate((c) => {
      const gl = c.getContext('webgl2');
      const w = gl.drawingBufferWidth, h = gl.drawingBufferHeight;
      const px = new Uint8Array(w * h * 4);
      gl.readPixels(0, 0, w, h, gl.RGBA, gl.UNSIGNED_BYTE, px);
      return { w, h, data: Array.from(px) };
    });
  } finally {
    await handle.dispose();
  }
}

const px = (img, i) => [img.data[4 * i], img.data[4 * i + 1], img.data[4 * i + 2]];
const maxChannelDiff = (a, b) => Math.max(Math.abs(a[0] - b[0]), Math.abs(a[1] - b[1]), Math.abs(a[2] - b[2]));

/** Fraction of pixels whose colour differs by more than `threshold` (any channel) from the
 * corner pixel (the background: the cloud never reaches the corners in these views). */
export function cloudFraction(img, threshold = 10) {
  const corner = px(img, 0);
  let n = 0;
  for (let i = 0; i < img.w * img.h; i++) if (maxChannelDiff(px(img, i), corner) > threshold) n++;
  return n / (img.w * img.h);
}

/** A mask of the pixels that differ from the corner colour by more than `threshold`. */
export function cloudMask(img, threshold = 10) {
  const corner = px(img, 0);
  const m = new Uint8Array(img.w * img.h);
  for (let i = 0; i < m.length; i++) m[i] = maxChannelDiff(px(img, i), corner) > threshold ? 1 : 0;
  return m;
}

/** Per-pixel largest channel difference between two images of the same size. */
export function diffImage(a, b) {
  if (a.w !== b.w || a.h !== b.h) throw new Error(`image sizes differ: ${a.w}x${a.h} vs ${b.w}x${b.h}`);
  const d = new Uint8Array(a.w * a.h);
  for (let i = 0; i < d.length; i++) d[i] = maxChannelDiff(px(a, i), px(b, i));
  return d;
}

/** Mean and max of `values` over the pixels where mask(i) is true; count too. */
export function statsWhere(values, mask) {
  let sum = 0, max = 0, n = 0;
  for (let i = 0; i < values.length; i++) {
    if (!mask(i)) continue;
    sum += values[i];
    if (values[i] > max) max = values[i];
    n++;
  }
  return { mean: n ? sum / n : 0, max, n };
}

const luminance = (img, i) => 0.2126 * img.data[4 * i] + 0.7152 * img.data[4 * i + 1] + 0.0722 * img.data[4 * i + 2];

/** Mean luminance (0..255) of the pixels in a mask, split into the left and right halves. */
export function halfLuminance(img, mask) {
  const sums = [0, 0], counts = [0, 0];
  for (let y = 0; y < img.h; y++) {
    for (let x = 0; x < img.w; x++) {
      const i = y * img.w + x;
      if (!mask[i]) continue;
      const side = x < img.w / 2 ? 0 : 1;
      sums[side] += luminance(img, i);
      counts[side]++;
    }
  }
  return { left: sums[0] / Math.max(1, counts[0]), right: sums[1] / Math.max(1, counts[1]), counts };
}

/** Of the pixels whose luminance changed by more than `threshold` from a to b, per half of
 * the image (left, right): how many got darker and how many brighter. */
export function brighterDarker(a, b, threshold) {
  const out = { left: { darker: 0, brighter: 0 }, right: { darker: 0, brighter: 0 } };
  for (let y = 0; y < a.h; y++) {
    for (let x = 0; x < a.w; x++) {
      const i = y * a.w + x;
      const d = luminance(b, i) - luminance(a, i);
      if (Math.abs(d) <= threshold) continue;
      out[x < a.w / 2 ? 'left' : 'right'][d > 0 ? 'brighter' : 'darker']++;
    }
  }
  return out;
}

/** Luminances of the masked pixels, sorted. */
export function maskedLuminance(img, mask) {
  const out = [];
  for (let i = 0; i < mask.length; i++) if (mask[i]) out.push(luminance(img, i));
  return out.sort((x, y) => x - y);
}

export function sameImage(a, b) {
  return a.w === b.w && a.h === b.h && a.data.length === b.data.length && a.data.every((v, i) => v === b.data[i]);
}

/** Drops a file on the page's window as a user would: dragenter, dragover, drop, each a
 * DragEvent carrying a DataTransfer with the File. Returns the ready flag right after. */
export async function dropFile(page, bytes, name) {
  return page.evaluate(([arr, fileName]) => {
    const file = new File([new Uint8Array(arr)], fileName, { type: 'application/octet-stream' });
    const dt = new DataTransfer();
    dt.items.add(file);
    for (const type of ['dragenter', 'dragover', 'drop']) {
      window.dispatchEvent(new DragEvent(type, { dataTransfer: dt, bubbles: true, cancelable: true }));
    }
    return document.documentElement.dataset.ready ?? null;
  }, [Array.from(bytes), name]);
}

/** Sets the page view's light (a change that re-shades); returns the ready flag read right
 * after the call (it must have cleared), then waits for it to come back. */
export async function setLightAndWait(page, light, waitReady) {
  const flag = await page.evaluate((l) => {
    globalThis.cloudview.view.setLight(l);
    return document.documentElement.dataset.ready ?? null;
  }, light);
  await waitReady(page);
  return flag;
}

/** PSNR (dB, over 8-bit values) of two equally long arrays, with the largest |difference| and
 * how many values differ. Infinity when they are equal. */
export function psnr(a, b) {
  let se = 0, max = 0, off = 0;
  for (let i = 0; i < a.length; i++) {
    const d = a[i] - b[i];
    se += d * d;
    if (Math.abs(d) > max) max = Math.abs(d);
    if (d) off++;
  }
  const mse = se / a.length;
  return { db: mse === 0 ? Infinity : 10 * Math.log10((255 * 255) / mse), max, off };
}

/** WebGL pixels { w, h, data } (RGBA, bottom-up) as RGB rows from the top, like Core.render's
 * and Core.renderPhysical's output. */
export function flipToRgb(img) {
  const out = new Uint8Array(img.w * img.h * 3);
  for (let y = 0; y < img.h; y++) for (let x = 0; x < img.w; x++) {
    const s = 4 * ((img.h - 1 - y) * img.w + x), d = 3 * (y * img.w + x);
    out[d] = img.data[s]; out[d + 1] = img.data[s + 1]; out[d + 2] = img.data[s + 2];
  }
  return out;
}

/** Max and count of per-channel differences (RGB) of two w x h RGBA bottom-up images, and
 * where the max is (column, row from the top; null when they are equal). */
export function channelDiff(a, b, w, h) {
  let max = 0, off = 0, at = -1;
  for (let i = 0; i < a.length; i++) {
    if ((i & 3) === 3) continue;
    const d = Math.abs(a[i] - b[i]);
    if (d) off++;
    if (d > max) { max = d; at = i >> 2; }
  }
  return { max, off, at: at < 0 ? null : [at % w, h - 1 - Math.floor(at / w)] };
}

/** Mean of R + G + B over the pixels of a w x h RGBA bottom-up image within `radius` of
 * (cx, cy) (row from the top). */
export function discBrightness(data, w, h, [cx, cy], radius) {
  let s = 0, n = 0;
  for (let y = 0; y < h; y++) for (let x = 0; x < w; x++) {
    if (Math.hypot(x - cx, y - cy) > radius) continue;
    const o = 4 * ((h - 1 - y) * w + x);
    s += data[o] + data[o + 1] + data[o + 2];
    n++;
  }
  return s / n;
}
