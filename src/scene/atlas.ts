// The clouds of a shaded field packed into one 3D texture (an atlas): each cloud's tight box,
// grown by one voxel (as far as trilinear sampling reaches), copied out of the shaded texels
// with the other clouds' densities masked to zero, so that empty sky takes no texture memory
// and no march. The texels keep their layout (src/render/volume-texture.ts): RG16F (density, T)
// per voxel, optionally followed by the RGBA16F multiple-scattering volume (packRG16FWithVolume).
// Pure arrays, no GL: the worker, the renderer and the tests all use it.

export type Vec3i = [number, number, number];
/** Inclusive voxel bounds i0, j0, k0, i1, j1, k1. */
export type Bounds = readonly [number, number, number, number, number, number];

/** One cloud of the atlas. */
export interface Tile {
  /** The cloud's label in the field's labels (0: the whole field, nothing masked). */
  label: number;
  /** Its voxels' inclusive bounds in the field. */
  bounds: Bounds;
  /** The copied block: first voxel in the field and size (bounds grown by 1, clipped). */
  start: Vec3i;
  size: Vec3i;
  /** Where the block sits in the atlas (voxels), and its slot there: the size rounded up to
   * even, so that the half-resolution level's texels never straddle two clouds (the extra
   * voxels repeat the block's last layer). */
  offset: Vec3i;
  slot: Vec3i;
}

export interface Atlas {
  dims: Vec3i;
  /** Half-float bits in the field's layout: 2 per voxel, or 6 with the multiple-scattering volume. */
  texels: Uint16Array;
  /** The clouds' tiles, once per shading (variant): tiles[v * clouds + c] is cloud c as shading
   * v lit it. */
  tiles: Tile[];
  /** Tiles per variant (the clouds); absent: all the tiles (one variant). */
  clouds?: number;
  /** The turn (degrees, src/scene/placement.ts) each variant was shaded for: [0, ...]; absent: [0]. */
  turns?: number[];
  /** The flashes' T (src/scene/flashes.ts) in the atlas's layout, four half floats per voxel. */
  flashT?: Uint16Array;
}

/** Most voxels an atlas may hold (the field itself is below the renderer's limits already; this
 * bounds a packing that wastes space). */
export const ATLAS_MAX_VOXELS = 2 ** 28;

/** The copied block of a cloud: its bounds grown by one voxel, clipped to the field, its start
 * moved down to an even voxel (so that the block's half-resolution texels are the field's). */
export function tileBlock(bounds: Bounds, dims: readonly [number, number, number]): { start: Vec3i; size: Vec3i } {
  const start: Vec3i = [0, 0, 0], size: Vec3i = [0, 0, 0];
  for (let a = 0; a < 3; a++) {
    start[a] = Math.max(0, bounds[a] - 1) & ~1;
    size[a] = Math.min(dims[a] - 1, bounds[a + 3] + 1) - start[a] + 1;
  }
  return { start, size };
}

/**
 * Shelf packing of boxes into a 3D texture no side of which exceeds maxSide: boxes sorted by
 * depth (z) then height (y), laid in rows along x, rows stacked along y into layers, layers
 * along z. Several row widths are tried (from the square root of the boxes' footprint up to
 * maxSide) and the smallest atlas that fits is kept; when none fits, first fit over corners (below).
 * Returns each box's offset (in the input's order) and the atlas's size.
 */
export function packBoxes(sizes: readonly Vec3i[], maxSide: number): { dims: Vec3i; offsets: Vec3i[] } {
  if (!sizes.length) return { dims: [1, 1, 1], offsets: [] };
  for (const s of sizes) {
    if (s.some((v) => !(v >= 1) || v > maxSide)) throw new Error(`atlas: a cloud of ${s.join('x')} voxels exceeds the 3D texture limit ${maxSide}`);
  }
  const order = sizes.map((_, i) => i).sort((a, b) => sizes[b][2] - sizes[a][2] || sizes[b][1] - sizes[a][1] || sizes[b][0] - sizes[a][0]);
  const footprint = sizes.reduce((s, v) => s + v[0] * v[1], 0);
  const widest = Math.max(...sizes.map((s) => s[0]));
  let best: { dims: Vec3i; offsets: Vec3i[] } | null = null, smallest: Vec3i | null = null;
  for (let width = Math.max(widest, Math.ceil(Math.sqrt(footprint))); ; width = Math.min(maxSide, Math.ceil(width * 1.25))) {
    for (const height of [maxSide, Math.max(...sizes.map((s) => s[1]), Math.ceil(footprint / width))]) {
      const p = shelves(sizes, order, Math.min(width, maxSide), Math.min(height, maxSide));
      const volume = (d: Vec3i) => d[0] * d[1] * d[2];
      if (p.dims[2] <= maxSide && (!best || volume(p.dims) < volume(best.dims))) best = p;
      if (!smallest || p.dims[2] < smallest[2]) smallest = p.dims;
    }
    if (width >= maxSide) break;
  }
  if (!best && sizes.length <= CORNER_PACK_MAX_BOXES) best = cornerPack(sizes, order, maxSide);
  if (!best) throw new Error(`atlas: the clouds need ${smallest!.join('x')} voxels, over the 3D texture limit ${maxSide}`);
  return best;
}

/** Most boxes the fallback packer takes: its candidate corners are every combination of the
 * placed boxes' far faces, tested against every box placed (about n^5 / 5 steps). */
const CORNER_PACK_MAX_BOXES = 48;

/**
 * The fallback when no shelf packing fits (boxes as long as the limit fill a shelf's row or
 * layer for one thin box): first fit over corners. The candidate corners of a box are all
 * (x, y, z) with each coordinate 0 or a placed box's far face on that axis; the box, in the
 * shelves' order, goes to the first, lowest z, then y, then x, where it fits inside maxSide^3
 * and overlaps no box placed. A box pushed toward the origin as far as it goes sits on such a
 * corner, so the search loses nothing by trying only these; it finds room that shelves cannot,
 * though not every packing that exists (first fit, one order). Null when some box finds none.
 */
function cornerPack(sizes: readonly Vec3i[], order: readonly number[], maxSide: number): { dims: Vec3i; offsets: Vec3i[] } | null {
  const offsets: Vec3i[] = new Array(sizes.length);
  const placed: number[] = [];
  const overlaps = (p: readonly number[], s: Vec3i) =>
    placed.some((j) => [0, 1, 2].every((a) => p[a] < offsets[j][a] + sizes[j][a] && offsets[j][a] < p[a] + s[a]));
  for (const i of order) {
    const s = sizes[i];
    const faces = [0, 1, 2].map((a) => [...new Set([0, ...placed.map((j) => offsets[j][a] + sizes[j][a])])]
      .filter((v) => v + s[a] <= maxSide).sort((u, v) => u - v));
    let at: Vec3i | null = null;
    search: for (const z of faces[2]) for (const y of faces[1]) for (const x of faces[0]) {
      if (!overlaps([x, y, z], s)) { at = [x, y, z]; break search; }
    }
    if (!at) return null;
    offsets[i] = at;
    placed.push(i);
  }
  const dims = [0, 1, 2].map((a) => Math.max(...placed.map((j) => offsets[j][a] + sizes[j][a]))) as Vec3i;
  return { dims, offsets };
}

/** One shelf packing with rows at most `width` long and layers at most `height` high. */
function shelves(sizes: readonly Vec3i[], order: readonly number[], width: number, height: number): { dims: Vec3i; offsets: Vec3i[] } {
  const offsets: Vec3i[] = new Array(sizes.length);
  let x = 0, y = 0, z = 0, rowH = 0, layerD = 0, usedX = 0, usedY = 0;
  for (const i of order) {
    const [sx, sy, sz] = sizes[i];
    if (x + sx > width) { x = 0; y += rowH; rowH = 0; }
    if (y + sy > height) { x = 0; y = 0; rowH = 0; z += layerD; layerD = 0; }
    layerD = Math.max(layerD, sz);
    offsets[i] = [x, y, z];
    x += sx;
    rowH = Math.max(rowH, sy);
    usedX = Math.max(usedX, x);
    usedY = Math.max(usedY, y + sy);
  }
  return { dims: [usedX, usedY, z + layerD], offsets };
}

/** More shadings of the same field for turned copies: texels in the field's layout, shaded
 * with the light as each turn sees it (placement.ts lightForTurn). */
export interface TurnedShadings {
  turns: number[];
  texels: Uint16Array[];
}

/**
 * Copies the clouds out of a field's shaded texels into an atlas. clouds: each cloud's label
 * and bounds; labels: the field's labels (one per voxel, x fastest), or null when the one cloud
 * is the whole field (label 0, nothing masked). A voxel of the block that belongs to another
 * cloud gets density 0; its T (and multiple-scattering values) are kept, as trilinear sampling
 * at the cloud's edge reads them. turned: the same clouds again from each turn's shading.
 */
export function buildAtlas(texels: Uint16Array, dims: readonly [number, number, number],
  clouds: readonly { label: number; bounds: Bounds }[], labels: Uint32Array | null, maxSide: number, flashT?: Uint16Array,
  turned?: TurnedShadings): Atlas {
  const [nx, ny, nz] = dims, n = nx * ny * nz;
  const channels = texels.length === 6 * n ? 6 : texels.length === 2 * n ? 2 : 0;
  if (!channels) throw new Error(`atlas: ${texels.length} texel values for ${nx}x${ny}x${nz} voxels (2 or 6 per voxel expected)`);
  if (labels && labels.length !== n) throw new Error(`atlas: ${labels.length} labels for ${n} voxels`);
  if (flashT && flashT.length !== 4 * n) throw new Error(`atlas: ${flashT.length} flash values for ${n} voxels (4 per voxel)`);
  const sources = [texels, ...(turned?.texels ?? [])];
  if (turned && turned.turns.length !== turned.texels.length) throw new Error(`atlas: ${turned.turns.length} turns for ${turned.texels.length} shadings`);
  sources.forEach((src, v) => {
    if (src.length !== texels.length) throw new Error(`atlas: turn ${turned!.turns[v - 1]}'s shading has ${src.length} texel values, the field's ${texels.length}`);
  });
  const blocks = clouds.map((c) => tileBlock(c.bounds, dims));
  const slots = blocks.map((b) => b.size.map((v) => v + (v & 1)) as Vec3i);
  const { dims: ad, offsets } = packBoxes(sources.flatMap(() => slots), maxSide);
  const an = ad[0] * ad[1] * ad[2];
  if (an > ATLAS_MAX_VOXELS) throw new Error(`atlas: ${ad.join('x')} voxels exceed ${ATLAS_MAX_VOXELS}`);
  const out = new Uint16Array(channels * an);
  const flashOut = flashT ? new Uint16Array(4 * an) : undefined;
  const tiles: Tile[] = sources.flatMap((_, v) => clouds.map((c, t) => ({ label: c.label, bounds: c.bounds, start: blocks[t].start,
    size: blocks[t].size, offset: offsets[v * clouds.length + t], slot: slots[t] })));
  tiles.forEach((tile, ti) => {
    // The shading this tile copies from: the field's, or a turn's.
    const shading = sources[Math.floor(ti / Math.max(1, clouds.length))];
    const [sx, sy, sz] = tile.size, [ox, oy, oz] = tile.offset, [x0, y0, z0] = tile.start;
    for (let k = 0; k < tile.slot[2]; k++) {
      for (let j = 0; j < tile.slot[1]; j++) {
        const row = x0 + nx * (y0 + Math.min(j, sy - 1) + ny * (z0 + Math.min(k, sz - 1)));
        let dst = ox + ad[0] * (oy + j + ad[1] * (oz + k));
        for (let i = 0; i < tile.slot[0]; i++, dst++) {
          const src = row + Math.min(i, sx - 1);
          const own = !labels || labels[src] === tile.label;
          out[2 * dst] = own ? shading[2 * src] : 0;
          out[2 * dst + 1] = shading[2 * src + 1];
          if (channels === 6) for (let c = 0; c < 4; c++) out[2 * an + 4 * dst + c] = shading[2 * n + 4 * src + c];
          if (flashOut) for (let c = 0; c < 4; c++) flashOut[4 * dst + c] = flashT![4 * src + c];
        }
      }
    }
  });
  return { dims: ad, texels: out, tiles, ...(flashOut ? { flashT: flashOut } : {}),
    ...(turned?.turns.length ? { clouds: clouds.length, turns: [0, ...turned.turns] } : {}) };
}
