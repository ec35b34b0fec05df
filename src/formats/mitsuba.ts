// Mitsuba grid volumes (.vol), as read by Mitsuba 0.6's "gridvolume" and Mitsuba 3's VolumeGrid:
//   bytes 0-2   'V' 'O' 'L'
//   byte  3     version, 3
//   int32 4     encoding: 1 float32, 2 float16, 3 uint8 (4, quantized, is not read)
//   int32 8-16  xres, yres, zres
//   int32 20    channels
//   float32 24  bounding box: xmin ymin zmin xmax ymax zmax
//   48          values, little endian, x fastest, then y, then z; channels interleaved per voxel
// Runs in the page as well as in Node: no Node imports.
import { type Grid, GridError, type ValueType, checkDims } from './grid.js';
import { decodeValues, encodeValues } from './values.js';

const MAGIC = 'VOL';
const VERSION = 3;
const HEADER_BYTES = 48;
/** Far more than any volume uses (Mitsuba 3 writes 1, 3 or 6); bounds a lying header. */
const MAX_CHANNELS = 1024;

interface Encoding { id: number; label: string; size: number; valueType: ValueType }
const ENCODINGS: Record<number, Encoding> = {
  1: { id: 1, label: 'float32', size: 4, valueType: 'float32' },
  // Grid has no float16 value type: half floats become float32 exactly; meta.encoding says float16.
  2: { id: 2, label: 'float16', size: 2, valueType: 'float32' },
  3: { id: 3, label: 'uint8', size: 1, valueType: 'uint8' },
};
const SUPPORTED = '1 (float32), 2 (float16) or 3 (uint8)';

export function parseMitsubaVol(bytes: Uint8Array, name: string): Grid {
  const view = new DataView(bytes.buffer, bytes.byteOffset, bytes.byteLength);
  const need = (offset: number, size: number, field: string) => {
    if (bytes.length < offset + size) {
      throw new GridError(name, field, 'file ends inside the header (truncated?)',
        `at least ${offset + size} bytes (the header is ${HEADER_BYTES})`, `${bytes.length} bytes`);
    }
  };

  need(0, 3, 'magic');
  const magic = String.fromCharCode(bytes[0], bytes[1], bytes[2]);
  if (magic !== MAGIC) {
    throw new GridError(name, 'magic', 'not a Mitsuba grid volume', JSON.stringify(MAGIC), JSON.stringify(magic));
  }
  need(3, 1, 'version');
  const version = bytes[3];
  if (version !== VERSION) {
    throw new GridError(name, 'version', 'unsupported .vol version', String(VERSION), String(version));
  }
  need(4, 4, 'encoding');
  const encodingId = view.getInt32(4, true);
  const encoding = ENCODINGS[encodingId];
  if (!encoding) {
    const why = encodingId === 4 ? 'encoding 4 (quantized uint8) is not supported' : `unknown encoding ${encodingId}`;
    throw new GridError(name, 'encoding', why, SUPPORTED, String(encodingId));
  }
  need(8, 12, 'resolution');
  const dims: [number, number, number] = [view.getInt32(8, true), view.getInt32(12, true), view.getInt32(16, true)];
  const count = checkDims(name, 'resolution', dims);
  need(20, 4, 'channels');
  const channels = view.getInt32(20, true);
  if (channels < 1 || channels > MAX_CHANNELS) {
    throw new GridError(name, 'channels', 'bad channel count', `1 to ${MAX_CHANNELS}`, String(channels));
  }
  need(24, 24, 'bounding box');
  const bbox: number[] = [];
  for (let i = 0; i < 6; i++) bbox.push(view.getFloat32(24 + 4 * i, true));
  const shownBox = bbox.map((v) => String(v)).join(' ');
  if (!bbox.every((v) => Number.isFinite(v))) {
    throw new GridError(name, 'bounding box', 'bad bounding box', '6 finite numbers', shownBox);
  }
  if (!(bbox[3] > bbox[0] && bbox[4] > bbox[1] && bbox[5] > bbox[2])) {
    throw new GridError(name, 'bounding box', 'each max must exceed its min', 'xmin<xmax, ymin<ymax, zmin<zmax', shownBox);
  }

  const dataBytes = count * channels * encoding.size;
  const found = bytes.length - HEADER_BYTES;
  const what = `${dims.join('x')}x${channels} ${encoding.label}`;
  if (found < dataBytes) {
    throw new GridError(name, 'data', `truncated for ${what}`, `${dataBytes} bytes`, `${found} bytes`);
  }
  if (found > dataBytes) {
    throw new GridError(name, 'data', `file is longer than ${what}`, `${dataBytes} bytes`, `${found} bytes`);
  }
  const payload = bytes.subarray(HEADER_BYTES);
  const data = decode(payload, encoding, count, channels);

  const meta: Record<string, string> = {
    version: String(version),
    encoding: encoding.label,
    channels: String(channels),
    bbox: shownBox,
  };
  if (channels > 1) meta.channel = `0 of ${channels} (the other channels are ignored)`;
  return {
    dims,
    data,
    valueType: encoding.valueType,
    spacing: [0, 1, 2].map((a) => (bbox[a + 3] - bbox[a]) / dims[a]) as [number, number, number],
    format: 'mitsuba-vol',
    name,
    meta,
  };
}

/** Channel 0 of each voxel as float32 (uint8 values as stored, 0..255). */
function decode(payload: Uint8Array, enc: Encoding, count: number, channels: number): Float32Array {
  if (channels === 1 && enc.id !== 2) return decodeValues(payload, enc.valueType, 'little', count);
  const out = new Float32Array(count);
  const stride = channels * enc.size;
  if (enc.id === 3) {
    for (let i = 0; i < count; i++) out[i] = payload[i * stride];
    return out;
  }
  const view = new DataView(payload.buffer, payload.byteOffset, payload.byteLength);
  if (enc.id === 1) {
    for (let i = 0; i < count; i++) out[i] = view.getFloat32(i * stride, true);
  } else {
    for (let i = 0; i < count; i++) out[i] = halfToFloat(view.getUint16(i * stride, true));
  }
  return out;
}

/** IEEE 754 binary16 to a number (exact: every half is a float32). */
export function halfToFloat(h: number): number {
  const sign = h & 0x8000 ? -1 : 1;
  const exp = (h >> 10) & 0x1f;
  const frac = h & 0x3ff;
  if (exp === 0) return sign * frac * 2 ** -24;
  if (exp === 0x1f) return frac ? NaN : sign * Infinity;
  return sign * (1 + frac / 1024) * 2 ** (exp - 15);
}

/**
 * Writes float32 values as a one-channel .vol (encoding 1). The bounding box is the world
 * frame's: voxel size h = 2 / max(dims), so the longest side spans [-1, 1], centred at the origin.
 */
export function writeMitsubaVol(grid: { dims: readonly [number, number, number] | number[]; data: Float32Array }): Uint8Array {
  const dims = [...grid.dims];
  const count = checkDims('writeMitsubaVol', 'dims', dims);
  if (grid.data.length !== count) {
    throw new GridError('writeMitsubaVol', 'data', 'length does not match dims', `${count} values`, `${grid.data.length} values`);
  }
  const out = new Uint8Array(HEADER_BYTES + count * 4);
  const view = new DataView(out.buffer);
  for (let i = 0; i < 3; i++) out[i] = MAGIC.charCodeAt(i);
  out[3] = VERSION;
  view.setInt32(4, 1, true);
  dims.forEach((d, a) => view.setInt32(8 + 4 * a, d, true));
  view.setInt32(20, 1, true);
  const h = 2 / Math.max(...dims);
  dims.forEach((d, a) => {
    view.setFloat32(24 + 4 * a, (-d * h) / 2, true);
    view.setFloat32(36 + 4 * a, (d * h) / 2, true);
  });
  out.set(encodeValues(grid.data, 'little'), HEADER_BYTES);
  return out;
}
