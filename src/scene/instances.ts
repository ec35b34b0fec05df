// The scene's instances: every cloud of the atlas in every copy (placement), with its world
// box, the clouds that can shadow it along the light (occluders), and the table the scene
// shader reads (one row of TABLE_TEXELS RGBA32F texels per instance).
import type { Light, Spacing } from '../core/scene.js';
import { boxHalf, voxelSizes, type Vec3 } from '../core/voxel-size.js';
import type { Atlas } from './atlas.js';
import { IDENTITY, turnMatrix, turnOf, type Placement } from './placement.js';

export interface Instance {
  /** Index into atlas.tiles. */
  tile: number;
  /** Index of its copy (placement): the clouds of one copy were shaded together, so they
   * already shadow each other; shadows between copies are the occluders'. */
  group: number;
  translate: Vec3;
  scale: number;
  /** The copy's turn as a rotation (row-major, world = translate + scale R local). */
  rotation: number[];
  /** The cloud's box as the renderer marches it (tight bounds grown by half a voxel), in the
   * field's frame (untransformed world units). */
  localMin: Vec3;
  localMax: Vec3;
  /** World box: that box placed (for a turned copy, the axis-aligned box around it). */
  min: Vec3;
  max: Vec3;
  centre: Vec3;
  /** Radius of the box's bounding sphere. */
  radius: number;
}

/** Most occluders one instance looks up along the light (per sample: a ray-box test and one
 * texture read each). */
export const MAX_OCCLUDERS = 4;
/** RGBA32F texels per instance row of the table. */
export const TABLE_TEXELS = 15;
/** Most instances the scene shader reads: their boxes fill a uniform block of 16 KiB, the
 * least WebGL2 guarantees (MAX_UNIFORM_BLOCK_SIZE). */
export const MAX_INSTANCES = 512;

/** The marching box of a tile in the field's frame (world units, before placing). */
function localBox(tile: Atlas['tiles'][number], dims: readonly [number, number, number], h: Vec3, half: Vec3): { lo: Vec3; hi: Vec3 } {
  const lo = [0, 0, 0] as Vec3, hi = [0, 0, 0] as Vec3;
  for (let a = 0; a < 3; a++) {
    lo[a] = Math.max(0, tile.bounds[a] - 0.5) * h[a] - half[a];
    hi[a] = Math.min(dims[a], tile.bounds[a + 3] + 1.5) * h[a] - half[a];
  }
  return { lo, hi };
}

/** A field-frame point placed: translate + scale R x. */
function place(p: Placement, r: readonly number[], x: Vec3): Vec3 {
  return [0, 1, 2].map((a) => p.translate[a] + p.scale * (r[3 * a] * x[0] + r[3 * a + 1] * x[1] + r[3 * a + 2] * x[2])) as Vec3;
}

/** Every cloud of the atlas in every copy. A turned copy's clouds are the tiles of the atlas's
 * variant shaded for its turn (Atlas.turns); a turn the atlas has no shading for (a re-shade
 * still on its way) uses the field's. up: the axis copies turn about. */
export function sceneInstances(atlas: Atlas, dims: readonly [number, number, number], spacing: Spacing | undefined,
  placements: readonly Placement[], up: 'y' | 'z' = 'z'): Instance[] {
  const h = voxelSizes(dims, spacing), half = boxHalf(dims, spacing);
  const copies = placements.length ? placements : [IDENTITY];
  const clouds = atlas.clouds ?? atlas.tiles.length, turns = atlas.turns ?? [0];
  if (copies.length * clouds > MAX_INSTANCES) {
    throw new Error(`scene: ${clouds} clouds x ${copies.length} copies = ${copies.length * clouds} instances, at most ${MAX_INSTANCES}`);
  }
  const out: Instance[] = [];
  copies.forEach((p, group) => {
    const rotation = turnMatrix(turnOf(p), up);
    const variant = Math.max(0, turns.indexOf(turnOf(p)));
    for (let c = 0; c < clouds; c++) {
      const t = variant * clouds + c;
      const { lo, hi } = localBox(atlas.tiles[t], dims, h, half);
      const min = [Infinity, Infinity, Infinity] as Vec3, max = [-Infinity, -Infinity, -Infinity] as Vec3;
      for (let k = 0; k < 8; k++) {
        const w = place(p, rotation, [k & 1 ? hi[0] : lo[0], k & 2 ? hi[1] : lo[1], k & 4 ? hi[2] : lo[2]]);
        for (let a = 0; a < 3; a++) { min[a] = Math.min(min[a], w[a]); max[a] = Math.max(max[a], w[a]); }
      }
      const centre = place(p, rotation, [(lo[0] + hi[0]) / 2, (lo[1] + hi[1]) / 2, (lo[2] + hi[2]) / 2]);
      const radius = (p.scale * Math.hypot(hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2])) / 2;
      out.push({ tile: t, group, translate: [...p.translate], scale: p.scale, rotation, localMin: lo, localMax: hi, min, max, centre, radius });
    }
  });
  return out;
}

/**
 * For each instance, the instances of other copies that can lie between it and the light (at
 * most MAX_OCCLUDERS, nearest first): their bounding spheres overlap along the light's rays.
 * A sun: the ray toward it from the instance's centre; a point light: the segment to it.
 */
export function findOccluders(instances: readonly Instance[], light: Light): number[][] {
  return instances.map((a) => {
    let u: Vec3, reach = Infinity;
    if (light.kind === 'directional') {
      const l = Math.hypot(...light.xyz) || 1;
      u = [light.xyz[0] / l, light.xyz[1] / l, light.xyz[2] / l];
    } else {
      const d: Vec3 = [light.xyz[0] - a.centre[0], light.xyz[1] - a.centre[1], light.xyz[2] - a.centre[2]];
      reach = Math.hypot(...d) || 1;
      u = [d[0] / reach, d[1] / reach, d[2] / reach];
    }
    const found: { i: number; along: number }[] = [];
    instances.forEach((b, i) => {
      if (b.group === a.group) return;
      const d = [b.centre[0] - a.centre[0], b.centre[1] - a.centre[1], b.centre[2] - a.centre[2]];
      const along = d[0] * u[0] + d[1] * u[1] + d[2] * u[2];
      const r = a.radius + b.radius;
      if (along < -r || along > reach + r) return;
      const across = Math.hypot(d[0] - along * u[0], d[1] - along * u[1], d[2] - along * u[2]);
      if (across < r) found.push({ i, along });
    });
    return found.sort((x, y) => x.along - y.along).slice(0, MAX_OCCLUDERS).map((f) => f.i);
  });
}

/** How an instance is drawn this frame: its step multiplier (level of detail, >= 1), and its
 * impostor (the image of it the renderer keeps) or none. */
export interface InstanceDraw {
  stepScale: number;
  /** The atlas's level to sample: 0 full resolution, 1 half (a voxel under half a pixel). */
  level?: 0 | 1;
  impostor: { layer: number; centre: Vec3; radius: number; normal: Vec3; right: Vec3; up: Vec3 } | null;
}

/**
 * The table the scene shader reads, one row per instance (TABLE_TEXELS RGBA32F texels):
 * 0 the world box (min | group), 1 (max | step multiplier), 2-4 the rows of the affine map from
 * world to atlas voxels (xyz | w), 5 the tile's clamp in atlas voxels (min | extinction
 * multiplier 1 / scale), 6 (max | impostor layer or -1), 7 four occluder indices (-1: none),
 * 8 the impostor's centre | radius, 9 its normal, 10 right, 11 up, 12 the half-resolution
 * level's clamp max (its min is texel 5's + 0.5) | the level to sample, 13-14 the marching box
 * in atlas voxels (min | 0, max | 0). The map is affine, so a ray keeps its parameter t through
 * it: the span of a ray in the atlas box is its span in the placed (turned) box, while the world
 * box (texels 0-1, the uniform block) only bounds it.
 */
export function instanceTable(instances: readonly Instance[], atlas: Atlas, dims: readonly [number, number, number],
  spacing: Spacing | undefined, occluders: readonly number[][], draws?: readonly InstanceDraw[]): Float32Array {
  const h = voxelSizes(dims, spacing), half = boxHalf(dims, spacing);
  const out = new Float32Array(Math.max(1, instances.length) * TABLE_TEXELS * 4);
  instances.forEach((inst, r) => {
    const tile = atlas.tiles[inst.tile];
    const row = out.subarray(r * TABLE_TEXELS * 4, (r + 1) * TABLE_TEXELS * 4);
    const d = draws?.[r];
    row.set([...inst.min, inst.group, ...inst.max, d?.stepScale ?? 1], 0);
    const rot = inst.rotation;
    for (let a = 0; a < 3; a++) {
      // atlas voxel = (R^T (x - t))_a / (s h_a) + half_a / h_a - start_a + offset_a; R^T's row a is R's column a.
      const k = 1 / (inst.scale * h[a]);
      let rt = 0;
      for (let b = 0; b < 3; b++) {
        row[8 + 4 * a + b] = rot[3 * b + a] * k;
        rt += rot[3 * b + a] * inst.translate[b];
      }
      const shift = half[a] / h[a] - tile.start[a] + tile.offset[a];
      row[8 + 4 * a + 3] = -rt * k + shift;
      row[20 + a] = tile.offset[a] + 0.5;
      row[24 + a] = tile.offset[a] + tile.size[a] - 0.5;
      row[52 + a] = inst.localMin[a] / h[a] + shift;
      row[56 + a] = inst.localMax[a] / h[a] + shift;
    }
    row[23] = 1 / inst.scale;
    // Level 1's texel centres in the slot (even offset and size): offset + 1 .. offset + slot - 1.
    for (let a = 0; a < 3; a++) row[48 + a] = tile.offset[a] + (tile.slot?.[a] ?? tile.size[a]) - 1;
    row[51] = d?.level ?? 0;
    row[27] = d?.impostor ? d.impostor.layer : -1;
    for (let o = 0; o < MAX_OCCLUDERS; o++) row[28 + o] = occluders[r]?.[o] ?? -1;
    if (d?.impostor) {
      const m = d.impostor;
      row.set([...m.centre, m.radius], 32);
      row.set([...m.normal, 0], 36);
      row.set([...m.right, 0], 40);
      row.set([...m.up, 0], 44);
    }
  });
  return out;
}

/** The instances' world boxes as the scene shader's uniform block Boxes reads them: MAX_INSTANCES
 * vec4 (min | group), then MAX_INSTANCES vec4 (max | step multiplier). */
export function boxBlock(instances: readonly Instance[], draws?: readonly InstanceDraw[]): Float32Array {
  const out = new Float32Array(8 * MAX_INSTANCES);
  instances.forEach((inst, r) => {
    out.set([...inst.min, inst.group], 4 * r);
    out.set([...inst.max, draws?.[r]?.stepScale ?? 1], 4 * (MAX_INSTANCES + r));
  });
  return out;
}
