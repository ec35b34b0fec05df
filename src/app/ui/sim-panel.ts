// The Simulate section of the panel: case, start/pause, step, reset, speed, and for the
// thermal case the surface source (where on the ground, how large, how warm and moist).
import { el, labelled, select } from './dom.js';
import type { PageSimulation, SimStatus } from '../simulate.js';
import { SIM_DEFAULT_SEED, SIM_DEFAULT_SIZE, type SimCase } from '../../sim/simulation.js';
import { sourceOf } from '../../sim/sim-src.js';

const SPEEDS: readonly (readonly [string, string])[] = [['10', '10 steps/s'], ['0', 'as fast as it goes'], ['2', '2 steps/s']];
/** The speed a simulation starts at: a thermal's cumulus forms in about 15 s of wall time. */
export const SIM_DEFAULT_SPEED = 10;


export class SimPanel {
  readonly element: HTMLElement;
  private caseSel = select([['thermal', 'thermal: one cumulus (32x32x48)'], ['bomex', 'BOMEX shallow cumulus (64x64x75)']], 'thermal');
  private runBtn = el('button', { type: 'button', text: 'Start' });
  private stepBtn = el('button', { type: 'button', text: 'Step' });
  private resetBtn = el('button', { type: 'button', text: 'Reset' });
  private speed = select(SPEEDS, String(SIM_DEFAULT_SPEED));
  // filled from the simulation's sources (update)
  private srcX = el('input', { type: 'number', min: 0, step: 50 });
  private srcY = el('input', { type: 'number', min: 0, step: 50 });
  private srcR = el('input', { type: 'number', min: 50, max: 800, step: 25 });
  private srcHeat = el('input', { type: 'number', min: 0, max: 2, step: 0.05 });
  private sourceBox: HTMLElement;

  /** Double-click on the ground places the thermal's source there (pick: CloudView.pickGround). */
  attachGround(canvas: HTMLElement, pick: (x: number, y: number) => [number, number] | null): void {
    canvas.addEventListener('dblclick', (e) => {
      if (this.sim.status?.setup.caseName !== 'thermal') return;
      const f = pick(e.clientX, e.clientY), field = this.sim.status.field;
      if (!f || !field) return;
      e.preventDefault();
      // the domain's extent as the simulation reports it (cells x spacing, metres)
      this.srcX.value = String(Math.round(f[0] * field.dims[0] * field.spacing[0]));
      this.srcY.value = String(Math.round(f[1] * field.dims[1] * field.spacing[1]));
      this.sim.setSources([this.source()]);
    });
  }

  constructor(private readonly sim: PageSimulation) {
    const apply = el('button', { type: 'button', text: 'Apply source' });
    this.sourceBox = el('div', {}, el('p', { class: 'hint', text: 'Surface source of the thermal case: double-click the ground to place it, or give metres on the 1.6 km ground (heat flux in K m/s, moisture with it).' }),
      labelled('x (m)', this.srcX), labelled('y (m)', this.srcY), labelled('radius (m)', this.srcR), labelled('heat flux', this.srcHeat), apply);
    this.element = el('details', { class: 'section', open: true }, el('summary', { text: 'Simulate (LES)' }),
      labelled('case', this.caseSel), el('div', { class: 'buttons' }, this.runBtn, this.stepBtn, this.resetBtn), labelled('speed', this.speed),
      this.sourceBox,
      el('p', { class: 'hint', text: 'An anelastic large-eddy simulation in the wasm core, in its own worker; each new cloud-water field is shaded and drawn while camera moves stay with the renderer.' }));
    this.element.hidden = true;
    this.runBtn.onclick = () => (this.sim.status?.running ? this.sim.pause() : this.sim.start(Number(this.speed.value)));
    this.stepBtn.onclick = () => this.sim.step();
    this.resetBtn.onclick = () => this.reset();
    this.caseSel.onchange = () => this.reset();
    this.speed.onchange = () => { if (this.sim.status?.running) this.sim.start(Number(this.speed.value)); };
    apply.onclick = () => this.sim.setSources([this.source()]);
  }

  private source() {
    const num = (i: HTMLInputElement, lo: number, hi: number) => Math.min(hi, Math.max(lo, Number(i.value) || 0));
    return sourceOf(num(this.srcX, 0, 1e5), num(this.srcY, 0, 1e5), num(this.srcR, 50, 800), num(this.srcHeat, 0, 2));
  }

  private reset(): void {
    const caseName = this.caseSel.value as SimCase;
    this.sim.reset({ caseName, size: SIM_DEFAULT_SIZE[caseName], seed: this.sim.status?.setup.seed ?? SIM_DEFAULT_SEED,
      ...(caseName === 'thermal' && this.sim.status?.setup.sources ? { sources: this.sim.status.setup.sources } : {}) });
  }

  update(s: SimStatus | null): void {
    this.element.hidden = !s;
    if (!s) return;
    this.caseSel.value = s.setup.caseName;
    this.runBtn.textContent = s.running ? 'Pause' : 'Start';
    this.sourceBox.hidden = s.setup.caseName !== 'thermal';
    // the inputs show the simulation's first source (the case's own until one is placed)
    const q = s.field?.sources[0];
    if (q && document.activeElement?.parentElement?.parentElement !== this.sourceBox) {
      this.srcX.value = String(+q.x.toFixed(1)); this.srcY.value = String(+q.y.toFixed(1));
      this.srcR.value = String(+q.radius.toFixed(1)); this.srcHeat.value = String(+q.heatFlux.toFixed(3));
    }
  }
}
