// The whole view lives in the URL fragment as readable key=value pairs joined by '&', e.g.
// #src=samples/wdas_cloud.nrrd&light=40,30,10&camera=0,-4,2. Nothing read from a URL is
// trusted: every value is validated, and a bad one falls back to its default with a notice.
import { isSimSrc, parseSimSrc } from '../sim/sim-src.js';
import { MEDIUM_DEFAULTS, ORDERS, RENDER_DEFAULTS, type Light, type Order } from '../core/scene.js';
import { DEFAULT_TF, formatTransfer, parseTransfer, type TransferFunction } from './transfer.js';
import type { Vec3 } from '../render/camera.js';
import { formatPlacements, parsePlacements, type Placement } from '../scene/placement.js';
import { formatFlashes, parseFlashes, type Flash } from '../scene/flashes.js';

export type UpAxis = 'z' | 'y';
export type CloudsMode = 'auto' | 'whole' | 'split';
export const CLOUDS_MODES: readonly CloudsMode[] = ['auto', 'whole', 'split'];
export type Slices = 'thesis' | 'auto' | number;
import { MODELS, type Model } from '../core/models.js';
import { OPTICS_MODES, type OpticsMode, type OpticsOptions } from '../optics/optics.js';
import { DROPLET_PRESETS, PARTICLES, type DropletPreset } from '../optics/droplets.js';
import { defaultSun, enuToWorld } from '../sky/sun-light.js';
export { MODELS, type Model };

export interface ViewState {
  /** A URL (relative to the page, or http/https), or sample:ID; null for a dropped file. */
  src: string | null;
  /** The light: a point or a sun. While `lightAuto`, the sun of the file's place and time at the
   * step shown (else a sun 45 degrees high), and `light` is what was last shaded with. */
  light: Light;
  lightAuto: boolean;
  color: Vec3;
  intensity: number;
  camera: Vec3;
  target: Vec3;
  up: UpAxis;
  fov: number;
  model: Model;
  order: Order;
  slices: Slices;
  lod: boolean;
  /** Ray sample offset in [0, 1), or -1 for per-pixel jitter (the default). */
  jitter: number;
  /** Physical models on the density path: extinction per unit density per world unit. */
  sigmaT: number;
  /** How values become extinction (src/optics): auto (droplets when the variable is a known
   * cloud water amount with units), droplets (required), density (values are densities). */
  optics: OpticsMode;
  /** Physical optics: multiplier of the physical extinction (1 = physical). */
  extinction: number;
  /** Physical optics: a constant effective radius (micron), a droplet number (per cm^3 or a
   * preset), a constant air density (kg/m^3); null: from the file, else the defaults. */
  reff: number | null;
  droplets: number | DropletPreset | null;
  airDensity: number | null;
  /** Physical models, render-time only: albedo, Henyey-Greenstein g (null: the particles'
   * values, src/optics/droplets.ts), multiple scattering, sky radiance, tone-map exposure. */
  albedo: number | null;
  g: number | null;
  /** true: the octave sum; 'volume': the multiple-scattering volume (computed with the light). */
  ms: boolean | 'volume';
  ambient: number;
  exposure: number;
  /** Physical path: a horizon-to-zenith sky and a ground under the grid instead of a flat background. */
  sky: boolean;
  /** With the sky: a Lambertian ground at the bottom of the grid's box, lit by the light and the sky,
   * with the clouds' shadows. null (the default): on for cloud water or ice (a known quantity) in a z-up grid,
   * off for a density field (under the Disney cloud the box's bottom is the cloud's base, not
   * the ground; CloudView.groundShown). */
  ground: boolean | null;
  /** Physical models: draw the field as a scene of its separate clouds (src/scene: each cloud its
   * own box and atlas tile) — 'auto': when it has two or more; 'whole': one volume. */
  clouds: CloudsMode;
  /** Copies of the field in the scene (src/scene/placement.ts); empty: the field once, where it is. */
  place: Placement[];
  /** The scene: far clouds drawn from impostors (src/scene/lod.ts). */
  impostors: boolean;
  /** Physical models: point lights besides the main light, up to three (src/scene/flashes.ts). */
  flashes: Flash[];
  /** With the sky: light shafts, a haze from the ground to the clouds' base of this vertical
   * optical depth (0: none; src/render/shaders.ts HAZE_GLSL). */
  haze: number;
  /** Physical models: a progressive path-traced still (Core.renderPathtrace in the worker, at
   * half the canvas resolution) instead of the real-time image; restarts on any change. */
  pathtrace: boolean;
  tf: TransferFunction;
  /**
   * Multi-variable files: the variable shown, or several joined by "+" and summed
   * ("QCLOUD+QICE+QSNOW"); null for the file's default (QCLOUD, CLDFRA, ... or its only field).
   */
  variable: string | null;
  /** Time step (0-based) of a time series: a file's time axis, or files dropped together. */
  time: number;
  /**
   * Vertical exaggeration: the up axis's voxel spacing is multiplied by this (forecast domains
   * are far wider than tall). 1 = true proportions.
   */
  zscale: number;
}

// Where the page shows what the core draws by default, the value is the core's (src/core/scene.ts:
// MEDIUM_DEFAULTS, RENDER_DEFAULTS); the rest are the page's own choices.
export const DEFAULT_STATE: ViewState = {
  src: 'sample:procedural',
  // The default sun (src/sky/sun-light.ts), which the file's sun replaces when it knows one.
  light: { kind: 'directional', xyz: enuToWorld(defaultSun(null).enu, 'z') },
  lightAuto: true,
  color: [1, 0.97, 0.92],
  intensity: RENDER_DEFAULTS.lightIntensity,
  camera: [2.6, -3.2, 1.2],
  target: [0, 0, 0],
  up: 'z',
  fov: RENDER_DEFAULTS.fovDeg,
  model: 'physical',
  order: 'radix',
  slices: 'auto',
  lod: true,
  jitter: -1,
  sigmaT: MEDIUM_DEFAULTS.sigmaT,
  optics: 'auto',
  extinction: 1,
  reff: null,
  droplets: null,
  airDensity: null,
  albedo: null,
  g: null,
  ms: 'volume',
  ambient: MEDIUM_DEFAULTS.ambient,
  exposure: 2,
  sky: true,
  ground: null,
  clouds: 'auto',
  place: [],
  impostors: true,
  flashes: [],
  haze: 0,
  pathtrace: false,
  tf: DEFAULT_TF,
  variable: null,
  zscale: 1,
  time: 0,
};

const MAX_COORD = 1e9;
/** The src of a view showing a dropped local file: kept in links so that they can say so. */
export const DROPPED = 'dropped';
const MAX_SRC = 2048;
/** Longest `var` value, and most variables summed in one. */
export const MAX_VAR_LENGTH = 256;
export const MAX_VAR_TERMS = 16;
/** Largest time step a link may name. */
export const MAX_TIME = 1_000_000;
const VAR_NAME = /^[A-Za-z0-9_.-]+$/;

function vec3(s: string, limit: number, name: string): Vec3 {
  const parts = s.split(',');
  const v = parts.map(Number);
  if (parts.length !== 3 || parts.some((p) => p.trim() === '') || v.some((x) => !Number.isFinite(x) || Math.abs(x) > limit)) {
    throw new Error(`${name}: expected three numbers X,Y,Z within ±${limit}`);
  }
  return [v[0], v[1], v[2]];
}

function number(s: string, lo: number, hi: number, name: string): number {
  const v = Number(s);
  if (s.trim() === '' || !Number.isFinite(v) || v < lo || v > hi) throw new Error(`${name}: expected a number in [${lo}, ${hi}]`);
  return v;
}

/** Only relative paths, sample:ID, sim:CASE (src/sim/sim-src.ts) and http(s) URLs; never
 * javascript:, data:, blob: etc. */
export function validateSrc(s: string): string {
  if (s.length > MAX_SRC) throw new Error('src: too long');
  if (/^sample:[a-z0-9_-]{1,40}$/.test(s)) return s;
  if (isSimSrc(s)) { parseSimSrc(s); return s; }
  const scheme = /^([a-zA-Z][a-zA-Z0-9+.-]*):/.exec(s);
  if (scheme && !/^https?$/i.test(scheme[1])) throw new Error(`src: only http(s) URLs, relative paths or sample:ID, found "${scheme[1]}:"`);
  if (/[\u0000-\u001f]/.test(s)) throw new Error('src: control characters');
  return s;
}

/**
 * A variable selection from a link: names of [A-Za-z0-9_.-] joined by "+" (a space, which is
 * how a literal "+" in a URL fragment decodes, counts as "+"). Whether the names exist is only
 * known once the file is open; the view then falls back to the default with a notice.
 */
export function validateVariable(s: string): string {
  const v = s.trim().replace(/ +/g, '+');
  if (v.length === 0) throw new Error('var: empty');
  if (v.length > MAX_VAR_LENGTH) throw new Error(`var: longer than ${MAX_VAR_LENGTH} characters`);
  const terms = v.split('+');
  if (terms.length > MAX_VAR_TERMS) throw new Error(`var: at most ${MAX_VAR_TERMS} variables summed`);
  if (terms.some((t) => !VAR_NAME.test(t))) throw new Error('var: expected names of letters, digits, _ . - joined by +');
  return v;
}

/** A time step from a link: a non-negative integer, at most MAX_TIME. */
export function validateTime(s: string): number {
  if (!/^\d{1,7}$/.test(s.trim())) throw new Error('time: expected a step number 0, 1, 2, ...');
  const t = Number(s.trim());
  if (t > MAX_TIME) throw new Error(`time: at most ${MAX_TIME}`);
  return t;
}

export interface ParsedState { state: ViewState; notices: string[] }

/** Parses a fragment ("#a=b&c=d" or "a=b&c=d"); unknown keys and bad values become notices. */
export function parseFragment(fragment: string, defaults: ViewState = DEFAULT_STATE): ParsedState {
  const state: ViewState = structuredClone(defaults);
  const notices: string[] = [];
  const text = fragment.startsWith('#') ? fragment.slice(1) : fragment;
  if (text.length > 8192) return { state, notices: ['the link is too long; using the defaults'] };
  if (!text) return { state, notices };
  let haveLight = false;
  for (const pair of text.split('&')) {
    if (!pair) continue;
    const eq = pair.indexOf('=');
    let key: string, value: string;
    try {
      key = decodeURIComponent(eq < 0 ? pair : pair.slice(0, eq));
      value = eq < 0 ? '' : decodeURIComponent(pair.slice(eq + 1).replace(/\+/g, ' '));
    } catch {
      notices.push('a link parameter is not valid URL encoding; ignored');
      continue;
    }
    try {
      switch (key) {
        case 'src':
          if (value === DROPPED) {
            state.src = null;
            notices.push('this link was made from a file dropped into the page, which a link cannot reopen');
          } else state.src = validateSrc(value);
          break;
        case 'light':
        case 'sun': {
          if (haveLight) throw new Error('give either light or sun, not both');
          haveLight = true;
          const xyz = vec3(value, MAX_COORD, key);
          if (key === 'sun' && xyz.every((x) => x === 0)) throw new Error('sun: direction must not be zero');
          state.light = { kind: key === 'light' ? 'point' : 'directional', xyz };
          state.lightAuto = false;
          break;
        }
        case 'color': {
          const c = vec3(value, 1, 'color');
          if (c.some((x) => x < 0)) throw new Error('color: components in [0, 1]');
          state.color = c;
          break;
        }
        case 'intensity': state.intensity = number(value, 0, 100, 'intensity'); break;
        case 'camera': state.camera = vec3(value, 1e4, 'camera'); break;
        case 'target': state.target = vec3(value, 1e4, 'target'); break;
        case 'up':
          if (value !== 'z' && value !== 'y') throw new Error('up: expected z or y');
          state.up = value;
          break;
        case 'fov': state.fov = number(value, 5, 150, 'fov'); break;
        case 'model':
          if (!(MODELS as readonly string[]).includes(value)) throw new Error(`model: expected one of ${MODELS.join(', ')}`);
          state.model = value as Model;
          break;
        case 'order':
          if (!(ORDERS as readonly string[]).includes(value)) throw new Error(`order: expected one of ${ORDERS.join(', ')}`);
          state.order = value as Order;
          break;
        case 'slices':
          state.slices = value === 'thesis' || value === 'auto' ? value : Math.round(number(value, 1, 4000, 'slices'));
          break;
        case 'lod':
          if (value !== '0' && value !== '1') throw new Error('lod: expected 0 or 1');
          state.lod = value === '1';
          break;
        case 'jitter':
          state.jitter = value === '-1' ? -1 : number(value, 0, 0.999999, 'jitter');
          break;
        case 'sigma-t': state.sigmaT = number(value, 0, 1e4, 'sigma-t'); break;
        case 'albedo': state.albedo = number(value, 0, 1, 'albedo'); break;
        case 'optics':
          if (!(OPTICS_MODES as readonly string[]).includes(value)) throw new Error(`optics: expected one of ${OPTICS_MODES.join(', ')}`);
          state.optics = value as OpticsMode;
          break;
        case 'extinction': state.extinction = number(value, 0, 1e4, 'extinction'); break;
        case 'reff': state.reff = number(value, 0.1, 1e4, 'reff'); break;
        case 'droplets':
          state.droplets = value in DROPLET_PRESETS ? value as DropletPreset : number(value, 1e-3, 1e5, 'droplets');
          break;
        case 'air-density': state.airDensity = number(value, 1e-6, 10, 'air-density'); break;
        case 'g': state.g = number(value, -0.99, 0.99, 'g'); break;
        case 'ms':
          if (value !== '0' && value !== '1' && value !== 'volume') throw new Error('ms: expected 0, 1 or volume');
          state.ms = value === 'volume' ? 'volume' : value === '1';
          break;
        case 'ambient': state.ambient = number(value, 0, 100, 'ambient'); break;
        case 'sky':
          if (value !== '0' && value !== '1') throw new Error('sky: expected 0 or 1');
          state.sky = value === '1';
          break;
        case 'ground':
          if (value !== '0' && value !== '1') throw new Error('ground: expected 0 or 1');
          state.ground = value === '1';
          break;
        case 'clouds':
          if (!(CLOUDS_MODES as readonly string[]).includes(value)) throw new Error(`clouds: expected one of ${CLOUDS_MODES.join(', ')}`);
          state.clouds = value as CloudsMode;
          break;
        case 'place': state.place = parsePlacements(value); break;
        case 'impostors':
          if (value !== '0' && value !== '1') throw new Error('impostors: expected 0 or 1');
          state.impostors = value === '1';
          break;
        case 'flash': state.flashes = parseFlashes(value); break;
        case 'haze': state.haze = number(value, 0, 10, 'haze'); break;
        case 'pt':
          if (value !== '0' && value !== '1') throw new Error('pt: expected 0 or 1');
          state.pathtrace = value === '1';
          break;
        case 'exposure': state.exposure = number(value, 0.01, 100, 'exposure'); break;
        case 'tf': state.tf = parseTransfer(value); break;
        case 'var': state.variable = validateVariable(value); break;
        case 'time': state.time = validateTime(value); break;
        case 'zscale': state.zscale = number(value, 0.01, 1000, 'zscale'); break;
        default: throw new Error(`unknown parameter "${key.slice(0, 40)}"`);
      }
    } catch (e) {
      notices.push(`${(e as Error).message}; using the default`);
    }
  }
  if (state.camera.every((x, i) => x === state.target[i])) {
    notices.push('camera equals target; using the default camera');
    state.camera = [...defaults.camera];
    state.target = [...defaults.target];
  }
  return { state, notices };
}

const num = (x: number) => String(Number(x.toPrecision(6)));
const v3 = (v: readonly number[]) => v.map(num).join(',');

/** The fragment for a state (without '#'); keys in a fixed order, values readable. */
export function formatFragment(s: ViewState): string {
  const parts: [string, string][] = [];
  parts.push(['src', s.src ?? DROPPED]);
  // The file's sun is not written: the link then follows the file's time and place too.
  if (!s.lightAuto) parts.push([s.light.kind === 'point' ? 'light' : 'sun', v3(s.light.xyz)]);
  parts.push(['color', v3(s.color)], ['intensity', num(s.intensity)], ['camera', v3(s.camera)],
    ['target', v3(s.target)], ['up', s.up], ['fov', num(s.fov)], ['model', s.model], ['order', s.order],
    ['slices', String(s.slices)], ['lod', s.lod ? '1' : '0'], ['tf', formatTransfer(s.tf)]);
  // A selection a link cannot carry (a file's name outside [A-Za-z0-9_.-]) is left out.
  if (s.variable !== null && isLinkableVariable(s.variable)) parts.push(['var', s.variable]);
  parts.push(['time', String(s.time)]);
  if (s.zscale !== 1) parts.push(['zscale', num(s.zscale)]);
  if (s.jitter !== -1) parts.push(['jitter', num(s.jitter)]);
  parts.push(['sigma-t', num(s.sigmaT)]);
  if (s.optics !== 'auto') parts.push(['optics', s.optics]);
  if (s.extinction !== 1) parts.push(['extinction', num(s.extinction)]);
  if (s.reff !== null) parts.push(['reff', num(s.reff)]);
  if (s.droplets !== null) parts.push(['droplets', typeof s.droplets === 'string' ? s.droplets : num(s.droplets)]);
  if (s.airDensity !== null) parts.push(['air-density', num(s.airDensity)]);
  if (s.albedo !== null) parts.push(['albedo', num(s.albedo)]);
  if (s.g !== null) parts.push(['g', num(s.g)]);
  parts.push(['ms', s.ms === 'volume' ? 'volume' : s.ms ? '1' : '0'], ['ambient', num(s.ambient)], ['exposure', num(s.exposure)]);
  if (!s.sky) parts.push(['sky', '0']);
  if (s.ground !== null) parts.push(['ground', s.ground ? '1' : '0']);
  if (s.clouds !== 'auto') parts.push(['clouds', s.clouds]);
  if (s.place.length) parts.push(['place', formatPlacements(s.place)]);
  if (!s.impostors) parts.push(['impostors', '0']);
  if (s.flashes.length) parts.push(['flash', formatFlashes(s.flashes)]);
  if (s.haze !== 0) parts.push(['haze', num(s.haze)]);
  if (s.pathtrace) parts.push(['pt', '1']);
  // Keep ',', ';' and ':' readable: they are legal in a fragment.
  const enc = (x: string) => encodeURIComponent(x).replace(/%2C/g, ',').replace(/%3B/g, ';').replace(/%3A/g, ':').replace(/%2F/g, '/');
  // "+" joins summed variables and copies: kept literal (parseFragment reads it back as a space, then "+").
  return parts.map(([k, v]) => `${k}=${k === 'var' || k === 'place' || k === 'flash' ? enc(v).replace(/%2B/g, '+') : enc(v)}`).join('&');
}

/** True when a selection survives a link (validateVariable accepts it unchanged). */
export function isLinkableVariable(s: string): boolean {
  try {
    return validateVariable(s) === s;
  } catch {
    return false;
  }
}

/** The optics a view asks the worker for. */
export function opticsOptions(s: Pick<ViewState, 'optics' | 'reff' | 'droplets' | 'airDensity'>): OpticsOptions {
  return {
    mode: s.optics,
    ...(s.reff !== null ? { reffMicron: s.reff } : {}),
    ...(s.droplets !== null ? { droplets: s.droplets } : {}),
    ...(s.airDensity !== null ? { airDensity: s.airDensity } : {}),
  };
}

/** Albedo and g to draw with: the view's, else the field's particles (ice or liquid), else liquid droplets'. */
export function scattering(s: Pick<ViewState, 'albedo' | 'g'>, optics?: { albedo: number | null; g: number | null }): { albedo: number; g: number } {
  return {
    albedo: s.albedo ?? optics?.albedo ?? PARTICLES.liquid.albedo,
    g: s.g ?? optics?.g ?? PARTICLES.liquid.g,
  };
}
