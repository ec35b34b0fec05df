// A Zarr store over a directory on disk, for the CLI: keys are read lazily, one file each, with
// a size cap per key and in all; keys that would leave the directory are refused.
import { readFile, readdir, stat } from 'node:fs/promises';
import { join } from 'node:path';
import type { ZarrStore } from '../formats/zarr.js';

export interface DirStoreOptions {
  /** Largest file read for one key (bytes). */
  maxKeyBytes?: number;
  /** Largest total read through this store (bytes). */
  maxTotalBytes?: number;
}

export const DEFAULT_DIR_KEY_BYTES = 2 ** 30;
export const DEFAULT_DIR_TOTAL_BYTES = 2 ** 31;

/** Root metadata keys that make a directory a Zarr store. */
export const ZARR_ROOT_KEYS = ['.zarray', '.zgroup', '.zmetadata', 'zarr.json'];

/** Why a key is refused, or null when it is a plain relative path inside the store. */
export function badZarrKey(key: string): string | null {
  if (typeof key !== 'string' || key === '') return 'empty key';
  if (key.includes('\0')) return 'NUL in key';
  if (key.includes('\\')) return 'backslash in key';
  if (key.startsWith('/') || /^[A-Za-z]:/.test(key)) return 'absolute path';
  const parts = key.split('/');
  if (parts.some((p) => p === '..')) return '".." in key';
  if (parts.some((p) => p === '' || p === '.')) return 'empty or "." path segment';
  return null;
}

function isMissing(e: unknown): boolean {
  const code = (e as NodeJS.ErrnoException)?.code;
  return code === 'ENOENT' || code === 'ENOTDIR';
}

/** A store reading DIR/key; a missing file (or a folder) is a missing key (null). */
export function zarrDirStore(dir: string, options: DirStoreOptions = {}): ZarrStore {
  const maxKey = options.maxKeyBytes ?? DEFAULT_DIR_KEY_BYTES;
  const maxTotal = options.maxTotalBytes ?? DEFAULT_DIR_TOTAL_BYTES;
  let total = 0;
  return async (key) => {
    const bad = badZarrKey(key);
    if (bad) throw new Error(`refused key ${JSON.stringify(key)}: ${bad}`);
    const path = join(dir, ...key.split('/'));
    let size: number;
    try {
      const st = await stat(path);
      if (st.isDirectory()) return null;
      if (!st.isFile()) throw new Error('not a regular file');
      size = st.size;
    } catch (e) {
      if (isMissing(e)) return null;
      throw e;
    }
    if (size > maxKey) throw new Error(`file too large (${size} bytes, limit ${maxKey} bytes per key)`);
    if (total + size > maxTotal) throw new Error(`store too large (${total + size} bytes read, limit ${maxTotal} bytes in all)`);
    let bytes: Uint8Array;
    try {
      bytes = new Uint8Array(await readFile(path));
    } catch (e) {
      if (isMissing(e)) return null;
      throw e;
    }
    if (bytes.length > maxKey) throw new Error(`file too large (${bytes.length} bytes, limit ${maxKey} bytes per key)`);
    total += bytes.length;
    if (total > maxTotal) throw new Error(`store too large (over the limit of ${maxTotal} bytes in all)`);
    return bytes;
  };
}

/** True when DIR has Zarr metadata at its root. */
export async function isZarrDir(dir: string): Promise<boolean> {
  for (const k of ZARR_ROOT_KEYS) {
    try {
      if ((await stat(join(dir, k))).isFile()) return true;
    } catch {
      // not there
    }
  }
  return false;
}

/**
 * The metadata keys under DIR (".zgroup", "a/.zarray", "b/zarr.json", ...), for groups without
 * consolidated metadata. Does not descend into arrays (their folders hold only chunks), nor
 * deeper than maxDepth, nor past maxEntries directory entries in all.
 */
export async function listZarrDir(dir: string, { maxDepth = 16, maxEntries = 100000 } = {}): Promise<string[]> {
  const keys: string[] = [];
  let seen = 0;
  const walk = async (rel: string, depth: number): Promise<void> => {
    let entries;
    try {
      entries = await readdir(join(dir, ...rel.split('/').filter(Boolean)), { withFileTypes: true });
    } catch {
      return;
    }
    seen += entries.length;
    if (seen > maxEntries) return;
    const names = new Set(entries.map((e) => e.name));
    const pre = rel ? `${rel}/` : '';
    for (const k of ZARR_ROOT_KEYS.concat('.zattrs')) if (names.has(k)) keys.push(`${pre}${k}`);
    if (names.has('.zarray')) return;
    if (names.has('zarr.json')) {
      try {
        const b = await readFile(join(dir, ...rel.split('/').filter(Boolean), 'zarr.json'));
        if (b.length < 2 ** 24 && (JSON.parse(b.toString('utf8')) as { node_type?: unknown }).node_type === 'array') return;
      } catch {
        // unreadable: the dataset reports it when it reads the key
      }
    }
    if (depth >= maxDepth) return;
    for (const e of entries) {
      if (e.isDirectory() && !e.name.startsWith('.')) await walk(`${pre}${e.name}`, depth + 1);
      if (seen > maxEntries) return;
    }
  };
  await walk('', 0);
  return keys;
}
