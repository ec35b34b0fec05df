// The grid as shade and render use it: uneven vertical levels resampled onto an even grid, and
// the voxel spacing in true proportions (the file's per-axis spacing), optionally with the
// vertical (z) axis exaggerated, or cubic voxels with --cubic (the layout before spacing).
import type { Spacing } from '../core/scene.js';
import { spacingIsValid } from '../core/voxel-size.js';
import type { Grid } from '../formats/grid.js';
import { resampleLevels } from '../formats/resample.js';
import { flagString, type ParsedArgs, UsageError } from './args.js';

export const SPACING_FLAGS = ['--vertical-exaggeration'] as const;
export const SPACING_BARE_FLAGS = ['--cubic'] as const;

export interface ShadingGrid {
  grid: Grid;
  /** What the core gets: undefined for cubic voxels. */
  spacing: Spacing | undefined;
  /** A note for the summary line when the file's spacing could not be used. */
  note: string | null;
}

export function shadingGrid(read: Grid, args: ParsedArgs): ShadingGrid {
  const text = flagString(args, '--vertical-exaggeration');
  const exaggeration = text === undefined ? 1 : Number(text);
  if (text !== undefined && !(text.trim() !== '' && Number.isFinite(exaggeration) && exaggeration > 0 && exaggeration <= 1e4)) {
    throw new UsageError(`--vertical-exaggeration must be a number in (0, 10000], found "${text}"`);
  }
  if (args.flags.has('--cubic') && text !== undefined) throw new UsageError('--cubic and --vertical-exaggeration exclude each other');
  const grid = resampleLevels(read);
  if (args.flags.has('--cubic')) return { grid, spacing: undefined, note: null };
  const wanted: Spacing = [grid.spacing[0], grid.spacing[1], grid.spacing[2] * exaggeration];
  if (!spacingIsValid(wanted)) {
    return { grid, spacing: undefined, note: `spacing ${wanted.join(', ')} is not usable (not finite and > 0, or axes over 1e6 apart): cubic voxels instead` };
  }
  const cubic = wanted[0] === wanted[1] && wanted[1] === wanted[2];
  return { grid, spacing: cubic ? undefined : wanted, note: null };
}
