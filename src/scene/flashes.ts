// Point lights besides the main light (lightning flashes inside a cloud, lamps): up to
// MAX_FLASHES, each shaded into its own transmittance channel by the physical point-light sweep
// and added to the main light's scattering with the same phase function; the sun or point light
// of the view stays the main light (the only one with the multiple-scattering volume, the sky's
// exposure, shadows between copies and on the ground).
// World units: the field's frame (its longest side spans [-1, 1]).

export interface Flash {
  xyz: [number, number, number];
  /** Radiant intensity I (irradiance I / r^2), in the main light's units. */
  intensity: number;
}

/** Four lights in all: the main light and three flashes (one RGBA16F texel holds their T). */
export const MAX_FLASHES = 3;
export const FLASH_MAX_COORD = 1e4;
export const FLASH_MAX_INTENSITY = 1e9;
/** The page's new flash: 30 (irradiance units, as the sun's 3) at a tenth of a world unit, ten
 * times the sun's there, falling off as 1 / r^2. */
export const FLASH_DEFAULT_INTENSITY = 0.3;

/** `x_y_z_I` per flash, joined by `+` (the link's `flash=` value). */
export function formatFlashes(list: readonly Flash[]): string {
  const num = (v: number) => String(Number(v.toPrecision(6)));
  return list.map((f) => [...f.xyz, f.intensity].map(num).join('_')).join('+');
}

/** Parses `flash=`; an error names the flash and the value at fault. */
export function parseFlashes(text: string): Flash[] {
  const parts = text.split(/[+ ]/).filter((s) => s.length);
  if (parts.length > MAX_FLASHES) throw new Error(`flash: ${parts.length} flashes, at most ${MAX_FLASHES} (four lights with the main one)`);
  return parts.map((part, i) => {
    const fields = part.split('_');
    const v = fields.map(Number);
    if (v.length !== 4 || fields.some((f) => f.trim() === '') || !v.every(Number.isFinite)) {
      throw new Error(`flash: flash ${i + 1} "${part}" is not x_y_z_intensity (four numbers)`);
    }
    if (v.slice(0, 3).some((c) => Math.abs(c) > FLASH_MAX_COORD)) throw new Error(`flash: flash ${i + 1} is further than ${FLASH_MAX_COORD} world units`);
    if (!(v[3] >= 0 && v[3] <= FLASH_MAX_INTENSITY)) throw new Error(`flash: flash ${i + 1} has intensity ${v[3]}, expected 0 to ${FLASH_MAX_INTENSITY}`);
    return { xyz: [v[0], v[1], v[2]], intensity: v[3] };
  });
}
