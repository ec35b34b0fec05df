// The control panel: source (file, folder, sample; variable picker), light, model and order,
// slices, transfer function, link.
import type { CloudView } from '../../embed/cloud-view.js';
import { ORDERS, type Light } from '../../core/cloudview.js';
import { length, normalize, type Vec3 } from '../../render/camera.js';
import { TransferWidget } from './tf-widget.js';
import { el, labelled, select } from './dom.js';
import type { ViewState } from '../state.js';
import type { FolderFile } from '../protocol.js';
import { VariablePicker } from './variable-picker.js';

export interface PanelHooks {
  /** One file, or several (a time series). */
  openFiles(files: File[]): void;
  /** A folder chosen with the folder picker: a Zarr store, or its files as a series. */
  openFolder(files: FolderFile[]): void;
  openSample(id: string): void;
  copyLink(): void;
  samples: readonly { id: string; title: string }[];
}

const toHex = (c: Vec3) => '#' + c.map((x) => Math.round(Math.min(1, Math.max(0, x)) * 255).toString(16).padStart(2, '0')).join('');
const fromHex = (h: string): Vec3 => [1, 3, 5].map((i) => parseInt(h.slice(i, i + 2), 16) / 255) as Vec3;

export class Panel {
  private tf: TransferWidget;
  private kind: HTMLSelectElement;
  private dist: HTMLInputElement;
  private distText: HTMLSpanElement;
  private color: HTMLInputElement;
  private intensity: HTMLInputElement;
  private order: HTMLSelectElement;
  private slices: HTMLSelectElement;
  private manual: HTMLInputElement;
  private lod: HTMLInputElement;
  private up: HTMLSelectElement;
  /** Vertical exaggeration, log2 slider (1/4 .. 256). */
  private zscale: HTMLInputElement;
  private zscaleText: HTMLElement;
  private model: HTMLSelectElement;
  private sigma: HTMLInputElement;
  private sigmaText: HTMLSpanElement;
  private albedo: HTMLInputElement;
  private g: HTMLInputElement;
  private ms: HTMLInputElement;
  private ambient: HTMLInputElement;
  private exposure: HTMLInputElement;
  private physicalBox: HTMLDivElement;
  private sample: HTMLSelectElement;
  readonly linkNote: HTMLParagraphElement;
  readonly source: HTMLParagraphElement;
  readonly variables: VariablePicker;

  constructor(root: HTMLElement, private view: CloudView, hooks: PanelHooks) {
    const file = el('input', { type: 'file', multiple: true, 'aria-label': 'open files', class: 'hidden-input',
      accept: '.nrrd,.nhdr,.raw,.vol,.nc,.nc3,.nc4,.cdf,.h5,.hdf5,.vdb,.nvdb,.json,.txt,.dat' });
    file.onchange = () => { if (file.files?.length) hooks.openFiles([...file.files]); file.value = ''; };
    // A folder (a Zarr store, or files of a time series); webkitdirectory is the attribute every browser knows.
    const folder = el('input', { type: 'file', webkitdirectory: true, 'aria-label': 'open folder', class: 'hidden-input' });
    folder.onchange = () => {
      const files = [...(folder.files ?? [])].map((f) => ({ path: f.webkitRelativePath || f.name, file: f }));
      if (files.length) hooks.openFolder(files);
      folder.value = '';
    };
    const fileButton = el('button', { type: 'button', text: 'Files...', title: 'open a file, or several as a time series' });
    fileButton.onclick = () => file.click();
    const folderButton = el('button', { type: 'button', text: 'Folder...', title: 'open a Zarr store or a folder of time steps' });
    folderButton.onclick = () => folder.click();
    this.variables = new VariablePicker(view);
    this.sample = select([['', 'sample...'], ...hooks.samples.map((s) => [s.id, s.title] as const)], '');
    this.sample.onchange = () => { if (this.sample.value) hooks.openSample(this.sample.value); this.sample.value = ''; };
    this.source = el('p', { class: 'hint' });
    this.kind = select([['point', 'point light'], ['directional', 'sun (directional)']], 'point');
    this.dist = el('input', { type: 'range', min: 0, max: 1, step: 0.001 });
    this.distText = el('span', { class: 'hint' });
    this.color = el('input', { type: 'color' });
    this.intensity = el('input', { type: 'range', min: 0, max: 3, step: 0.01 });
    this.model = select([['physical', 'Physical (Beer-Lambert, single + multiple scattering)'],
      ['thesis', 'Thesis: the 2004 method (Walkington)'], ['thesis-physical', 'Thesis scheme with Beer-Lambert'],
      ['exact', 'Exact ray-marched reference (slow)']], view.state.model);
    this.model.onchange = () => view.setState({ model: this.model.value as ViewState['model'] });
    const slider = (min: number, max: number, step: number) => el('input', { type: 'range', min, max, step });
    this.sigma = slider(0, 3, 0.01);
    this.sigma.oninput = () => view.setState({ sigmaT: Number((10 ** Number(this.sigma.value)).toPrecision(3)) });
    this.albedo = slider(0, 1, 0.01);
    this.albedo.oninput = () => view.setState({ albedo: Number(this.albedo.value) });
    this.g = slider(-0.9, 0.9, 0.01);
    this.g.oninput = () => view.setState({ g: Number(this.g.value) });
    this.ms = el('input', { type: 'checkbox' });
    this.ms.onchange = () => view.setState({ ms: this.ms.checked });
    this.ambient = slider(0, 1, 0.01);
    this.ambient.oninput = () => view.setState({ ambient: Number(this.ambient.value) });
    this.exposure = slider(-2, 2, 0.01);
    this.exposure.oninput = () => view.setState({ exposure: Number((2 ** Number(this.exposure.value)).toPrecision(3)) });
    this.sigmaText = el('span', { class: 'hint' });
    this.physicalBox = el('div', {}, labelled('extinction sigma_t', this.sigma), this.sigmaText,
      labelled('albedo', this.albedo), labelled('phase g', this.g), labelled('multiple scattering', this.ms),
      labelled('sky ambient', this.ambient), labelled('exposure', this.exposure));
    this.order = select(ORDERS.map((o) => [o, o] as const), 'radix');
    this.slices = select([['auto', 'auto (voxels on screen)'], ['thesis', 'thesis (by distance)'], ['manual', 'manual']], 'auto');
    this.manual = el('input', { type: 'number', min: 1, max: 4000, step: 10, value: 100 });
    this.lod = el('input', { type: 'checkbox' });
    this.up = select([['z', 'z up (forecast grids)'], ['y', 'y up']], 'z');
    this.zscale = el('input', { type: 'range', min: -2, max: 8, step: 0.01, 'aria-label': 'vertical exaggeration' });
    this.zscale.oninput = () => view.setState({ zscale: Number((2 ** Number(this.zscale.value)).toPrecision(3)) });
    this.zscaleText = el('span', { class: 'hint' });
    const copy = el('button', { type: 'button', text: 'Copy link' });
    copy.onclick = () => hooks.copyLink();
    this.linkNote = el('p', { class: 'hint' });
    this.tf = new TransferWidget(view.state.tf, (tf) => view.setState({ tf }));

    root.append(
      el('h2', { text: 'Cloud' }), el('div', { class: 'row' }, fileButton, folderButton, this.sample, file, folder), this.source,
      this.variables.element,
      el('p', { class: 'hint', text: 'Or drop files anywhere: NRRD, NetCDF, VDB, raw (asks for dims), Mitsuba .vol; several files: a time series; a Zarr folder.' }),
      el('h2', { text: 'Light' }), labelled('kind', this.kind), labelled('distance', this.dist), this.distText,
      labelled('colour', this.color), labelled('intensity', this.intensity),
      el('p', { class: 'hint', text: 'Shift-drag or right-drag on the view moves the light around the cloud.' }),
      el('h2', { text: 'Shading' }), labelled('model', this.model), labelled('order', this.order), this.physicalBox,
      el('h2', { text: 'Rendering' }), labelled('slices', this.slices), labelled('manual slices', this.manual),
      labelled('half-res texture when far', this.lod), labelled('up axis', this.up),
      labelled('vertical exaggeration', this.zscale), this.zscaleText,
      el('p', { class: 'hint', text: 'Drag: orbit. Wheel: zoom. Ctrl/middle-drag: pan. WASD QE: fly, arrows: look.' }),
      el('h2', { text: 'Transfer function' }), this.tf.element,
      el('h2', { text: 'Share' }), copy, this.linkNote,
    );

    this.kind.onchange = () => {
      const l = view.state.light;
      const dir = normalize(l.xyz);
      const light: Light = this.kind.value === 'point'
        ? { kind: 'point', xyz: dir.map((x) => x * 50) as Vec3 }
        : { kind: 'directional', xyz: dir };
      view.setLight(light);
    };
    this.dist.oninput = () => {
      const l = view.state.light;
      if (l.kind !== 'point') return;
      const d = this.distanceFromSlider(Number(this.dist.value));
      view.setDragging(true);
      view.setLight({ kind: 'point', xyz: normalize(l.xyz).map((x) => Number((x * d).toPrecision(6))) as Vec3 });
    };
    this.dist.onchange = () => view.setDragging(false);
    this.color.oninput = () => view.setState({ color: fromHex(this.color.value) });
    this.intensity.oninput = () => view.setState({ intensity: Number(this.intensity.value) });
    this.order.onchange = () => view.setState({ order: this.order.value as ViewState['order'] });
    const slices = () => view.setState({ slices: this.slices.value === 'manual' ? Math.max(1, Math.min(4000, Math.round(Number(this.manual.value) || 100))) : this.slices.value as 'auto' | 'thesis' });
    this.slices.onchange = slices;
    this.manual.onchange = () => { this.slices.value = 'manual'; slices(); };
    this.lod.onchange = () => view.setState({ lod: this.lod.checked });
    this.up.onchange = () => view.setState({ up: this.up.value as 'z' | 'y' });
    view.addEventListener('statechange', () => this.sync());
    // A new file or variable, and each time step: its range and histogram.
    const describe = () => {
      const info = view.info;
      if (info) {
        this.tf.setHistogram(info.histogram, info.min, info.max);
        const resampled = info.meta.resampled ? `; ${info.meta.resampled}` : '';
        this.source.textContent = `${info.name}: ${info.format}, ${info.dims.join(' x ')} ${info.valueType}, values ${info.min.toPrecision(3)}..${info.max.toPrecision(3)}${resampled}`;
      }
    };
    view.addEventListener('load', describe);
    view.addEventListener('step', describe);
    this.sync();
  }

  /** Log scale from just outside the grid to 10^4 units. */
  private minDistance(): number {
    const d = this.view.info?.dims ?? [1, 1, 1];
    const h = 2 / Math.max(...d);
    return 1.02 * h * Math.hypot(...d) / 2;
  }

  private distanceFromSlider(s: number): number {
    const lo = this.minDistance();
    return lo * Math.pow(1e4 / lo, s);
  }

  private sliderFromDistance(d: number): number {
    const lo = this.minDistance();
    return Math.min(1, Math.max(0, Math.log(d / lo) / Math.log(1e4 / lo)));
  }

  sync(): void {
    const s = this.view.state;
    this.kind.value = s.light.kind;
    this.dist.disabled = s.light.kind !== 'point';
    const d = length(s.light.xyz);
    if (document.activeElement !== this.dist) this.dist.value = String(this.sliderFromDistance(d));
    this.distText.textContent = s.light.kind === 'point'
      ? `${d.toPrecision(4)} units from the centre (thesis regime 25-75)` : 'at infinity';
    this.color.value = toHex(s.color);
    this.intensity.value = String(s.intensity);
    this.order.value = s.order;
    this.model.value = s.model;
    this.order.disabled = s.model === 'physical' || s.model === 'exact';
    this.physicalBox.hidden = s.model === 'thesis';
    if (document.activeElement !== this.sigma) this.sigma.value = String(Math.log10(Math.max(1, s.sigmaT)));
    this.sigmaText.textContent = `sigma_t ${s.sigmaT} per unit density per world unit`;
    this.albedo.value = String(s.albedo);
    this.g.value = String(s.g);
    this.ms.checked = s.ms;
    this.ambient.value = String(s.ambient);
    if (document.activeElement !== this.exposure) this.exposure.value = String(Math.log2(s.exposure));
    this.slices.value = typeof s.slices === 'number' ? 'manual' : s.slices;
    if (typeof s.slices === 'number') this.manual.value = String(s.slices);
    this.lod.checked = s.lod;
    this.up.value = s.up;
    if (document.activeElement !== this.zscale) this.zscale.value = String(Math.log2(s.zscale));
    this.zscaleText.textContent = s.zscale === 1 ? 'x1: true proportions' : `x${s.zscale} along the up axis`;
    this.tf.set(s.tf);
  }
}
