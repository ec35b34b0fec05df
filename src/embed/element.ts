// <cloud-view src="..." light="x,y,z" sun="x,y,z" camera="x,y,z" target="x,y,z" var="QCLOUD" time="2" controls="none|minimal|full"
//   worker-url="...">:
// one tag for a dashboard. Attributes are live (changing light relights); the element fires
// the view's events (load, shade, frame, error, ready) and frees GPU and worker when removed.
import { CloudView, type Controls } from '../view/cloud-view.js';
import { parseFragment, DEFAULT_STATE, type ViewState } from '../view/state.js';
import { autoTransfer } from '../view/auto-transfer.js';

export { CloudView };

const ATTRS = ['src', 'light', 'sun', 'camera', 'target', 'color', 'intensity', 'up', 'fov', 'model', 'order', 'slices', 'tf',
  'controls', 'jitter', 'sigma-t', 'albedo', 'g', 'ms', 'ambient', 'exposure', 'var', 'time', 'zscale',
  'optics', 'extinction', 'reff', 'droplets', 'air-density', 'sky', 'ground', 'pathtrace', 'clouds', 'place', 'impostors', 'flash', 'haze'] as const;

/** Reads the element's attributes through the same validation as a URL fragment. */
function stateFromAttributes(el: HTMLElement): { state: ViewState; notices: string[] } {
  const pairs: string[] = [];
  for (const a of ATTRS) {
    if (a === 'controls') continue;
    const v = el.getAttribute(a);
    // pathtrace: the link's pt key; a bare attribute (pathtrace="") is on.
    if (v !== null && a === 'pathtrace') pairs.push(`pt=${v === '' ? '1' : encodeURIComponent(v)}`);
    else if (v !== null) pairs.push(`${a}=${encodeURIComponent(v)}`);
  }
  return parseFragment(pairs.join('&'), DEFAULT_STATE);
}

// HTMLElement is not there under Node (a server rendering the host page imports this module too):
// a stand-in base there, so the import does nothing instead of throwing.
const ElementBase: typeof HTMLElement = typeof HTMLElement === 'undefined'
  ? (class {} as unknown as typeof HTMLElement) : HTMLElement;

export class CloudViewElement extends ElementBase {
  static observedAttributes = [...ATTRS];
  /**
   * Where the elements find worker.js (cloudview.wasm beside it) when they have no worker-url
   * attribute; undefined: next to this module (new URL('./worker.js', import.meta.url)). Set it
   * before the first element connects.
   */
  static workerUrl: string | URL | undefined = undefined;
  private canvas: HTMLCanvasElement | null = null;
  private view: CloudView | null = null;

  get cloudView(): CloudView | null {
    return this.view;
  }

  connectedCallback(): void {
    if (this.view) return;
    const root = this.shadowRoot ?? this.attachShadow({ mode: 'open' });
    const style = document.createElement('style');
    style.textContent = ':host{display:block;position:relative;min-height:120px}canvas{width:100%;height:100%;display:block;outline:none}';
    this.canvas = document.createElement('canvas');
    root.replaceChildren(style, this.canvas);
    const { state, notices } = stateFromAttributes(this);
    for (const n of notices) console.warn(`<cloud-view>: ${n}`);
    const controls = (['none', 'minimal', 'full'].includes(this.getAttribute('controls') ?? '') ? this.getAttribute('controls') : 'minimal') as Controls;
    const workerUrl = this.getAttribute('worker-url') ?? CloudViewElement.workerUrl;
    try {
      this.view = new CloudView(this.canvas, {
        state, controls, autoTransfer,
        workerUrl: workerUrl === undefined ? undefined : new URL(workerUrl, document.baseURI),
      });
    } catch (e) {
      this.dispatchEvent(new CustomEvent('error', { detail: { message: (e as Error).message } }));
      return;
    }
    this.view.addEventListener('notice', (e) => console.warn(`<cloud-view>: ${(e as CustomEvent<{ message: string }>).detail.message}`));
    for (const type of ['load', 'shade', 'step', 'frame', 'error', 'notice', 'ready', 'busy', 'statechange', 'playstate']) {
      this.view.addEventListener(type, (e) => {
        this.toggleAttribute('ready', this.view?.ready ?? false);
        this.dispatchEvent(new CustomEvent(type, { detail: (e as CustomEvent).detail }));
      });
    }
    this.loadSrc(state);
  }

  /** Loads the src; a sample's own up axis gives way to an up attribute, as tf to a tf attribute. */
  private loadSrc(state: ViewState): void {
    const view = this.view;
    view?.load(state.src ?? 'sample:procedural', undefined, this.hasAttribute('tf'), { variable: state.variable, time: state.time,
      keep: { camera: this.hasAttribute('camera'), up: this.hasAttribute('up'), zscale: this.hasAttribute('zscale'),
        light: this.hasAttribute('light') || this.hasAttribute('sun') } })
      .catch(() => undefined);
  }

  disconnectedCallback(): void {
    this.view?.dispose();
    this.view = null;
    this.removeAttribute('ready');
  }

  attributeChangedCallback(name: string, old: string | null, value: string | null): void {
    if (!this.view || old === value || name === 'controls') return;
    const { state } = stateFromAttributes(this);
    if (name === 'src') {
      this.loadSrc(state);
      return;
    }
    const patch: Partial<ViewState> = {};
    if (name === 'light' || name === 'sun') Object.assign(patch, { light: state.light, lightAuto: state.lightAuto });
    else if (name === 'camera') patch.camera = state.camera;
    else if (name === 'target') patch.target = state.target;
    else if (name === 'color') patch.color = state.color;
    else if (name === 'intensity') patch.intensity = state.intensity;
    else if (name === 'up') patch.up = state.up;
    else if (name === 'fov') patch.fov = state.fov;
    else if (name === 'order') patch.order = state.order;
    else if (name === 'slices') patch.slices = state.slices;
    else if (name === 'tf') patch.tf = state.tf;
    else if (name === 'jitter') patch.jitter = state.jitter;
    else if (name === 'model') patch.model = state.model;
    else if (name === 'sigma-t') patch.sigmaT = state.sigmaT;
    else if (name === 'albedo') patch.albedo = state.albedo;
    else if (name === 'g') patch.g = state.g;
    else if (name === 'ms') patch.ms = state.ms;
    else if (name === 'ambient') patch.ambient = state.ambient;
    else if (name === 'exposure') patch.exposure = state.exposure;
    else if (name === 'var') patch.variable = state.variable;
    else if (name === 'time') patch.time = state.time;
    else if (name === 'zscale') patch.zscale = state.zscale;
    else if (name === 'optics') patch.optics = state.optics;
    else if (name === 'extinction') patch.extinction = state.extinction;
    else if (name === 'reff') patch.reff = state.reff;
    else if (name === 'droplets') patch.droplets = state.droplets;
    else if (name === 'air-density') patch.airDensity = state.airDensity;
    else if (name === 'sky') patch.sky = state.sky;
    else if (name === 'ground') patch.ground = state.ground;
    else if (name === 'pathtrace') patch.pathtrace = state.pathtrace;
    else if (name === 'clouds') patch.clouds = state.clouds;
    else if (name === 'place') patch.place = state.place;
    else if (name === 'impostors') patch.impostors = state.impostors;
    else if (name === 'flash') patch.flashes = state.flashes;
    else if (name === 'haze') patch.haze = state.haze;
    this.view.setState(patch);
  }
}

declare global {
  interface HTMLElementTagNameMap {
    'cloud-view': CloudViewElement;
  }
}

if (typeof customElements !== 'undefined' && !customElements.get('cloud-view')) {
  customElements.define('cloud-view', CloudViewElement);
}
