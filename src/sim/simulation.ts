// The large-eddy simulation of the C core (wasm/les/, API in wasm/les/les.h) as an object:
// one case on one grid, stepped, read out as ql fields and statistics. It owns the wasm
// heap above where it was created (the CLI's and the simulation worker's instance hold
// nothing else), so create one per instance and dispose it before making another.

/** The exports of cloudview.wasm this module uses (see wasm/les/les.h). */
export interface LesExports {
  memory: WebAssembly.Memory;
  cv_sbrk(delta: number): number;
  cv_les_state_bytes(nx: number, ny: number, nz: number): number;
  cv_les_init(mem: number, bytes: number, caseId: number, nx: number, ny: number, nz: number, seed: number): number;
  cv_les_step(state: number, dtMax: number): number;
  cv_les_time(state: number): number;
  cv_les_steps(state: number): number;
  cv_les_last_dt(state: number): number;
  cv_les_spacing(state: number, out: number): number;
  cv_les_heights(state: number, out: number): number;
  cv_les_ql(state: number, out: number): number;
  cv_les_field(state: number, which: number, out: number): number;
  cv_les_stats(state: number, out: number): number;
  cv_les_set_sources(state: number, count: number, sources: number): number;
  cv_les_sources(state: number, out: number): number;
  cv_les_hash(state: number): bigint;
  cv_les_error_name(code: number): number;
}

/** Case names in the order of wasm/les/les.h's CV_LES_CASE_*. */
export const SIM_CASES = ['bomex', 'thermal', 'bubble', 'dry'] as const;
export type SimCase = typeof SIM_CASES[number];

/** Default grid per case: BOMEX's intercomparison grid, the thermal's interactive one. */
export const SIM_DEFAULT_SIZE: Record<SimCase, [number, number, number]> = {
  bomex: [64, 64, 75], thermal: [32, 32, 48], bubble: [32, 32, 40], dry: [32, 32, 48],
};
export const SIM_DEFAULT_CASE: SimCase = 'thermal';
export const SIM_DEFAULT_SEED = 1;
export const SIM_MAX_SOURCES = 16;
/** What a ql field is, for the readers' optics (NRRD key:=value lines become the grid's meta:
 * src/optics/quantity.ts reads variable and units, src/optics/optics.ts spacingUnits). */
export const SIM_FIELD_META: Record<string, string> = { variable: 'ql', units: 'kg/kg', spacingUnits: 'm' };

/** A surface patch of the thermal case: centre (m), radius (m), w'thl' (K m/s), w'qt' (m/s). */
export interface SimSource { x: number; y: number; radius: number; heatFlux: number; moistureFlux: number }

/** One record of PREFIX.json (cloudview simulate) and of the page's HUD. */
export interface SimStats {
  time_s: number;
  step: number;
  cloud_base_m: number | null;
  cloud_top_m: number | null;
  cloud_cover: number;
  max_cloud_fraction: number;
  max_cloud_fraction_height_m: number | null;
  lwp_g_m2: number;
  ql_max: number;
  w_max_m_s: number;
  divergence_max_s: number;
  ms_per_step: number;
  profiles: { height_m: number[]; thl: number[]; qt: number[]; ql: number[]; cloud_fraction: number[] };
}

const STATS_HEAD = 11; // CV_LES_STATS

export class SimulationError extends Error {}

export class Simulation {
  readonly dims: [number, number, number];
  readonly spacing: [number, number, number];
  readonly heights: number[];
  private readonly base: number;
  private readonly state: number;
  private readonly scratch: number; // stats (doubles), then the float32 field
  private disposed = false;
  private msTotal = 0;

  private constructor(private readonly x: LesExports, readonly caseName: SimCase, dims: [number, number, number], readonly seed: number) {
    const [nx, ny, nz] = dims;
    const bytes = x.cv_les_state_bytes(nx, ny, nz);
    if (!bytes) {
      throw new SimulationError(`grid ${nx}x${ny}x${nz} not accepted: nx and ny in 4..1024 with prime factors 2, 3 and 5 only (the pressure solver's FFT), nz in 4..512`);
    }
    const fieldBytes = 4 * nx * ny * nz, statsBytes = 8 * (STATS_HEAD + 4 * nz);
    this.base = x.cv_sbrk(0);
    const pad = (8 - (this.base % 8)) % 8;
    const total = pad + bytes + statsBytes + fieldBytes;
    if (x.cv_sbrk(total) === -1) throw new SimulationError(`out of wasm memory: the ${nx}x${ny}x${nz} simulation needs ${(total / 2 ** 20).toFixed(0)} MiB`);
    this.state = this.base + pad;
    this.scratch = this.state + bytes;
    const rc = x.cv_les_init(this.state, bytes, SIM_CASES.indexOf(caseName), nx, ny, nz, seed >>> 0);
    if (rc !== 0) { this.release(); throw new SimulationError(`simulation init: ${this.errorName(rc)}`); }
    this.dims = [nx, ny, nz];
    x.cv_les_spacing(this.state, this.scratch);
    const sp = new Float64Array(x.memory.buffer, this.scratch, 3);
    this.spacing = [sp[0], sp[1], sp[2]];
    x.cv_les_heights(this.state, this.scratch);
    this.heights = Array.from(new Float64Array(x.memory.buffer, this.scratch, nz));
  }

  static create(x: LesExports, caseName: SimCase, dims?: [number, number, number], seed = SIM_DEFAULT_SEED): Simulation {
    if (!SIM_CASES.includes(caseName)) throw new SimulationError(`unknown case "${caseName}" (one of ${SIM_CASES.join(', ')})`);
    return new Simulation(x, caseName, dims ?? SIM_DEFAULT_SIZE[caseName], seed);
  }

  private errorName(code: number): string {
    const p = this.x.cv_les_error_name(code);
    const bytes = new Uint8Array(this.x.memory.buffer, p, 200);
    return new TextDecoder().decode(bytes.subarray(0, bytes.indexOf(0)));
  }

  private check(): void { if (this.disposed) throw new SimulationError('the simulation was disposed'); }

  get time(): number { return this.x.cv_les_time(this.state); }
  get steps(): number { return this.x.cv_les_steps(this.state); }
  get lastDt(): number { return this.x.cv_les_last_dt(this.state); }
  /** Mean wall time per step so far (ms). */
  get msPerStep(): number { return this.steps ? this.msTotal / this.steps : 0; }

  /** One time step, no longer than dtMax seconds (so that outputs land on exact times). */
  step(dtMax = 1e9): void {
    this.check();
    const t0 = performance.now();
    const rc = this.x.cv_les_step(this.state, dtMax);
    this.msTotal += performance.now() - t0;
    if (rc !== 0) throw new SimulationError(`step ${this.steps + 1} at t = ${this.time.toFixed(1)} s: ${this.errorName(rc)}`);
  }

  /** Cloud water ql (kg/kg), x fastest, z up: a fresh array (transferable). */
  ql(): Float32Array { return this.field(-1); }

  /** -1 ql, 0 thl, 1 qt, 2 w, 3 u, 4 v (cell centres, float32, a fresh array). */
  field(which: number): Float32Array {
    this.check();
    const [nx, ny, nz] = this.dims, n = nx * ny * nz;
    const out = this.scratch + 8 * (STATS_HEAD + 4 * nz);
    const rc = this.x.cv_les_field(this.state, which, out);
    if (rc !== 0) throw new SimulationError(this.errorName(rc));
    return new Float32Array(this.x.memory.buffer, out, n).slice();
  }

  stats(): SimStats {
    this.check();
    const nz = this.dims[2];
    this.x.cv_les_stats(this.state, this.scratch);
    const s = new Float64Array(this.x.memory.buffer, this.scratch, STATS_HEAD + 4 * nz);
    const orNull = (v: number) => (Number.isFinite(v) ? v : null);
    const prof = (i: number) => Array.from(s.subarray(STATS_HEAD + i * nz, STATS_HEAD + (i + 1) * nz));
    return {
      time_s: this.time, step: this.steps,
      cloud_base_m: orNull(s[0]), cloud_top_m: orNull(s[1]), cloud_cover: s[2],
      max_cloud_fraction: s[3], max_cloud_fraction_height_m: orNull(s[4]), lwp_g_m2: s[5], ql_max: s[6],
      w_max_m_s: s[7], divergence_max_s: s[10], ms_per_step: this.msPerStep,
      profiles: { height_m: this.heights, thl: prof(0), qt: prof(1), ql: prof(2), cloud_fraction: prof(3) },
    };
  }

  setSources(sources: readonly SimSource[]): void {
    this.check();
    if (sources.length > SIM_MAX_SOURCES) throw new SimulationError(`at most ${SIM_MAX_SOURCES} sources, found ${sources.length}`);
    const p = this.scratch;
    const a = new Float64Array(this.x.memory.buffer, p, 5 * sources.length);
    sources.forEach((q, i) => a.set([q.x, q.y, q.radius, q.heatFlux, q.moistureFlux], 5 * i));
    const rc = this.x.cv_les_set_sources(this.state, sources.length, p);
    if (rc !== 0) throw new SimulationError(`sources: ${this.errorName(rc)} (radius > 0 m, heat flux 0..2 K m/s, moisture flux 0..0.002 m/s)`);
  }

  /** The surface sources in use (the case's own until setSources). */
  sources(): SimSource[] {
    this.check();
    const n = this.x.cv_les_sources(this.state, this.scratch);
    const a = new Float64Array(this.x.memory.buffer, this.scratch, 5 * Math.max(0, n));
    return Array.from({ length: Math.max(0, n) }, (_, i) => ({ x: a[5 * i], y: a[5 * i + 1], radius: a[5 * i + 2], heatFlux: a[5 * i + 3], moistureFlux: a[5 * i + 4] }));
  }

  /** FNV-1a hash of the prognostic fields (determinism checks). */
  hash(): bigint { this.check(); return BigInt.asUintN(64, this.x.cv_les_hash(this.state)); }

  private release(): void { this.x.cv_sbrk(this.base - this.x.cv_sbrk(0)); }

  dispose(): void {
    if (this.disposed) return;
    this.disposed = true;
    this.release();
  }
}
