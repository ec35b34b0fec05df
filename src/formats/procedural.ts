// A seeded procedural cumulus: a cluster of ellipsoids (in the manner of Gardner's clouds)
// eroded by fractal value noise. Same seed and size, same values, everywhere (page, CLI,
// benchmark), so it serves as the bundled sample and the benchmark grid.
import type { Grid } from './grid.js';

/** mulberry32: a small, fast, seedable 32-bit PRNG. */
export function mulberry32(seed: number): () => number {
  let a = seed >>> 0;
  return () => {
    a = (a + 0x6d2b79f5) >>> 0;
    let t = a;
    t = Math.imul(t ^ (t >>> 15), t | 1);
    t ^= t + Math.imul(t ^ (t >>> 7), t | 61);
    return ((t ^ (t >>> 14)) >>> 0) / 4294967296;
  };
}

function hash3(x: number, y: number, z: number, seed: number): number {
  let h = Math.imul(x, 374761393) ^ Math.imul(y, 668265263) ^ Math.imul(z, 2147483647) ^ Math.imul(seed, 1274126177);
  h = Math.imul(h ^ (h >>> 13), 1274126177);
  return ((h ^ (h >>> 16)) >>> 0) / 4294967296;
}

const smooth = (t: number) => t * t * (3 - 2 * t);

/** Value noise in [0, 1) on the integer lattice, smoothly interpolated. */
function valueNoise(x: number, y: number, z: number, seed: number): number {
  const xi = Math.floor(x), yi = Math.floor(y), zi = Math.floor(z);
  const u = smooth(x - xi), v = smooth(y - yi), w = smooth(z - zi);
  const lerp = (a: number, b: number, t: number) => a + (b - a) * t;
  const c = (dx: number, dy: number, dz: number) => hash3(xi + dx, yi + dy, zi + dz, seed);
  return lerp(
    lerp(lerp(c(0, 0, 0), c(1, 0, 0), u), lerp(c(0, 1, 0), c(1, 1, 0), u), v),
    lerp(lerp(c(0, 0, 1), c(1, 0, 1), u), lerp(c(0, 1, 1), c(1, 1, 1), u), v),
    w);
}

function fbm(x: number, y: number, z: number, seed: number, octaves: number): number {
  let sum = 0, amp = 0.5, freq = 1, norm = 0;
  for (let o = 0; o < octaves; o++) {
    sum += amp * valueNoise(x * freq, y * freq, z * freq, seed + o);
    norm += amp;
    amp *= 0.5;
    freq *= 2.03;
  }
  return sum / norm;
}

interface Blob { cx: number; cy: number; cz: number; rx: number; ry: number; rz: number }

/** Densities in [0, 1] for an nx x ny x nz grid in the project's world frame (z up). */
export function proceduralCloud(nx: number, ny: number, nz: number, seed = 7): Float32Array {
  const rand = mulberry32(seed);
  const blobs: Blob[] = [];
  // A flat-bottomed cluster: a big central puff and smaller ones around and above it.
  blobs.push({ cx: 0, cy: 0, cz: -0.1, rx: 0.55, ry: 0.5, rz: 0.42 });
  for (let b = 0; b < 9; b++) {
    const a = rand() * Math.PI * 2, r = 0.25 + rand() * 0.35;
    const s = 0.22 + rand() * 0.22;
    blobs.push({ cx: Math.cos(a) * r, cy: Math.sin(a) * r * 0.8, cz: -0.15 + rand() * 0.45,
      rx: s * 1.2, ry: s, rz: s * 0.9 });
  }
  const h = 2 / Math.max(nx, ny, nz);
  const out = new Float32Array(nx * ny * nz);
  const noiseScale = 4.5;
  let idx = 0;
  for (let k = 0; k < nz; k++) {
    const z = (k + 0.5) * h - nz * h * 0.5;
    for (let j = 0; j < ny; j++) {
      const y = (j + 0.5) * h - ny * h * 0.5;
      for (let i = 0; i < nx; i++, idx++) {
        const x = (i + 0.5) * h - nx * h * 0.5;
        let shape = 0;
        for (const b of blobs) {
          const dx = (x - b.cx) / b.rx, dy = (y - b.cy) / b.ry, dz = (z - b.cz) / b.rz;
          const f = 1 - Math.sqrt(dx * dx + dy * dy + dz * dz);
          if (f > shape) shape = f;
        }
        if (shape <= -0.35) continue; // far outside every puff: empty, skip the noise
        const n = fbm((x + 1.7) * noiseScale, (y + 2.3) * noiseScale, (z + 3.1) * noiseScale, seed, 4);
        // Flat base: fade out below z = -0.45 as cumulus bases do.
        const base = Math.min(1, Math.max(0, (z + 0.55) / 0.15));
        const d = (shape + 0.35 * (n - 0.5) * 2 - 0.05) * 3 * base;
        out[idx] = d <= 0 ? 0 : d >= 1 ? 1 : d;
      }
    }
  }
  return out;
}

export function proceduralGrid(nx: number, ny: number, nz: number, seed = 7): Grid {
  return {
    dims: [nx, ny, nz], data: proceduralCloud(nx, ny, nz, seed), valueType: 'float32',
    spacing: [1, 1, 1], format: 'procedural', name: `procedural-${nx}x${ny}x${nz}-seed${seed}`,
    meta: { seed: String(seed) },
  };
}
