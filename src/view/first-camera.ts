// Where a person would first look at a field: the camera framing its non-empty box at true
// proportions (src/render/framing.ts does the geometry).
import { frameBox } from '../render/framing.js';
import type { Vec3 } from '../render/camera.js';
import { displaySpacing, voxelSizes } from '../core/voxel-size.js';
import type { LoadedInfo } from './protocol.js';
import type { ViewState } from './state.js';

/** Eye and target for `info` seen with the state's up axis, exaggeration and fov; aspect: height / width. */
export function firstCamera(info: LoadedInfo, st: ViewState, aspect: number): { eye: Vec3; target: Vec3 } {
  const spacing = displaySpacing(info.spacing, st.up, st.zscale);
  const h = voxelSizes(info.dims, spacing);
  const b = info.box ?? [0, 0, 0, info.dims[0] - 1, info.dims[1] - 1, info.dims[2] - 1];
  const lo: Vec3 = [0, 1, 2].map((a) => b[a] * h[a] - (info.dims[a] * h[a]) / 2) as Vec3;
  const hi: Vec3 = [0, 1, 2].map((a) => (b[a + 3] + 1) * h[a] - (info.dims[a] * h[a]) / 2) as Vec3;
  const f = frameBox(lo, hi, st.up, st.fov, aspect || 0.75);
  return { eye: f.eye, target: f.target };
}
