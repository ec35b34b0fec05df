// Image writers for `cloudview render`: PNG (8-bit RGB, zlib via node:zlib) and PFM (float).
import { deflateSync } from 'node:zlib';

const CRC_TABLE = (() => {
  const t = new Uint32Array(256);
  for (let n = 0; n < 256; n++) {
    let c = n;
    for (let k = 0; k < 8; k++) c = c & 1 ? 0xedb88320 ^ (c >>> 1) : c >>> 1;
    t[n] = c >>> 0;
  }
  return t;
})();

/** CRC-32 (ISO 3309, as PNG uses) of bytes. */
export function crc32(bytes: Uint8Array, crc = 0): number {
  let c = ~crc >>> 0;
  for (let i = 0; i < bytes.length; i++) c = CRC_TABLE[(c ^ bytes[i]) & 0xff] ^ (c >>> 8);
  return ~c >>> 0;
}

function chunk(type: string, data: Uint8Array): Uint8Array {
  const out = new Uint8Array(12 + data.length);
  const view = new DataView(out.buffer);
  view.setUint32(0, data.length);
  for (let i = 0; i < 4; i++) out[4 + i] = type.charCodeAt(i);
  out.set(data, 8);
  view.setUint32(8 + data.length, crc32(out.subarray(4, 8 + data.length)));
  return out;
}

/** Float RGB (3 per pixel, rows from the top) to bytes: round(clamp(v, 0, 1) * 255). */
export function toRgb8(rgb: Float32Array): Uint8Array {
  const out = new Uint8Array(rgb.length);
  for (let i = 0; i < rgb.length; i++) {
    const v = rgb[i];
    out[i] = Math.round((v > 0 ? (v < 1 ? v : 1) : 0) * 255);
  }
  return out;
}

/** A PNG file: 8-bit RGB, no interlace, each row with filter 0 (none). */
export function encodePng(width: number, height: number, rgb8: Uint8Array): Uint8Array {
  if (rgb8.length !== width * height * 3) {
    throw new Error(`encodePng: ${width}x${height} RGB needs ${width * height * 3} bytes, have ${rgb8.length}`);
  }
  const ihdr = new Uint8Array(13);
  const v = new DataView(ihdr.buffer);
  v.setUint32(0, width);
  v.setUint32(4, height);
  ihdr[8] = 8; // bit depth
  ihdr[9] = 2; // colour type: truecolour
  ihdr[10] = 0; ihdr[11] = 0; ihdr[12] = 0; // deflate, adaptive filtering, no interlace
  const stride = width * 3;
  const raw = new Uint8Array((stride + 1) * height);
  for (let y = 0; y < height; y++) {
    raw[y * (stride + 1)] = 0;
    raw.set(rgb8.subarray(y * stride, (y + 1) * stride), y * (stride + 1) + 1);
  }
  const parts = [
    Uint8Array.from([0x89, 0x50, 0x4e, 0x47, 0x0d, 0x0a, 0x1a, 0x0a]),
    chunk('IHDR', ihdr),
    chunk('IDAT', new Uint8Array(deflateSync(raw))),
    chunk('IEND', new Uint8Array(0)),
  ];
  const out = new Uint8Array(parts.reduce((s, p) => s + p.length, 0));
  let o = 0;
  for (const p of parts) { out.set(p, o); o += p.length; }
  return out;
}

/** A Portable Float Map: "PF" (RGB), little-endian (scale -1.0), rows bottom to top. */
export function encodePfm(width: number, height: number, rgb: Float32Array): Uint8Array {
  if (rgb.length !== width * height * 3) {
    throw new Error(`encodePfm: ${width}x${height} RGB needs ${width * height * 3} floats, have ${rgb.length}`);
  }
  const header = new TextEncoder().encode(`PF\n${width} ${height}\n-1.0\n`);
  const out = new Uint8Array(header.length + rgb.length * 4);
  out.set(header, 0);
  const view = new DataView(out.buffer, header.length);
  const stride = width * 3;
  for (let y = 0; y < height; y++) {
    const src = (height - 1 - y) * stride, dst = y * stride * 4;
    for (let i = 0; i < stride; i++) view.setFloat32(dst + i * 4, rgb[src + i], true);
  }
  return out;
}
