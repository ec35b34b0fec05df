// A small Zarr v2/v3 store writer for the Zarr tests (tests/formats/zarr-dataset.test.mjs,
// tests/cli/zarr-cli.test.mjs): float32 arrays whose values come from a formula valueAt(seed,
// index), chunked, optionally zlib/gzip-compressed, as a Map of key -> bytes. The expected grids
// come from the same formula, not from the reader.
import { deflateSync, gzipSync } from 'node:zlib';

const enc = new TextEncoder();
export const json = (o) => enc.encode(JSON.stringify(o));
export const product = (a) => a.reduce((x, y) => x * y, 1);

/** All index tuples of a shape, C order (last fastest). */
export function* indices(shape) {
  for (let flat = 0; flat < product(shape); flat++) {
    const idx = new Array(shape.length);
    let r = flat;
    for (let d = shape.length - 1; d >= 0; d--) {
      idx[d] = r % shape[d];
      r = Math.floor(r / shape[d]);
    }
    yield idx;
  }
}

const compress = { none: (b) => b, zlib: (b) => deflateSync(b), gzip: (b) => gzipSync(b) };

/** The writer for one formula valueAt(seed, index) -> number. */
export function zarrWriter(valueAt) {
  /** float32 little-endian bytes of chunk ci (C order, full chunk, fill 0 outside). */
  function chunkBytes(seed, shape, chunks, ci) {
    const b = new Uint8Array(product(chunks) * 4);
    const v = new DataView(b.buffer);
    let k = 0;
    for (const li of indices(chunks)) {
      const idx = li.map((w, d) => ci[d] * chunks[d] + w);
      v.setFloat32(4 * k++, idx.every((x, d) => x < shape[d]) ? valueAt(seed, idx) : 0, true);
    }
    return b;
  }

  /** Expected values (x fastest, float32) of one time step. */
  function values(seed, shape, time = 0) {
    const spatial = shape.length === 4 ? shape.slice(1) : shape;
    return [...indices(spatial)].map((idx) => Math.fround(valueAt(seed, shape.length === 4 ? [time, ...idx] : idx)));
  }

  /** Adds a v2 array at `path` ("" = root) to `files`. */
  function addV2(files, path, seed, shape, chunks, { compressor = 'zlib', attrs, dims } = {}) {
    const p = path ? `${path}/` : '';
    files.set(`${p}.zarray`, json({
      zarr_format: 2, shape, chunks, dtype: '<f4', compressor: compressor === 'none' ? null : { id: compressor, level: 1 },
      fill_value: 0, order: 'C', filters: null,
    }));
    const a = { ...(attrs ?? {}) };
    if (dims) a._ARRAY_DIMENSIONS = dims;
    if (attrs || dims) files.set(`${p}.zattrs`, json(a));
    for (const ci of indices(shape.map((s, d) => Math.ceil(s / chunks[d])))) {
      files.set(`${p}${ci.join('.')}`, compress[compressor](chunkBytes(seed, shape, chunks, ci)));
    }
    return files;
  }

  /** Adds a v3 array at `path` to `files`. */
  function addV3(files, path, seed, shape, chunks, { compressor = 'gzip', attrs = {}, dims } = {}) {
    const p = path ? `${path}/` : '';
    const codecs = [{ name: 'bytes', configuration: { endian: 'little' } }];
    if (compressor !== 'none') codecs.push({ name: compressor, configuration: { level: 1 } });
    const meta = {
      zarr_format: 3, node_type: 'array', shape, data_type: 'float32',
      chunk_grid: { name: 'regular', configuration: { chunk_shape: chunks } },
      chunk_key_encoding: { name: 'default', configuration: { separator: '/' } },
      fill_value: 0, codecs, attributes: attrs,
    };
    if (dims) meta.dimension_names = dims;
    files.set(`${p}zarr.json`, json(meta));
    for (const ci of indices(shape.map((s, d) => Math.ceil(s / chunks[d])))) {
      files.set(`${p}${['c', ...ci].join('/')}`, compress[compressor](chunkBytes(seed, shape, chunks, ci)));
    }
    return files;
  }

  return { chunkBytes, values, addV2, addV3 };
}

/** Adds v2 consolidated metadata (.zmetadata) of every .zarray/.zattrs/.zgroup in `files`. */
export function consolidateV2(files) {
  const metadata = {};
  for (const [k, v] of files) if (/(^|\/)\.z(array|attrs|group)$/.test(k)) metadata[k] = JSON.parse(new TextDecoder().decode(v));
  files.set('.zmetadata', json({ zarr_consolidated_format: 1, metadata }));
  return files;
}
