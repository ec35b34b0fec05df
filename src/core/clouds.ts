// The separate clouds of a field (wasm/clouds.c, API in wasm/clouds.h): connected components
// of its non-empty voxels, each with its tight box, voxel count and mass.

/** The exports of cloudview.wasm this module uses. */
export interface CloudExports {
  memory: WebAssembly.Memory;
  cv_sbrk(delta: number): number;
  cv_label_clouds(density: number, nx: number, ny: number, nz: number, threshold: number, connectivity: number, labels: number): number;
  cv_cloud_boxes(labels: number, density: number, nx: number, ny: number, nz: number, count: number, box6: number, voxels: number, mass: number): number;
}

export interface Cloud {
  /** 1-based label in `labels`. */
  label: number;
  voxels: number;
  /** Inclusive voxel bounds i0, j0, k0, i1, j1, k1. */
  box: [number, number, number, number, number, number];
  /** Sum of clamp(value, 0, 1) over the cloud. */
  mass: number;
}

export interface CloudLabels { count: number; labels: Uint32Array; clouds: Cloud[] }

export const CLOUD_CONNECTIVITY = [6, 26] as const;

/** Labels the clouds of `data` (x fastest): values above `threshold` (after clamping to [0, 1]),
 * joined through faces (6) or faces, edges and corners (26, the default). */
export function labelClouds(x: CloudExports, data: Float32Array, dims: readonly [number, number, number],
  { threshold = 0, connectivity = 26 }: { threshold?: number; connectivity?: 6 | 26 } = {}): CloudLabels {
  const [nx, ny, nz] = dims, n = nx * ny * nz;
  if (data.length !== n) throw new Error(`labelClouds: ${data.length} values for ${nx}x${ny}x${nz}`);
  const base = x.cv_sbrk(0);
  const take = (bytes: number) => {
    const p = x.cv_sbrk((bytes + 7) & ~7);
    if (p === -1) { x.cv_sbrk(base - x.cv_sbrk(0)); throw new Error(`out of wasm memory labelling ${nx}x${ny}x${nz} (${(bytes / 2 ** 20).toFixed(0)} MiB more)`); }
    return p;
  };
  try {
    const pd = take(4 * n), pl = take(4 * n);
    new Float32Array(x.memory.buffer, pd, n).set(data);
    const count = x.cv_label_clouds(pd, nx, ny, nz, threshold, connectivity, pl);
    if (count < 0) throw new Error(`labelClouds: core error ${count} (threshold in [0, 1), connectivity 6 or 26)`);
    const pb = take(24 * Math.max(1, count)), pv = take(4 * Math.max(1, count)), pm = take(8 * Math.max(1, count));
    const rc = x.cv_cloud_boxes(pl, pd, nx, ny, nz, count, pb, pv, pm);
    if (rc !== 0) throw new Error(`cloudBoxes: core error ${rc}`);
    const box = new Int32Array(x.memory.buffer, pb, 6 * count), vox = new Uint32Array(x.memory.buffer, pv, count), mass = new Float64Array(x.memory.buffer, pm, count);
    const clouds: Cloud[] = Array.from({ length: count }, (_, c) => ({
      label: c + 1, voxels: vox[c], mass: mass[c], box: Array.from(box.subarray(6 * c, 6 * c + 6)) as Cloud['box'] }));
    return { count, labels: new Uint32Array(x.memory.buffer, pl, n).slice(), clouds };
  } finally {
    x.cv_sbrk(base - x.cv_sbrk(0));
  }
}
