// What the view's light means for drawing: the irradiance it brings to the grid's centre, the
// exposure that follows it (so moving a point light closer does not blow the image out), and
// the page's sky and ground radiances scaled with it. Pure functions of the view state.
import { MEDIUM_DEFAULTS, MEDIUM_MIN_R2 } from '../core/scene.js';
import { SKY_COLOURS, skyRadiances } from '../sky/sky-colours.js';
import { exposureFollowingLight } from '../render/tonemap.js';
import type { SkyParams } from '../render/renderer.js';
import { DEFAULT_STATE, type ViewState } from './state.js';

/** The irradiance the light brings to the grid's centre, times its intensity and colour. */
export function irradianceAtCentre(st: ViewState): number {
  const d = MEDIUM_DEFAULTS;
  const r2 = st.light.xyz[0] ** 2 + st.light.xyz[1] ** 2 + st.light.xyz[2] ** 2;
  const e = st.light.kind === 'point' ? d.intensity / Math.max(r2, MEDIUM_MIN_R2) : d.irradiance;
  return e * st.intensity * Math.max(...st.color);
}

/** The physical path's exposure, following the light's irradiance at the grid's centre. */
export function followingExposure(st: ViewState): number {
  return exposureFollowingLight(st.exposure, irradianceAtCentre(st), MEDIUM_DEFAULTS.irradiance);
}

/** The page's sky and ground: radiances that show as SKY_COLOURS at the default exposure and
 * scale with the light (so the following exposure keeps them steady). */
export function skyFor(st: ViewState): SkyParams {
  const scale = irradianceAtCentre(st) / MEDIUM_DEFAULTS.irradiance;
  return { up: st.up === 'y' ? [0, 1, 0] : [0, 0, 1], ...skyRadiances(DEFAULT_STATE.exposure, scale), groundAlbedo: st.ground ? SKY_COLOURS.groundAlbedo : null };
}
