// Where a person would first look at a field: the camera framing its non-empty box at true
// proportions (src/render/framing.ts does the geometry).
import { frameBox } from '../render/framing.js';
import type { Vec3 } from '../render/camera.js';
import { displaySpacing, worldBox } from '../core/voxel-size.js';
import type { LoadedInfo } from './protocol.js';
import type { ViewState } from './state.js';

/** Eye and target for `info` seen with the state's up axis, exaggeration and fov; aspect: height / width. */
export function firstCamera(info: LoadedInfo, st: ViewState, aspect: number): { eye: Vec3; target: Vec3 } {
  const spacing = displaySpacing(info.spacing, st.up, st.zscale);
  const b = info.box ?? [0, 0, 0, info.dims[0] - 1, info.dims[1] - 1, info.dims[2] - 1];
  const { min: lo, max: hi } = worldBox(b, info.dims, spacing);
  const f = frameBox(lo, hi, st.up, st.fov, aspect || 0.75);
  return { eye: f.eye, target: f.target };
}
