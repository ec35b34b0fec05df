// Where the copies of the shown field sit in the scene, and how a link writes them.
// World units: the field's own frame (its longest side spans [-1, 1]).
import type { Light } from '../core/scene.js';

/** A copy of the field: turned by `turn` degrees about the up axis through its centre (counter-
 * clockwise seen from above), grown by `scale` about its centre, moved by `translate`. Scaling
 * keeps the copy's optical depth (its extinction per world unit is divided by the scale), so
 * under a sun the light shaded for the field holds for every unturned copy; a turned copy sees
 * the sun from another side, so each distinct turn is shaded once more (the sun turned back by
 * it) and its copies sample that shading. Only turns about the vertical: clouds hang level. */
export interface Placement {
  translate: [number, number, number];
  scale: number;
  /** Degrees about the up axis (0: as the field lies). */
  turn?: number;
}

/** Most copies a scene holds (the renderer's instance table has clouds x copies rows). */
export const MAX_PLACEMENTS = 128;
export const SCALE_MIN = 1e-3;
export const SCALE_MAX = 1e3;
/** A copy further than this from the origin (world units) is refused: it would be out of any view. */
export const TRANSLATE_MAX = 1e4;

/** Most distinct turns in a scene besides 0: each is one more shading of the field (its time,
 * and its texels in the worker and the atlas). */
export const MAX_TURNS = 8;
/** A turn further than this either way (degrees) is refused as a typo. */
export const TURN_MAX = 360;

export const IDENTITY: Placement = { translate: [0, 0, 0], scale: 1 };

/** A placement's turn, 0 when it has none. */
export const turnOf = (p: Placement): number => p.turn ?? 0;

/** `x_y_z[_s[_turn]]` per copy, joined by `+` (the link's `place=` value; `_` and `+` need no
 * escaping). */
export function formatPlacements(list: readonly Placement[]): string {
  const num = (v: number) => String(Number(v.toPrecision(6)));
  return list.map((p) => [...p.translate, ...(p.scale === 1 && !turnOf(p) ? [] : [p.scale]), ...(turnOf(p) ? [turnOf(p)] : [])]
    .map(num).join('_')).join('+');
}

/** The distinct non-zero turns of the copies, in order of first use (the extra shadings). */
export function distinctTurns(list: readonly Placement[]): number[] {
  const out: number[] = [];
  for (const p of list) if (turnOf(p) && !out.includes(turnOf(p))) out.push(turnOf(p));
  return out;
}

/** The rotation of a turn (row-major 3 x 3, world = R local): `deg` about the up axis, counter-
 * clockwise seen from above (z up: x toward y; y up: z toward x, as a right-handed turn about y). */
export function turnMatrix(deg: number, up: 'y' | 'z'): number[] {
  if (!deg) return [1, 0, 0, 0, 1, 0, 0, 0, 1];
  const r = (deg * Math.PI) / 180, c = Math.cos(r), s = Math.sin(r);
  return up === 'z' ? [c, -s, 0, s, c, 0, 0, 0, 1] : [c, 0, s, 0, 1, 0, -s, 0, c];
}

/** The light as a copy turned by `deg` sees it, in the field's frame (R^T applied): the light the
 * turn's extra shading uses. A point light turns about the field's centre (the origin): a copy
 * sees a point light where the field does relative to itself, as translated copies do. */
export function lightForTurn(light: Light, deg: number, up: 'y' | 'z'): Light {
  if (!deg) return light;
  const r = turnMatrix(deg, up), v = light.xyz;
  const xyz: [number, number, number] = [0, 1, 2].map((a) => r[a] * v[0] + r[3 + a] * v[1] + r[6 + a] * v[2]) as [number, number, number];
  return { ...light, xyz };
}

/** Parses `place=`; an error names the copy and the value at fault. */
export function parsePlacements(text: string): Placement[] {
  const parts = text.split(/[+ ]/).filter((s) => s.length);
  if (parts.length > MAX_PLACEMENTS) throw new Error(`place: ${parts.length} copies, at most ${MAX_PLACEMENTS}`);
  const list: Placement[] = parts.map((part, i) => {
    const fields = part.split('_');
    const v = fields.map(Number);
    if (v.length < 3 || v.length > 5 || fields.some((f) => f.trim() === '') || !v.every(Number.isFinite)) {
      throw new Error(`place: copy ${i + 1} "${part}" is not x_y_z, x_y_z_scale or x_y_z_scale_turn (numbers)`);
    }
    if (v.slice(0, 3).some((c) => Math.abs(c) > TRANSLATE_MAX)) throw new Error(`place: copy ${i + 1} is further than ${TRANSLATE_MAX} world units`);
    const scale = v[3] ?? 1;
    if (!(scale >= SCALE_MIN && scale <= SCALE_MAX)) throw new Error(`place: copy ${i + 1} has scale ${scale}, expected ${SCALE_MIN} to ${SCALE_MAX}`);
    const turn = v[4] ?? 0;
    if (Math.abs(turn) > TURN_MAX) throw new Error(`place: copy ${i + 1} has turn ${turn} degrees, expected -${TURN_MAX} to ${TURN_MAX}`);
    return { translate: [v[0], v[1], v[2]], scale, ...(turn ? { turn } : {}) };
  });
  const turns = distinctTurns(list);
  if (turns.length > MAX_TURNS) throw new Error(`place: ${turns.length} different turns, at most ${MAX_TURNS} (each is one more shading of the field)`);
  return list;
}

/** n copies on a square grid in the horizontal plane of `up`, `spacing` world units apart,
 * centred on the origin (the benchmark's and the demo's arrangement). */
export function gridPlacements(n: number, spacing: number, up: 'y' | 'z' = 'z'): Placement[] {
  const side = Math.ceil(Math.sqrt(n));
  return Array.from({ length: n }, (_, c) => {
    const a = ((c % side) - (side - 1) / 2) * spacing, b = (Math.floor(c / side) - (side - 1) / 2) * spacing;
    return { translate: up === 'z' ? [a, b, 0] : [a, 0, b], scale: 1 };
  });
}
