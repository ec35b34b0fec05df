// Shared bad-input harness for every reader (after meshoptimizer's decode tests): every prefix
// of a valid file must fail cleanly, and seeded mutations (flipped bytes, rewritten header
// words) must either parse to a well-formed grid or fail with a GridError -- never a crash, a
// hang, a bare TypeError/RangeError, or a grid whose data does not match its dims.
// Used by tests/formats/*.test.mjs (a few thousand cases in CI) and by scripts/fuzz.mjs (long runs).
import assert from 'node:assert/strict';
import { GridError } from '../../dist/formats/grid.js';

/** Deterministic 32-bit PRNG (mulberry32). */
export function rng(seed) {
  let a = seed >>> 0;
  return () => {
    a = (a + 0x6d2b79f5) >>> 0;
    let t = a;
    t = Math.imul(t ^ (t >>> 15), t | 1);
    t ^= t + Math.imul(t ^ (t >>> 7), t | 61);
    return ((t ^ (t >>> 14)) >>> 0) / 4294967296;
  };
}

/** A parse result must be a grid that holds what it says (or the reader threw a GridError). */
export function assertWellFormed(grid, label) {
  assert.ok(grid && Array.isArray(grid.dims) && grid.dims.length === 3, `${label}: dims`);
  const n = grid.dims.reduce((a, b) => a * b, 1);
  assert.ok(grid.dims.every((d) => Number.isSafeInteger(d) && d >= 1), `${label}: dims ${grid.dims}`);
  assert.ok(grid.data instanceof Float32Array, `${label}: data is Float32Array`);
  assert.equal(grid.data.length, n, `${label}: data length matches dims`);
  assert.equal(grid.spacing.length, 3, `${label}: spacing`);
}

/** Runs parse(bytes) and classifies the outcome; throws (fails the test) on anything but a GridError. */
export async function outcome(parse, bytes, label) {
  try {
    const grid = await parse(bytes);
    assertWellFormed(grid, label);
    return 'parsed';
  } catch (e) {
    if (e instanceof GridError) {
      assert.ok(e.message.length > 0 && e.file !== undefined && e.field !== undefined, `${label}: error names file and field`);
      return 'error';
    }
    throw new Error(`${label}: ${e?.name ?? typeof e}: ${e?.message ?? e} (not a GridError)`, { cause: e });
  }
}

/**
 * Truncation loop: every prefix (or, for files over `every` bytes, `steps` evenly spaced
 * prefixes plus every prefix of the first 512 bytes) must fail with a GridError; the whole
 * file must parse. Returns the number of prefixes tried.
 */
export async function truncationLoop(parse, bytes, { steps = 200, exhaustiveBelow = 4096, headerBytes = 512 } = {}) {
  assertWellFormed(await parse(bytes), 'full file');
  const lengths = new Set();
  if (bytes.length <= exhaustiveBelow) for (let n = 0; n < bytes.length; n++) lengths.add(n);
  else {
    for (let n = 0; n < Math.min(headerBytes, bytes.length); n++) lengths.add(n);
    for (let s = 0; s < steps; s++) lengths.add(Math.floor((bytes.length * s) / steps));
    lengths.add(bytes.length - 1);
  }
  for (const n of lengths) {
    const r = await outcome(parse, bytes.subarray(0, n), `prefix ${n}/${bytes.length}`);
    assert.equal(r, 'error', `prefix of ${n} of ${bytes.length} bytes parsed; it must fail`);
  }
  return lengths.size;
}

/**
 * Seeded mutation fuzz: each case copies the file and applies 1..4 mutations (a flipped bit,
 * a random byte, a 32-bit word set to 0 / -1 / 2^31 / a small or huge number, a truncated
 * tail), mostly within the first `headerBytes` bytes where the structure lives.
 * Returns { parsed, errors } counts.
 */
export async function mutationFuzz(parse, bytes, { cases = 1000, seed = 1, headerBytes = 1024 } = {}) {
  const rand = rng(seed);
  const pick = (n) => Math.floor(rand() * n);
  const counts = { parsed: 0, errors: 0 };
  const words = [0, 0xffffffff, 0x80000000, 0x7fffffff, 1, 2, 255, 65536, 0x10000000];
  for (let c = 0; c < cases; c++) {
    let m = bytes.slice();
    const edits = 1 + pick(4);
    for (let e = 0; e < edits; e++) {
      const span = rand() < 0.8 ? Math.min(headerBytes, m.length) : m.length;
      if (span === 0) break;
      const at = pick(span);
      const kind = pick(5);
      if (kind === 0) m[at] ^= 1 << pick(8);
      else if (kind === 1) m[at] = pick(256);
      else if (kind === 2 || kind === 3) {
        const w = words[pick(words.length)];
        for (let b = 0; b < 4 && at + b < m.length; b++) m[at + b] = kind === 2 ? (w >>> (8 * b)) & 255 : (w >>> (24 - 8 * b)) & 255;
      } else m = m.slice(0, at);
    }
    const r = await outcome(parse, m, `mutation case ${c} (seed ${seed})`);
    if (r === 'parsed') counts.parsed++; else counts.errors++;
  }
  return counts;
}

/** How many fuzz cases a CI test runs: FUZZ_CASES overrides (scripts/fuzz.mjs sets it). */
export function fuzzCases(fallback) {
  const n = Number(process.env.FUZZ_CASES);
  return Number.isInteger(n) && n > 0 ? n : fallback;
}
