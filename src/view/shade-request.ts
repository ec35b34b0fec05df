// What a shade depends on, and the request the worker gets for it: the view state's light,
// model, optics, transfer function, proportions and whether the clouds are labelled (everything
// else is applied when drawing).
import { FILE_SUN, type LoadedInfo } from './protocol.js';
import { formatTransfer } from './transfer.js';
import { opticsOptions, scattering, type ViewState } from './state.js';
import { distinctTurns } from '../scene/placement.js';

/** The turns the scene's copies need shaded besides the field's own (none for the thesis model,
 * which the scene does not draw). */
export function sceneTurns(s: ViewState): number[] {
  return s.model === 'thesis' ? [] : distinctTurns(s.place);
}

/** Equal for two states exactly when they shade the same (CloudView re-shades when it changes). */
export function shadeKey(s: ViewState, optics: LoadedInfo['optics'] | undefined): string {
  return JSON.stringify([s.lightAuto ? FILE_SUN : s.light, s.model, s.model === 'thesis' ? 0 : s.sigmaT, opticsOptions(s), s.extinction,
    s.model === 'thesis' || s.model === 'thesis-physical' ? s.order : '', formatTransfer(s.tf), s.up, s.zscale,
    s.ms === 'volume' && s.model !== 'thesis' ? scattering(s, optics) : null, s.clouds !== 'whole' && s.model !== 'thesis', s.model === 'thesis' ? [] : s.flashes, sceneTurns(s)]);
}

/** What a shade request (and the path tracer, which traces the same field) says about the field. */
export function shadeParams(st: ViewState, info: LoadedInfo, time: number, half: boolean, ahead: number) {
  return { tf: st.tf, light: st.lightAuto ? FILE_SUN : st.light, order: st.order,
    half, model: st.model, sigmaT: st.sigmaT, optics: opticsOptions(st), extinction: st.extinction,
    selection: info.selection, time, ahead, up: st.up, zscale: st.zscale } as const;
}
