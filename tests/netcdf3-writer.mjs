// A small NetCDF-3 writer (CDF-1, CDF-2, CDF-5) for tests that need multi-variable, multi-step
// files (also the NetCDF-3 reader tests' writer); its buffer grows; plus a WRF-like
// file maker for the page tests (two cloud variables and a 2-D one, a few time steps).

/** code, byte size, DataView setter. */
const T = {
  byte: [1, 1, 'setInt8'], char: [2, 1, 'setUint8'], short: [3, 2, 'setInt16'], int: [4, 4, 'setInt32'],
  float: [5, 4, 'setFloat32'], double: [6, 8, 'setFloat64'], ubyte: [7, 1, 'setUint8'], ushort: [8, 2, 'setUint16'],
  uint: [9, 4, 'setUint32'], int64: [10, 8, 'setBigInt64'], uint64: [11, 8, 'setBigUint64'],
};
const pad4 = (n) => Math.ceil(n / 4) * 4;

class Out {
  constructor() { this.buf = new Uint8Array(1 << 16); this.view = new DataView(this.buf.buffer); this.pos = 0; this.end = 0; }
  /** Grows the buffer (this copy of the writer takes files of any size). */
  room(n) {
    if (this.pos + n > this.buf.length) {
      const b = new Uint8Array(Math.max(2 * this.buf.length, this.pos + n));
      b.set(this.buf);
      this.buf = b;
      this.view = new DataView(b.buffer);
    }
  }
  moved(n) { this.pos += n; if (this.pos > this.end) this.end = this.pos; }
  u8(v) { this.room(1); this.view.setUint8(this.pos, v); this.moved(1); }
  u32(v) { this.room(4); this.view.setUint32(this.pos, v >>> 0); this.moved(4); }
  u64(v) { this.room(8); this.view.setBigUint64(this.pos, BigInt(v)); this.moved(8); }
  value(type, v) {
    const [, size, set] = T[type];
    this.room(size);
    this.view[set](this.pos, size === 8 && type.endsWith('64') ? BigInt(v) : v);
    this.moved(size);
  }
  pad() { while (this.pos % 4) this.u8(0); }
  bytes() { return this.buf.slice(0, Math.max(this.pos, this.end)); }
}

/**
 * spec: { version, dims: [[name, length]] (0 = record), gatts, vars: [{ name, dims: [ids], type,
 * atts, data }] }, atts: [[name, type, values | string]]; record var data: all records, record-major.
 * Returns { bytes, headerLength }.
 */
export function writeNc(spec) {
  const v5 = spec.version === 5;
  const recDim = spec.dims.findIndex(([, n]) => n === 0);
  const isRec = (v) => v.dims.length > 0 && v.dims[0] === recDim;
  const slab = (v) => v.dims.slice(isRec(v) ? 1 : 0).reduce((n, d) => n * spec.dims[d][1], 1) * T[v.type][1];
  const recVars = spec.vars.filter(isRec);
  const numrecs = recVars.length ? recVars[0].data.length / (slab(recVars[0]) / T[recVars[0].type][1]) : 0;

  function header(o, begins) {
    const nonNeg = (n) => (v5 ? o.u64(n) : o.u32(n));
    const offset = (n) => (spec.version === 1 ? o.u32(n) : o.u64(n));
    const name = (s) => { const b = new TextEncoder().encode(s); nonNeg(b.length); for (const x of b) o.u8(x); o.pad(); };
    const atts = (list) => {
      if (!list || !list.length) { o.u32(0); nonNeg(0); return; }
      o.u32(0x0c); nonNeg(list.length);
      for (const [n, type, values] of list) {
        name(n); o.u32(T[type][0]);
        if (type === 'char') { const b = new TextEncoder().encode(values); nonNeg(b.length); for (const x of b) o.u8(x); }
        else { nonNeg(values.length); for (const x of values) o.value(type, x); }
        o.pad();
      }
    };
    o.u8(0x43); o.u8(0x44); o.u8(0x46); o.u8(spec.version);
    if (spec.streaming) { o.u32(0xffffffff); if (v5) o.u32(0xffffffff); } else nonNeg(numrecs);
    if (spec.dims.length) { o.u32(0x0a); nonNeg(spec.dims.length); for (const [n, len] of spec.dims) { name(n); nonNeg(len); } }
    else { o.u32(0); nonNeg(0); }
    atts(spec.gatts);
    if (spec.vars.length) {
      o.u32(0x0b); nonNeg(spec.vars.length);
      spec.vars.forEach((v, i) => {
        name(v.name); nonNeg(v.dims.length); for (const d of v.dims) nonNeg(d);
        atts(v.atts); o.u32(T[v.type][0]); nonNeg(pad4(slab(v))); offset(begins[i]);
      });
    } else { o.u32(0); nonNeg(0); }
  }
  // Pass 1: header size; then lay out fixed variables, then the interleaved records.
  const probe = new Out();
  header(probe, spec.vars.map(() => 0));
  const headerLength = probe.pos;
  const begins = [];
  let at = headerLength;
  for (const v of spec.vars) if (!isRec(v)) { begins[spec.vars.indexOf(v)] = at; at += pad4(slab(v)); }
  const recStart = at;
  const recsize = recVars.length === 1 ? slab(recVars[0]) : recVars.reduce((n, v) => n + pad4(slab(v)), 0);
  let r = recStart;
  for (const v of recVars) { begins[spec.vars.indexOf(v)] = r; r += pad4(slab(v)); }
  const o = new Out();
  header(o, begins);
  if (o.pos !== headerLength) throw new Error(`header length ${o.pos}, expected ${headerLength}`);
  spec.vars.forEach((v, i) => {
    const per = slab(v) / T[v.type][1];
    if (!isRec(v)) {
      o.pos = begins[i];
      for (const x of v.data) o.value(v.type, x);
    } else {
      for (let t = 0; t < numrecs; t++) {
        o.pos = begins[i] + t * recsize;
        for (let k = 0; k < per; k++) o.value(v.type, v.data[t * per + k]);
      }
    }
  });
  o.pos = recVars.length ? recStart + numrecs * recsize : at;
  return { bytes: o.bytes(), headerLength };
}


/** Values of f over a C-order shape (last index fastest). */
export function cValues(f, ...shape) {
  const out = [];
  const rec = (prefix, d) => {
    if (d === shape.length) { out.push(f(...prefix)); return; }
    for (let n = 0; n < shape[d]; n++) rec([...prefix, n], d + 1);
  };
  rec([], 0);
  return out;
}

/**
 * A WRF-like NetCDF-3 file: QCLOUD and QICE [Time][bottom_top][south_north][west_east] (kg kg-1),
 * a blob each that moves along x with time (QICE higher up), HGT [south_north][west_east], and
 * optionally other variables. Returns the bytes.
 */
export function wrfLike({ nt = 3, nz = 16, ny = 20, nx = 24, t0 = 0, vars = ['QCLOUD', 'QICE'], units = 'kg kg-1', extra = [] } = {}) {
  const blob = (cx, cy, cz, r, peak) => (t, k, j, i) => {
    const x = (i + 0.5) / nx, y = (j + 0.5) / ny, z = (k + 0.5) / nz;
    const d2 = ((x - cx - 0.15 * (t + t0)) ** 2 + (y - cy) ** 2 + (z - cz) ** 2) / (r * r);
    return d2 < 1 ? peak * (1 - d2) : 0;
  };
  const fields = { QCLOUD: blob(0.3, 0.5, 0.35, 0.3, 2e-3), QICE: blob(0.35, 0.45, 0.7, 0.25, 1e-3) };
  const spec = {
    version: 1,
    dims: [['Time', 0], ['bottom_top', nz], ['south_north', ny], ['west_east', nx]],
    gatts: [['TITLE', 'char', 'OUTPUT FROM cloudview TEST'], ['DX', 'float', [3000]], ['DY', 'float', [3000]]],
    vars: [
      { name: 'HGT', dims: [2, 3], type: 'float', atts: [['units', 'char', 'm']], data: cValues((j, i) => j + i, ny, nx) },
      ...vars.map((name) => ({ name, dims: [0, 1, 2, 3], type: 'float', atts: [['units', 'char', units]],
        data: cValues(fields[name] ?? fields.QCLOUD, nt, nz, ny, nx) })),
      ...extra,
    ],
  };
  return writeNc(spec).bytes;
}
