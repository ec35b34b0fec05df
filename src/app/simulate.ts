// The page's simulation: runs the LES in its own worker (src/sim/sim-worker.ts) and shows each
// new ql field in the view as a grid with droplet optics, keeping the camera, light and transfer
// the user set; the link says sim:CASE so that it starts the same simulation.
import type { CloudView } from '../view/cloud-view.js';
import { writeNrrd } from '../formats/nrrd.js';
import { SimClient, type SimField } from '../sim/sim-client.js';
import { formatSimSrc } from '../sim/sim-src.js';
import { SIM_FIELD_META, type SimSource } from '../sim/simulation.js';
import type { SimSetup } from '../sim/protocol.js';

export interface SimStatus { setup: SimSetup; field: SimField | null; running: boolean; error: string | null }

export class PageSimulation {
  private client: SimClient | null = null;
  private shown = 0;
  status: SimStatus | null = null;

  constructor(private readonly view: CloudView, private readonly onStatus: (s: SimStatus) => void) {}

  get active(): boolean { return this.client !== null; }

  /** A new simulation, paused on its initial state (start() runs it). */
  reset(setup: SimSetup): void {
    this.client ??= new SimClient(new URL('./sim-worker.js', import.meta.url), (f) => this.show(f), (message) => {
      if (this.status) { this.status.error = message; this.status.running = false; this.onStatus(this.status); }
    });
    this.shown = 0;
    this.status = { setup, field: null, running: false, error: null };
    this.client.reset(setup);
    this.onStatus(this.status);
  }

  // While running, fields come every few frames: the light is swept on the GPU where it can be
  // (CloudView.setLiveShading); paused, the view shades the full model on the wasm again.
  start(stepsPerSecond = 0): void {
    if (!this.status) return;
    this.status.running = true;
    this.view.setLiveShading(true);
    this.client?.run(stepsPerSecond);
    this.onStatus(this.status);
  }
  pause(): void { if (this.status) { this.status.running = false; this.view.setLiveShading(false); this.client?.pause(); this.onStatus(this.status); } }
  step(): void { if (this.status) { this.status.running = false; this.view.setLiveShading(false); this.client?.step(); } }
  setSources(sources: SimSource[]): void { if (this.status) { this.status.setup.sources = sources; this.client?.send({ type: 'sources', sources }); } }

  /** Leaves simulation mode (another file was opened). */
  stop(): void {
    this.view.setLiveShading(false);
    this.client?.dispose();
    this.client = null;
    this.status = null;
  }

  private async show(f: SimField): Promise<void> {
    if (!this.status) return;
    const first = this.shown === 0;
    const s = this.status.setup;
    const bytes = writeNrrd({ dims: f.dims, data: f.ql, spacing: f.spacing }, { keyValues: SIM_FIELD_META });
    const name = `${s.caseName} t=${f.stats.time_s.toFixed(0)}s`;
    // The first field frames the domain; later ones keep what the user has set.
    await this.view.load({ bytes, name }, undefined, !first,
      { keep: first ? {} : { camera: true, light: true, up: true, zscale: true } });
    this.view.state.src = formatSimSrc(s);
    this.shown++;
    this.status.field = f;
    this.status.running = f.running;
    this.onStatus(this.status);
  }
}

export function formatSimHud(s: SimStatus): string {
  const f = s.field;
  if (s.error) return `sim      ${s.setup.caseName}: ${s.error}`;
  if (!f) return `sim      ${s.setup.caseName} ${s.setup.size.join('x')}: starting`;
  const st = f.stats;
  const t = st.time_s >= 3600 ? `${(st.time_s / 3600).toFixed(2)} h` : `${st.time_s.toFixed(0)} s`;
  return [
    `sim      ${s.setup.caseName} ${f.dims.join('x')}  ${s.running ? 'running' : 'paused'}  t ${t}, step ${st.step}`,
    `         ${f.stepsPerSecond.toFixed(1)} steps/s, ${st.ms_per_step.toFixed(1)} ms/step`,
    `         cloud cover ${st.cloud_cover.toFixed(3)}, LWP ${st.lwp_g_m2.toFixed(2)} g/m2, base ${st.cloud_base_m === null ? '-' : st.cloud_base_m.toFixed(0)} m`,
  ].join('\n');
}
