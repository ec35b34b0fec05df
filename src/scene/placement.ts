// Where the copies of the shown field sit in the scene, and how a link writes them.
// World units: the field's own frame (its longest side spans [-1, 1]).

/** A copy of the field: moved by `translate`, grown by `scale` about its centre. Scaling keeps
 * the copy's optical depth (its extinction per world unit is divided by the scale), so the
 * light shaded for the field stays valid for every copy under a sun. */
export interface Placement {
  translate: [number, number, number];
  scale: number;
}

/** Most copies a scene holds (the renderer's instance table has clouds x copies rows). */
export const MAX_PLACEMENTS = 128;
export const SCALE_MIN = 1e-3;
export const SCALE_MAX = 1e3;
/** A copy further than this from the origin (world units) is refused: it would be out of any view. */
export const TRANSLATE_MAX = 1e4;

export const IDENTITY: Placement = { translate: [0, 0, 0], scale: 1 };

/** `x_y_z[_s]` per copy, joined by `+` (the link's `place=` value; `_` and `+` need no escaping). */
export function formatPlacements(list: readonly Placement[]): string {
  const num = (v: number) => String(Number(v.toPrecision(6)));
  return list.map((p) => [...p.translate, ...(p.scale === 1 ? [] : [p.scale])].map(num).join('_')).join('+');
}

/** Parses `place=`; an error names the copy and the value at fault. */
export function parsePlacements(text: string): Placement[] {
  const parts = text.split(/[+ ]/).filter((s) => s.length);
  if (parts.length > MAX_PLACEMENTS) throw new Error(`place: ${parts.length} copies, at most ${MAX_PLACEMENTS}`);
  return parts.map((part, i) => {
    const fields = part.split('_');
    const v = fields.map(Number);
    if ((v.length !== 3 && v.length !== 4) || fields.some((f) => f.trim() === '') || !v.every(Number.isFinite)) {
      throw new Error(`place: copy ${i + 1} "${part}" is not x_y_z or x_y_z_scale (numbers)`);
    }
    if (v.slice(0, 3).some((c) => Math.abs(c) > TRANSLATE_MAX)) throw new Error(`place: copy ${i + 1} is further than ${TRANSLATE_MAX} world units`);
    const scale = v[3] ?? 1;
    if (!(scale >= SCALE_MIN && scale <= SCALE_MAX)) throw new Error(`place: copy ${i + 1} has scale ${scale}, expected ${SCALE_MIN} to ${SCALE_MAX}`);
    return { translate: [v[0], v[1], v[2]], scale };
  });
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
