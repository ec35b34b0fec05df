// The simulation worker: the core's LES in a wasm instance of its own, stepping while running
// and handing each new ql field to the page (transferred: only ql leaves, never the state).
// One field is in flight at a time: the next goes when the page says the last is shown, so a
// slow renderer sees fewer fields, never a queue, and the simulation never waits for it.
import { coreWasmBytes } from '../core/wasm-bytes.js';
import { instantiateCore } from '../core/wasm.js';
import { Simulation, type LesExports } from './simulation.js';
import type { FromSim, ToSim } from './protocol.js';

const scope = self as unknown as { postMessage(m: FromSim, transfer?: Transferable[]): void; onmessage: ((e: MessageEvent<ToSim>) => void) | null };
const exportsPromise = coreWasmBytes().then((b) => instantiateCore(b)) as Promise<unknown> as Promise<LesExports>;

let sim: Simulation | null = null;
let running = false;
let stepsPerSecond = 0;   // 0: as fast as the core goes
let inFlight = false;     // a field is with the page
let dirty = false;        // steps taken since the last field sent
let timer: ReturnType<typeof setTimeout> | null = null;
const recent: number[] = []; // wall times of the last steps (for steps per second)

const SLICE_MS = 30; // steps per turn of the event loop: messages (pause, sources) are seen within this

function send(): void {
  if (!sim || inFlight) return;
  const ql = sim.ql();
  const { profiles: _p, ...stats } = sim.stats();
  const now = performance.now();
  while (recent.length && now - recent[0] > 2000) recent.shift();
  const rate = recent.length > 1 ? (1000 * (recent.length - 1)) / (recent[recent.length - 1] - recent[0] || 1) : 0;
  inFlight = true;
  dirty = false;
  scope.postMessage({ type: 'field', ql, dims: sim.dims, spacing: sim.spacing, stats, stepsPerSecond: rate, running, sources: sim.sources() }, [ql.buffer]);
}

function fail(e: unknown): void {
  running = false;
  scope.postMessage({ type: 'error', message: (e as Error).message ?? String(e) });
}

function stepOnce(): void {
  sim!.step();
  recent.push(performance.now());
  dirty = true;
}

function loop(): void {
  timer = null;
  if (!sim || !running) return;
  try {
    const t0 = performance.now();
    if (stepsPerSecond > 0) {
      stepOnce();
    } else {
      do stepOnce(); while (performance.now() - t0 < SLICE_MS);
    }
  } catch (e) { fail(e); return; }
  if (dirty) send();
  const wait = stepsPerSecond > 0 ? Math.max(0, 1000 / stepsPerSecond - (performance.now() - (recent.at(-1) ?? 0))) : 0;
  timer = setTimeout(loop, wait);
}

function schedule(): void { if (running && timer === null) timer = setTimeout(loop, 0); }

// Messages are handled one after another (reset waits for the wasm; a run sent meanwhile
// must not be overtaken by it).
let queue: Promise<void> = Promise.resolve();
scope.onmessage = (e: MessageEvent<ToSim>) => { queue = queue.then(() => handle(e.data)); };

async function handle(m: ToSim): Promise<void> {
  try {
    switch (m.type) {
      case 'reset': {
        const x = await exportsPromise;
        sim?.dispose();
        sim = null;
        running = false;
        recent.length = 0;
        sim = Simulation.create(x, m.setup.caseName, m.setup.size, m.setup.seed);
        if (m.setup.sources) sim.setSources(m.setup.sources);
        inFlight = false;
        send();
        break;
      }
      case 'run': running = true; stepsPerSecond = m.stepsPerSecond; schedule(); break;
      case 'pause': running = false; if (dirty) send(); break;
      case 'step': running = false; if (sim) { stepOnce(); send(); } break;
      case 'sources': sim?.setSources(m.sources); break;
      case 'shown': inFlight = false; if (dirty) send(); break;
    }
  } catch (err) { fail(err); }
}
