// The control panel: source (file, folder, sample; variable picker), light, model and order,
// slices, transfer function, link.
import type { CloudView } from '../../view/cloud-view.js';
import { ORDERS, type Light } from '../../core/scene.js';
import { length, normalize, type Vec3 } from '../../render/camera.js';
import { TransferWidget } from './tf-widget.js';
import { el, labelled, select } from './dom.js';
import { scattering, type ViewState } from '../../view/state.js';
import { describeSun } from '../../sky/sun-light.js';
import type { OpticsMode } from '../../optics/optics.js';
import type { FolderFile } from '../../view/protocol.js';
import { VariablePicker } from './variable-picker.js';
import { FLASH_DEFAULT_INTENSITY, MAX_FLASHES } from '../../scene/flashes.js';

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
  private sky: HTMLInputElement;
  private ground: HTMLInputElement;
  /** The progressive path-traced still (physical models). */
  private pathtrace: HTMLInputElement;
  private up: HTMLSelectElement;
  /** Vertical exaggeration, log2 slider (1/4 .. 256). */
  private zscale: HTMLInputElement;
  private zscaleText: HTMLElement;
  private model: HTMLSelectElement;
  private sigma: HTMLInputElement;
  private sigmaText: HTMLSpanElement;
  private sigmaLabel: HTMLElement;
  private optics: HTMLSelectElement;
  /** Albedo on a log scale of 1 - albedo (10^-6 .. 1): cloud droplets sit at 0.99999. */
  private albedo: HTMLInputElement;
  private albedoText: HTMLSpanElement;
  private g: HTMLInputElement;
  private ms: HTMLSelectElement;
  private ambient: HTMLInputElement;
  private haze: HTMLInputElement;
  private flashText: HTMLSpanElement;
  private flashRow: HTMLDivElement;
  private exposure: HTMLInputElement;
  private physicalBox: HTMLDivElement;
  /** Hidden when the field has physical optics (the transfer function is not applied then). */
  private tfSection!: HTMLDetailsElement;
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
    this.kind = select([['file-sun', "the file's sun (place, time)"], ['directional', 'sun (directional)'], ['point', 'point light']], 'file-sun');
    this.dist = el('input', { type: 'range', min: 0, max: 1, step: 0.001 });
    this.distText = el('span', { class: 'hint' });
    this.color = el('input', { type: 'color' });
    this.intensity = el('input', { type: 'range', min: 0, max: 3, step: 0.01 });
    this.model = select([['physical', 'Physical (Beer-Lambert, single + multiple scattering)'],
      ['thesis', 'Thesis: the 2004 method (Walkington)'], ['thesis-physical', 'Thesis scheme with Beer-Lambert'],
      ['exact', 'Exact ray-marched reference (slow)']], view.state.model);
    this.model.onchange = () => view.setState({ model: this.model.value as ViewState['model'] });
    const slider = (min: number, max: number, step: number) => el('input', { type: 'range', min, max, step });
    // One slider: sigma_t on the density path, a multiplier of the physical extinction (1 =
    // physical) when the field has physical optics.
    this.sigma = slider(0, 3, 0.01);
    this.sigma.oninput = () => {
      const v = Number(this.sigma.value);
      if (this.physicalOptics()) view.setState({ extinction: Number((10 ** v).toPrecision(3)) });
      else view.setState({ sigmaT: Number((10 ** v).toPrecision(3)) });
    };
    this.optics = select([['auto', 'auto (droplets when the units say so)'], ['droplets', 'cloud droplets (physical)'],
      ['density', 'density (values are densities)']], view.state.optics);
    this.optics.onchange = () => view.setState({ optics: this.optics.value as OpticsMode });
    this.albedo = slider(-6, 0, 0.01);
    this.albedo.oninput = () => view.setState({ albedo: Number((1 - 10 ** Number(this.albedo.value)).toPrecision(7)) });
    this.albedoText = el('span', { class: 'hint' });
    this.g = slider(-0.9, 0.9, 0.01);
    this.g.oninput = () => view.setState({ g: Number(this.g.value) });
    this.ms = select([['volume', 'volume (diffusion, with the light)'], ['1', 'octave sum (fast, approximate)'], ['0', 'single scattering only']], 'volume');
    this.ms.onchange = () => view.setState({ ms: this.ms.value === 'volume' ? 'volume' : this.ms.value === '1' });
    this.ambient = slider(0, 1, 0.01);
    this.ambient.oninput = () => view.setState({ ambient: Number(this.ambient.value) });
    this.haze = slider(0, 0.5, 0.01);
    this.haze.oninput = () => view.setState({ haze: Number(this.haze.value) });
    // A flash (a point light) at the centre of the largest cloud, or of the grid; up to three.
    const addFlash = el('button', { type: 'button', text: 'add a flash', title: 'a point light inside the largest cloud (lightning); up to three' });
    addFlash.onclick = () => {
      const f = view.state.flashes;
      if (f.length < MAX_FLASHES) view.setState({ flashes: [...f, { xyz: view.largestCloudCentre(), intensity: FLASH_DEFAULT_INTENSITY }] });
    };
    const clearFlashes = el('button', { type: 'button', text: 'clear', title: 'remove the flashes' });
    clearFlashes.onclick = () => view.setState({ flashes: [] });
    this.flashText = el('span', { class: 'hint' });
    this.flashRow = el('div', { class: 'row' }, addFlash, clearFlashes, this.flashText);
    this.exposure = slider(-2, 2, 0.01);
    this.exposure.oninput = () => view.setState({ exposure: Number((2 ** Number(this.exposure.value)).toPrecision(3)) });
    this.pathtrace = el('input', { type: 'checkbox' });
    this.pathtrace.onchange = () => view.setState({ pathtrace: this.pathtrace.checked });
    this.sigmaText = el('span', { class: 'hint' });
    this.sigmaLabel = labelled('extinction sigma_t', this.sigma);
    this.physicalBox = el('div', {}, labelled('optics', this.optics), this.sigmaLabel, this.sigmaText,
      labelled('albedo', this.albedo), this.albedoText, labelled('phase g', this.g), labelled('multiple scattering', this.ms),
      labelled('sky ambient', this.ambient), labelled('exposure', this.exposure),
      labelled('path-traced still (progressive)', this.pathtrace),
      el('p', { class: 'hint', text: 'Unbiased path tracing of this view at half resolution, refined while nothing moves (up to 1024 samples per pixel); on the flat background: the sky gradient and the ground are not in the path tracer.' }));
    this.order = select(ORDERS.map((o) => [o, o] as const), 'radix');
    this.slices = select([['auto', 'auto (voxels on screen)'], ['thesis', 'thesis (by distance)'], ['manual', 'manual']], 'auto');
    this.manual = el('input', { type: 'number', min: 1, max: 4000, step: 10, value: 100 });
    this.lod = el('input', { type: 'checkbox' });
    this.sky = el('input', { type: 'checkbox' });
    this.sky.onchange = () => view.setState({ sky: this.sky.checked });
    this.ground = el('input', { type: 'checkbox' });
    this.ground.onchange = () => view.setState({ ground: this.ground.checked });
    this.up = select([['z', 'z up (forecast grids)'], ['y', 'y up']], 'z');
    this.zscale = el('input', { type: 'range', min: -2, max: 8, step: 0.01, 'aria-label': 'vertical exaggeration' });
    this.zscale.oninput = () => view.setState({ zscale: Number((2 ** Number(this.zscale.value)).toPrecision(3)) });
    this.zscaleText = el('span', { class: 'hint' });
    const copy = el('button', { type: 'button', text: 'Copy link', title: 'copy a link that reproduces this view' });
    copy.onclick = () => hooks.copyLink();
    this.linkNote = el('p', { class: 'hint' });
    this.tf = new TransferWidget(view.state.tf, (tf) => view.setState({ tf }));

    // Sections fold (details), so the panel fits an 800-pixel-high window; Copy link sits in
    // the first row, always in reach.
    const section = (title: string, open: boolean, ...children: (Node | string)[]) => {
      const d = el('details', { class: 'section' }, el('summary', { text: title }), ...children);
      d.open = open;
      return d;
    };
    root.append(
      el('div', { class: 'row' }, fileButton, folderButton, copy, file, folder), el('div', { class: 'row' }, this.sample), this.linkNote,
      section('Cloud', true, this.source, this.variables.element,
        el('p', { class: 'hint', text: 'Or drop files anywhere: NRRD, NetCDF, VDB, raw (asks for dims), Mitsuba .vol; several files: a time series; a Zarr folder.' })),
      section('Light', true, labelled('kind', this.kind), labelled('distance', this.dist), this.distText,
        labelled('colour', this.color), labelled('intensity', this.intensity), this.flashRow,
        el('p', { class: 'hint', text: 'Shift-drag or right-drag on the view moves the light around the cloud.' })),
      section('Shading', true, el('label', { class: 'stack' }, el('span', { text: 'model' }), this.model), labelled('order', this.order), this.physicalBox),
      section('Rendering', false, labelled('slices', this.slices), labelled('manual slices', this.manual),
        labelled('half-res texture when far', this.lod), labelled('sky', this.sky), labelled('ground under the grid', this.ground), labelled('haze (light shafts)', this.haze), labelled('up axis', this.up),
        labelled('vertical exaggeration', this.zscale), this.zscaleText,
        el('p', { class: 'hint', text: 'Drag: orbit. Wheel: zoom. Ctrl/middle-drag: pan. WASD QE: fly, arrows: look.' })),
      this.tfSection = section('Transfer function', false, this.tf.element),
    );

    this.kind.onchange = () => {
      if (this.kind.value === 'file-sun') {
        view.setState({ lightAuto: true });
        return;
      }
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
    view.addEventListener('load', () => { describe(); this.sync(); });
    view.addEventListener('step', describe);
    this.sync();
  }

  /** The field shown has physical optics (extinction from its water). */
  private physicalOptics(): boolean {
    return this.view.info?.optics?.optics === 'droplets';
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
    this.kind.value = s.lightAuto ? 'file-sun' : s.light.kind;
    this.dist.disabled = s.lightAuto || s.light.kind !== 'point';
    const d = length(s.light.xyz);
    if (document.activeElement !== this.dist) this.dist.value = String(this.sliderFromDistance(d));
    const sun = s.lightAuto ? this.view.info?.suns?.[Math.min(s.time, (this.view.info?.suns.length ?? 1) - 1)] : undefined;
    this.distText.textContent = sun ? describeSun(sun)
      : s.light.kind === 'point' ? `${d.toPrecision(4)} units from the centre (thesis regime 25-75)` : 'at infinity';
    this.color.value = toHex(s.color);
    this.intensity.value = String(s.intensity);
    this.order.value = s.order;
    this.model.value = s.model;
    this.order.disabled = s.model === 'physical' || s.model === 'exact';
    this.physicalBox.hidden = s.model === 'thesis';
    this.optics.value = s.optics;
    const o = this.view.info?.optics;
    const physical = this.physicalOptics();
    this.sigma.min = physical ? '-2' : '0';
    this.sigma.max = physical ? '2' : '3';
    if (document.activeElement !== this.sigma) this.sigma.value = String(Math.log10(Math.max(physical ? 0.01 : 1, physical ? s.extinction : s.sigmaT)));
    this.sigmaLabel.firstChild!.textContent = physical ? 'extinction x physical' : 'extinction sigma_t';
    this.sigmaText.textContent = physical && o
      ? `x${s.extinction}: ${o.phase} ${o.quantity === 'content' ? 'water content' : 'mixing ratio'}, ${o.reffMicron !== null ? `r_eff ${o.reffMicron} micron` : `r_eff ${o.reffSource}`}; beta up to ${((o.betaMaxPerM ?? 0) * 1000 * s.extinction).toPrecision(3)} /km, column optical depth up to ${((o.tauMax ?? 0) * s.extinction).toPrecision(3)}${o.airDensitySource ? `; air density: ${o.airDensitySource}` : ''}`
      : `sigma_t ${s.sigmaT} per unit density per world unit${o?.reason ? ` (density path: ${o.reason})` : ''}`;
    const sc = scattering(s, o);
    if (document.activeElement !== this.albedo) this.albedo.value = String(Math.log10(Math.max(1e-6, 1 - sc.albedo)));
    this.albedoText.textContent = `albedo ${sc.albedo}${s.albedo === null ? ' (cloud particles)' : ''}`;
    this.g.value = String(sc.g);
    this.ms.value = s.ms === 'volume' ? 'volume' : s.ms ? '1' : '0';
    this.ambient.value = String(s.ambient);
    this.haze.value = String(s.haze);
    this.haze.disabled = !s.sky;
    this.flashText.textContent = s.flashes.length ? `${s.flashes.length} flash${s.flashes.length > 1 ? 'es' : ''}` : 'no flashes';
    if (document.activeElement !== this.exposure) this.exposure.value = String(Math.log2(s.exposure));
    this.slices.value = typeof s.slices === 'number' ? 'manual' : s.slices;
    if (typeof s.slices === 'number') this.manual.value = String(s.slices);
    this.lod.checked = s.lod;
    this.sky.checked = s.sky;
    this.ground.checked = s.ground ?? this.view.groundShown;
    this.ground.disabled = !s.sky;
    this.pathtrace.checked = s.pathtrace;
    this.up.value = s.up;
    if (document.activeElement !== this.zscale) this.zscale.value = String(Math.log2(s.zscale));
    this.zscaleText.textContent = s.zscale === 1 ? 'x1: true proportions' : `x${s.zscale} along the up axis`;
    this.tf.set(s.tf);
    this.tfSection.hidden = physical;
  }
}
