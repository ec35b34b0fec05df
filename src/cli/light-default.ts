// The CLI's light when neither --light nor --sun X,Y,Z is given (or --sun auto): the sun at the
// file's place and the time of the --time step (src/sky/), converted to the world frame, else
// a sun 45 degrees high from the south-west. Used by shade and render.
import type { Light } from '../core/scene.js';
import { GridError, upAxisOf } from '../formats/grid.js';
import { fileTimePlace } from '../sky/file-time-place.js';
import { type SunChoice, defaultSun, describeSun, enuToWorld, sunForStep } from '../sky/sun-light.js';
import { flagString, parseVec3, UsageError, type ParsedArgs } from './args.js';
import type { Input } from './input.js';

/** `--sun auto`: the file's sun (the same as giving no light). */
export const SUN_AUTO = 'auto';

/** What --json reports as `sun` (null fields where unknown). */
export interface SunJson {
  source: 'file' | 'default';
  time: string | null;
  lat: number | null;
  lon: number | null;
  elevationDeg: number;
  azimuthDeg: number;
  belowHorizon: boolean;
  /** The world-frame up axis the direction was converted for. */
  up: 'y' | 'z';
  /** Why the default sun was used (null for the file's). */
  reason: string | null;
}

/** True when the light is to come from the file: no --light, and --sun absent or "auto". */
export function wantsFileSun(args: ParsedArgs): boolean {
  const sun = flagString(args, '--sun');
  return flagString(args, '--light') === undefined && (sun === undefined || sun.trim().toLowerCase() === SUN_AUTO);
}

/** A light from --light / --sun, or null for the file's sun (see wantsFileSun). Usage errors as before. */
export function explicitLight(args: ParsedArgs): Light | null {
  const point = flagString(args, '--light');
  const sun = flagString(args, '--sun');
  if (point !== undefined && sun !== undefined) {
    throw new UsageError('give at most one of --light X,Y,Z (point light) or --sun X,Y,Z|auto (direction toward the sun; none: the file\'s sun)');
  }
  if (wantsFileSun(args)) return null;
  if (point !== undefined) return { kind: 'point', xyz: parseVec3('--light', point) };
  const xyz = parseVec3('--sun', sun!);
  if (xyz.every((v) => v === 0)) throw new UsageError('--sun must not be the zero vector');
  return { kind: 'directional', xyz };
}

/** Stands in for the file's sun until the file is read (a directional light, so flag checks see a sun). */
export function provisionalSun(): Light {
  return { kind: 'directional', xyz: enuToWorld(defaultSun(null).enu, 'z') };
}

export interface FileSunLight {
  light: Light;
  sun: SunJson;
  /** The summary line ("sun: ..."). */
  line: string;
}

/** Rounds a direction for the summary line and --json (the shading takes it exactly). */
const round = (v: readonly number[]) => v.map((x) => Math.round(x * 1e6) / 1e6) as [number, number, number];

/**
 * The light for a command when the file's sun is wanted (null when --light or --sun X,Y,Z was
 * given): the sun at input.time over the file's place, else the default sun with the reason
 * (a file with no time or place, a malformed Times string: its GridError message).
 */
export async function fileSunLight(args: ParsedArgs, input: Input): Promise<FileSunLight | null> {
  if (!wantsFileSun(args)) return null;
  const { grid, dataset } = input;
  let choice: SunChoice;
  try {
    choice = sunForStep(await fileTimePlace(dataset, grid.name, grid.format), input.time);
  } catch (e) {
    if (!(e instanceof GridError)) throw e;
    choice = defaultSun(`${e.message}`);
  }
  const up = upAxisOf(grid.format, grid.meta);
  const xyz = enuToWorld(choice.enu, up);
  const light: Light = { kind: 'directional', xyz };
  const sun: SunJson = {
    source: choice.source, time: choice.time, lat: choice.lat, lon: choice.lon, elevationDeg: choice.elevationDeg,
    azimuthDeg: choice.azimuthDeg, belowHorizon: choice.belowHorizon, up, reason: choice.reason,
  };
  const line = `  sun: ${describeSun(choice)}; direction ${round(xyz).join(', ')} (${up === 'z' ? 'x east, y north, z up' : 'y up, x east, -z north'})`;
  return { light, sun, line };
}

export interface TimePlaceInfo {
  json: {
    /** The domain centre (per step too for a moving nest), or null. */
    place: { lat: number; lon: number; source: string; steps?: { lat: number; lon: number }[] } | null;
    /** ISO 8601 UTC of each time step (null where missing), or null. */
    time: (string | null)[] | null;
    timeSource: string | null;
    /** The sun at each step (when place and time are known). */
    sun: { time: string | null; lat: number | null; lon: number | null; elevationDeg: number; azimuthDeg: number }[] | null;
    /** Why place or time is unknown (or the message refusing a malformed field), else null. */
    timePlaceNote: string | null;
  };
  lines: string[];
}

/** `info`'s place, time and sun per step. */
export async function timePlaceInfo(input: Input): Promise<TimePlaceInfo> {
  let tp;
  try {
    tp = await fileTimePlace(input.dataset, input.grid.name, input.grid.format);
  } catch (e) {
    if (!(e instanceof GridError)) throw e;
    return { json: { place: null, time: null, timeSource: null, sun: null, timePlaceNote: e.message }, lines: [`  time/place: ${e.message}`] };
  }
  const lines: string[] = [];
  const steps = tp.times?.ms.length ?? 0;
  const sun = tp.place && tp.times ? Array.from({ length: steps }, (_, t) => {
    const s = sunForStep(tp, t);
    return { time: s.time, lat: s.lat, lon: s.lon, elevationDeg: s.elevationDeg, azimuthDeg: s.azimuthDeg, source: s.source };
  }) : null;
  if (tp.place) lines.push(`  place: ${tp.place.lat.toFixed(3)}, ${tp.place.lon.toFixed(3)} (${tp.place.source}${tp.place.steps ? ', moves with the time steps' : ''})`);
  if (tp.times) lines.push(`  time: ${tp.times.iso.map((x) => x ?? '?').join(', ')} (${tp.times.source})`);
  if (sun) {
    lines.push(`  sun: ${sun.map((s) => (s.source === 'file' ? `${s.time} elevation ${s.elevationDeg.toFixed(1)}, azimuth ${s.azimuthDeg.toFixed(1)}` : 'unknown')).join('; ')}`);
  }
  if (tp.reason) lines.push(`  time/place: ${tp.reason}`);
  return {
    json: {
      place: tp.place, time: tp.times?.iso ?? null, timeSource: tp.times?.source ?? null,
      sun: sun?.map(({ source: _s, ...rest }) => rest) ?? null, timePlaceNote: tp.reason,
    },
    lines,
  };
}
