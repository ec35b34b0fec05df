// JSON sidecars for headerless raw grids: foo.raw + foo.json, the convention of
// shared/data/real (see its README). The sidecar gives what --dims/--type/--endian would:
//   dims_xyz        [nx, ny, nz]                         required
//   dtype           float32 | uint8 | uint16             default float32
//   byte_order      little | big                         default little
//   memory_order    must start "x fastest" when given (the only order raw files have here)
//   units, variable strings, kept in meta
//   dx_m, dy_m      horizontal spacing in metres
//   z_levels_km     the nz level heights in km (may be uneven -> Grid.levels in metres,
//                   spacing[2] their mean gap); or dz_m, an even vertical spacing in metres
//   voxel_size_world  isotropic spacing (file units) for axes without a metre spacing
// Spacing is used only when all three axes get one; otherwise it stays [1, 1, 1] and
// meta.spacing says why. Pure (no Node imports): the page reads dropped foo.raw + foo.json too.
import { type Grid, GridError, checkDims } from './grid.js';
import { type RawType, parseRaw } from './raw.js';
import { type Endian, bytesPerValue } from './values.js';
import { levelsAreEven } from './resample.js';

export interface RawSidecar {
  dims: [number, number, number];
  type: RawType;
  endian: Endian;
  spacing: [number, number, number];
  /** Level heights in metres when z_levels_km are uneven. */
  levels?: number[];
  /** units, variable, sidecar (the JSON's name), spacingUnits, source, license, ... */
  meta: Record<string, string>;
}

/** Largest sidecar accepted (bytes). */
export const MAX_SIDECAR_BYTES = 2 ** 20;

const DTYPES: Record<string, RawType> = {
  float32: 'float32', f32: 'float32', float: 'float32',
  uint8: 'uint8', u8: 'uint8',
  uint16: 'uint16', u16: 'uint16',
};

type Json = Record<string, unknown>;

function show(v: unknown): string {
  let s: string;
  try {
    s = JSON.stringify(v) ?? String(v);
  } catch {
    s = String(v);
  }
  return s.length > 60 ? `${s.slice(0, 60)}...` : s;
}

/** The sidecar's name for a raw file's name ("a/foo.raw" -> "a/foo.json"), or null when it does not end in .raw. */
export function sidecarNameFor(rawName: string): string | null {
  return /\.raw$/i.test(rawName) ? `${rawName.slice(0, -4)}.json` : null;
}

/** Decimal km to metres without binary noise (0.438 -> 438). */
function kmToMetres(km: number): number {
  const m = /^(-?(?:\d+\.?\d*|\.\d+))(?:e([+-]?\d+))?$/i.exec(String(km));
  return m ? Number(`${m[1]}e${(m[2] ? Number(m[2]) : 0) + 3}`) : km * 1000;
}

function positive(j: Json, key: string, f: string): number | undefined {
  if (!(key in j)) return undefined;
  const v = j[key];
  if (typeof v !== 'number' || !Number.isFinite(v) || v <= 0) {
    throw new GridError(f, key, 'not a positive number', 'a positive number', show(v));
  }
  return v;
}

function text(j: Json, key: string, f: string): string | undefined {
  if (!(key in j) || j[key] === null) return undefined;
  const v = j[key];
  if (typeof v !== 'string') throw new GridError(f, key, 'not a string', 'a string', show(v));
  return v;
}

/** Parses a sidecar; GridErrors name the JSON file and the field, with what was expected and found. */
export function parseRawSidecar(jsonBytes: Uint8Array, jsonName: string): RawSidecar {
  const f = jsonName;
  if (jsonBytes.length > MAX_SIDECAR_BYTES) {
    throw new GridError(f, 'json', 'sidecar too large', `at most ${MAX_SIDECAR_BYTES} bytes`, `${jsonBytes.length} bytes`);
  }
  let parsed: unknown;
  try {
    parsed = JSON.parse(new TextDecoder('utf-8').decode(jsonBytes));
  } catch (e) {
    throw new GridError(f, 'json', `not valid JSON (${e instanceof Error ? e.message : String(e)})`, 'a JSON object');
  }
  if (typeof parsed !== 'object' || parsed === null || Array.isArray(parsed)) {
    throw new GridError(f, 'json', 'not a JSON object', 'an object with dims_xyz, dtype, ...', show(parsed));
  }
  const j = parsed as Json;

  if (!('dims_xyz' in j)) throw new GridError(f, 'dims_xyz', 'missing', '[NX, NY, NZ]', 'none');
  const d = j.dims_xyz;
  if (!Array.isArray(d) || d.length !== 3 || !d.every((x) => Number.isSafeInteger(x) && (x as number) >= 1)) {
    throw new GridError(f, 'dims_xyz', 'bad grid size', '[NX, NY, NZ] (three positive integers)', show(d));
  }
  const dims: [number, number, number] = [d[0] as number, d[1] as number, d[2] as number];
  checkDims(f, 'dims_xyz', dims);

  let type: RawType = 'float32';
  if ('dtype' in j) {
    const t = typeof j.dtype === 'string' ? DTYPES[j.dtype.trim().toLowerCase()] : undefined;
    if (!t) throw new GridError(f, 'dtype', 'unsupported raw type', 'float32, uint8 or uint16', show(j.dtype));
    type = t;
  }
  let endian: Endian = 'little';
  if ('byte_order' in j) {
    const e = j.byte_order;
    if (e !== 'little' && e !== 'big') throw new GridError(f, 'byte_order', 'unknown byte order', 'little or big', show(e));
    endian = e;
  }
  const order = text(j, 'memory_order', f);
  if (order !== undefined && !/^\s*x[ -]fastest/i.test(order)) {
    throw new GridError(f, 'memory_order', 'unsupported memory order', 'x fastest, then y, then z', show(order));
  }

  const meta: Record<string, string> = { sidecar: jsonName };
  for (const key of ['variable', 'units', 'source', 'license', 'vertical', 'up_axis'] as const) {
    const v = text(j, key, f);
    if (v !== undefined) meta[key] = v;
  }

  // Spacing, axis by axis: metres first, then voxel_size_world.
  const dx = positive(j, 'dx_m', f);
  const dy = positive(j, 'dy_m', f);
  const dzEven = positive(j, 'dz_m', f);
  let world: [number, number, number] | undefined;
  if ('voxel_size_world' in j) {
    const v = j.voxel_size_world;
    if (typeof v === 'number' && Number.isFinite(v) && v > 0) world = [v, v, v];
    else if (Array.isArray(v) && v.length === 3 && v.every((x) => typeof x === 'number' && Number.isFinite(x) && x > 0)) {
      world = [v[0] as number, v[1] as number, v[2] as number];
    } else {
      throw new GridError(f, 'voxel_size_world', 'not a positive number', 'a positive number (or three)', show(v));
    }
  }
  let levels: number[] | undefined;
  let dz: number | undefined;
  if ('z_levels_km' in j) {
    const z = j.z_levels_km;
    if (!Array.isArray(z) || !z.every((x) => typeof x === 'number' && Number.isFinite(x))) {
      throw new GridError(f, 'z_levels_km', 'not a list of numbers', `${dims[2]} heights in km (nz)`, show(z));
    }
    if (z.length !== dims[2]) {
      throw new GridError(f, 'z_levels_km', 'one level per z layer', `${dims[2]} levels (nz of dims_xyz)`, `${z.length} levels`);
    }
    const m = (z as number[]).map(kmToMetres);
    for (let k = 1; k < m.length; k++) {
      if (!(m[k] > m[k - 1])) {
        throw new GridError(f, `z_levels_km[${k}]`, 'levels must rise', `more than ${z[k - 1]}`, show(z[k]));
      }
    }
    if (m.length > 1) {
      dz = (m[m.length - 1] - m[0]) / (m.length - 1);
      if (!levelsAreEven(m)) levels = m;
    }
    meta['z levels'] = `${m[0]}..${m[m.length - 1]} m${m.length > 1 ? (levels ? ', uneven' : `, every ${dz}`) : ''}`;
  }
  dz ??= dzEven;
  if (dz === undefined && dims[2] === 1 && dx !== undefined && dy !== undefined) dz = (dx + dy) / 2;
  const metres = [dx, dy, dz];
  const axes = metres.map((v, i) => v ?? world?.[i]);
  let spacing: [number, number, number] = [1, 1, 1];
  if (axes.every((v) => v !== undefined)) {
    spacing = [axes[0]!, axes[1]!, axes[2]!];
    if (metres.every((v) => v !== undefined)) meta.spacingUnits = 'm';
  } else {
    levels = undefined;
    if (metres.some((v) => v !== undefined)) {
      const have = (['dx_m', 'dy_m', 'z'] as const).filter((_k, i) => metres[i] !== undefined);
      meta.spacing = `only ${have.join(', ')} given (no ${['dx_m', 'dy_m', 'z_levels_km or dz_m'].filter((_k, i) => metres[i] === undefined).join(', ')}): spacing left at 1, 1, 1`;
    }
  }
  const out: RawSidecar = { dims, type, endian, spacing, meta };
  if (levels) out.levels = levels;
  return out;
}

/**
 * Reads a raw file with its parsed sidecar: exact length check (naming the sidecar when the
 * dims or dtype disagree with the file), then spacing, levels and meta from the sidecar.
 */
export function readRawWithSidecar(rawBytes: Uint8Array, rawName: string, sidecar: RawSidecar, endian?: Endian): Grid {
  const need = sidecar.dims.reduce((a, b) => a * b, 1) * bytesPerValue(sidecar.type);
  if (rawBytes.length !== need) {
    const jsonName = sidecar.meta.sidecar ?? 'the sidecar';
    throw new GridError(rawName, 'data',
      `${rawBytes.length < need ? 'shorter' : 'longer'} than dims_xyz ${sidecar.dims.join('x')} ${sidecar.type} of ${jsonName} say`,
      `${need} bytes`, `${rawBytes.length} bytes`);
  }
  const g = parseRaw(rawBytes, rawName, sidecar.dims, sidecar.type, endian ?? sidecar.endian);
  const grid: Grid = { ...g, spacing: [...sidecar.spacing], meta: { ...g.meta, ...sidecar.meta } };
  if (sidecar.levels) grid.levels = sidecar.levels.slice();
  return grid;
}
