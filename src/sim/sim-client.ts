// The page's side of the simulation worker: starts it, sends the controls, and hands each new
// ql field to `onField` (which shows it and resolves; only then is the next field asked for).
import type { FromSim, SimSetup, ToSim } from './protocol.js';

export type SimField = Extract<FromSim, { type: 'field' }>;

export class SimClient {
  private worker: Worker;

  constructor(url: string | URL, private readonly onField: (f: SimField) => Promise<void>, private readonly onError: (message: string) => void) {
    this.worker = new Worker(url, { type: 'module' });
    this.worker.onmessage = (e: MessageEvent<FromSim>) => this.receive(e.data);
    this.worker.onerror = (e) => onError(`simulation worker: ${e.message || 'could not start'}`);
  }

  private receive(m: FromSim): void {
    if (m.type === 'error') { this.onError(m.message); return; }
    this.onField(m).catch(() => undefined).finally(() => this.send({ type: 'shown' }));
  }

  send(m: ToSim): void { this.worker.postMessage(m); }
  reset(setup: SimSetup): void { this.send({ type: 'reset', setup }); }
  run(stepsPerSecond = 0): void { this.send({ type: 'run', stepsPerSecond }); }
  pause(): void { this.send({ type: 'pause' }); }
  step(): void { this.send({ type: 'step' }); }

  dispose(): void { this.worker.terminate(); }
}
