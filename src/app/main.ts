// The page: one CloudView over the whole window, the control panel, HUD, time bar, drop zone,
// error banner, and the view state mirrored in the URL fragment.
import { CloudView, type LoadInput, type LoadSelection } from '../view/cloud-view.js';
import { formatFragment, parseFragment } from '../view/state.js';
import { autoTransfer } from '../view/auto-transfer.js';
import { Panel } from './ui/panel.js';
import { formatHud } from './ui/hud.js';
import { PageSimulation, formatSimHud } from './simulate.js';
import { SimPanel, SIM_DEFAULT_SPEED } from './ui/sim-panel.js';
import { isSimSrc, parseSimSrc } from '../sim/sim-src.js';
import { el } from './ui/dom.js';
import { TimeBar } from './ui/time-bar.js';
import { checkFolderLimits, folderName, walkEntries, type EntryLike } from '../view/folder.js';
import type { FolderFile } from '../view/protocol.js';

const $ = (id: string) => document.getElementById(id)!;
const canvas = $('view') as HTMLCanvasElement;
const banner = $('banner');
const notices = $('notices');
const progress = $('progress');
const hud = $('hud');

function showError(message: string): void {
  banner.replaceChildren(el('span', { text: message }), el('button', { type: 'button', text: 'dismiss' }));
  (banner.querySelector('button') as HTMLButtonElement).onclick = () => { banner.hidden = true; };
  banner.hidden = false;
}

function notice(text: string): void {
  const n = el('div', { text });
  notices.append(n);
  setTimeout(() => n.remove(), 8000);
}

function setProgress(loaded: number, total: number | null): void {
  progress.hidden = false;
  (progress.firstElementChild as HTMLElement).style.width = total ? `${Math.min(100, (100 * loaded) / total)}%` : '50%';
}

const parsed = parseFragment(location.hash);
for (const n of parsed.notices) notice(`Link: ${n}`);
const urlHadTf = /(^|[#&])tf=/.test(location.hash);

let view: CloudView;
try {
  view = new CloudView(canvas, { state: parsed.state, controls: 'full', autoTransfer });
} catch (e) {
  showError(`cloudview cannot start: ${(e as Error).message}`);
  throw e;
}
// Test hooks: the view, the link format, and the page's own ways of opening files and folders.
(globalThis as unknown as { cloudview: unknown }).cloudview = {
  view, formatFragment, parseFragment,
  openFiles: (files: File[]) => openFiles(files),
  openFolder: (files: FolderFile[]) => openFolder(files),
};

view.addEventListener('ready', () => { document.documentElement.dataset.ready = '1'; });
view.addEventListener('busy', () => { delete document.documentElement.dataset.ready; });
view.addEventListener('error', (e) => showError((e as CustomEvent<{ message: string }>).detail.message));
// Once per file or variable, not at every step of a time series.
let toldReplaced = false;
view.addEventListener('load', () => { toldReplaced = false; });
view.addEventListener('shade', (e) => {
  const d = (e as CustomEvent<{ replaced: number }>).detail;
  if (d.replaced && !toldReplaced) notice(`${d.replaced} NaN/Inf values were replaced by 0 or 1`);
  if (d.replaced) toldReplaced = true;
});
const simulation = new PageSimulation(view, (st) => { simPanel.update(st); hud.textContent = hudText(); });
const hudText = () => formatHud(view.stats) + (simulation.status ? '\n' + formatSimHud(simulation.status) : '');
view.addEventListener('frame', () => { hud.textContent = hudText(); });
// The link named a variable or a step the file does not have: the default, and a notice.
view.addEventListener('notice', (e) => notice(`Link: ${(e as CustomEvent<{ message: string }>).detail.message}`));

const timeBar = new TimeBar(view, (visible) => document.body.classList.toggle('has-timebar', visible));
document.body.append(timeBar.element);

// The URL follows the view, at most every 250 ms (so that it keeps up while a time series
// plays) and always with the latest state; a dropped file cannot be linked.
let localFile: string | null = null;
let urlTimer = 0;
view.addEventListener('statechange', () => {
  if (urlTimer) return;
  urlTimer = window.setTimeout(() => {
    urlTimer = 0;
    history.replaceState(null, '', '#' + formatFragment(view.state));
  }, 250);
});
window.addEventListener('hashchange', () => {
  const p = parseFragment(location.hash, view.state);
  for (const n of p.notices) notice(`Link: ${n}`);
  if (formatFragment(p.state) !== formatFragment(view.state)) view.setState(p.state);
});

const panel = new Panel($('panel'), view, {
  samples: [{ id: 'procedural', title: 'Procedural cumulus (64^3)' }, { id: 'wdas', title: 'Disney cloud (126x86x154)' },
    { id: 'simulate', title: 'Simulate: LES (thermal cumulus, BOMEX)' }],
  openFiles: (files) => openFiles(files),
  openFolder: (files) => openFolder(files),
  openSample: (id) => (id === 'simulate' ? startSimulation('sim:thermal') : open(`sample:${id}`)),
  copyLink: () => {
    const url = location.href.split('#')[0] + '#' + formatFragment(view.state);
    navigator.clipboard?.writeText(url).catch(() => undefined);
    panel.linkNote.textContent = localFile
      ? `Copied. Note: "${localFile}" was dropped from your computer, so the link cannot load it; it opens the other settings.`
      : 'Copied the link to this view.';
  },
});

const simPanel = new SimPanel(simulation);
$('panel').prepend(simPanel.element);
simPanel.attachGround($('view'), (x, y) => view.pickGround(x, y));

/** Starts the simulation a sim:CASE link names (paused on its first field; then running). */
function startSimulation(src: string): void {
  try {
    const setup = parseSimSrc(src);
    simulation.reset(setup); // the case's own sources unless the link names some
    simulation.start(SIM_DEFAULT_SPEED);
  } catch (e) {
    showError((e as Error).message);
  }
}

async function open(src: LoadInput, keepTransfer = false, select: LoadSelection = {}): Promise<void> {
  banner.hidden = true;
  if (isSimSrc(typeof src === 'string' ? src : null)) return startSimulation(src as string);
  if (simulation.active) { simulation.stop(); simPanel.update(null); }
  try {
    await view.load(src, setProgress, keepTransfer, select);
    localFile = typeof src === 'string' ? null : Array.isArray(src) ? src[0].name : 'folder' in src ? src.folder : src.name;
  } catch {
    // The error event already showed the banner; the previous cloud stays on screen.
  } finally {
    progress.hidden = true;
  }
}

/** One file, or several: a time series in name order (the worker checks they fit together);
 * a raw file alone asks for its dims. */
async function openFiles(files: File[]): Promise<void> {
  if (files.length === 0) return;
  if (files.length === 1) return openFile(files[0]);
  // foo.raw with foo.json (its sidecar: dims, type, byte order, spacing, levels) is one file.
  return open(files);
}

async function openFolder(files: FolderFile[]): Promise<void> {
  try {
    checkFolderLimits(files);
  } catch (e) {
    showError((e as Error).message);
    return;
  }
  return open({ folder: folderName(files), files });
}

async function openFile(file: File): Promise<void> {
  if (/\.raw$/i.test(file.name)) {
    const answer = await askRawDims(file.name);
    if (!answer) return;
    open({ bytes: new Uint8Array(await file.arrayBuffer()), name: file.name, ...answer });
  } else {
    open(file);
  }
}

function askRawDims(name: string): Promise<{ dims: [number, number, number]; type: string } | null> {
  const dims = el('input', { type: 'text', value: '64,64,64', 'aria-label': 'dims' });
  const type = el('select', {}, el('option', { value: 'float32', text: 'float32' }), el('option', { value: 'uint8', text: 'uint8' }), el('option', { value: 'uint16', text: 'uint16' }));
  const ok = el('button', { type: 'submit', text: 'Open' });
  const cancel = el('button', { type: 'button', text: 'Cancel' });
  const form = el('form', { method: 'dialog' }, el('p', { text: `${name} is raw: give its size (x fastest) and value type.` }),
    el('label', {}, 'dims NX,NY,NZ ', dims), el('label', {}, ' type ', type), el('p', {}, ok, cancel));
  const dialog = el('dialog', {}, form);
  document.body.append(dialog);
  return new Promise((resolve) => {
    cancel.onclick = () => { dialog.close(); dialog.remove(); resolve(null); };
    form.onsubmit = (e) => {
      e.preventDefault();
      const d = dims.value.split(/[,x ]+/).map(Number);
      dialog.close();
      dialog.remove();
      if (d.length !== 3 || d.some((x) => !Number.isInteger(x) || x < 1)) {
        showError(`${name}: dims must be three positive integers NX,NY,NZ, found "${dims.value}"`);
        resolve(null);
      } else resolve({ dims: d as [number, number, number], type: type.value });
    };
    dialog.showModal();
  });
}

// Drop anywhere on the page.
const drop = $('drop');
let dragDepth = 0;
window.addEventListener('dragenter', (e) => { e.preventDefault(); dragDepth++; drop.hidden = false; });
window.addEventListener('dragleave', () => { if (--dragDepth <= 0) { dragDepth = 0; drop.hidden = true; } });
window.addEventListener('dragover', (e) => e.preventDefault());
window.addEventListener('drop', (e) => {
  e.preventDefault();
  dragDepth = 0;
  drop.hidden = true;
  const dt = e.dataTransfer;
  if (!dt) return;
  // Entries and files must be taken now: the DataTransfer empties when the event ends.
  const files = [...dt.files];
  const entries = [...dt.items].filter((i) => i.kind === 'file')
    .map((i) => (i.webkitGetAsEntry?.() ?? null) as EntryLike | null).filter((x): x is EntryLike => x !== null);
  if (entries.some((x) => x.isDirectory)) {
    walkEntries(entries).then((list) => {
      if (list.length === 0) showError(`${entries[0].name}: the dropped folder holds no files`);
      else openFolder(list);
    }, (err: unknown) => showError((err as Error).message));
  } else {
    openFiles(files);
  }
});

// Open what the link names: the bundled sample by default, and also for a link made from a
// dropped file (src=dropped, which parseFragment has already noted).
// What the link set stays (a sample's or file's own up axis, framing and exaggeration give way
// to the link's); a file opened later resets them.
const linkHas = (key: string) => new RegExp(`(^|[#&])${key}=`).test(location.hash);
open(parsed.state.src ?? 'sample:procedural', urlHadTf, { variable: parsed.state.variable, time: parsed.state.time,
  keep: { camera: linkHas('camera'), up: linkHas('up'), zscale: linkHas('zscale'), light: linkHas('light') || linkHas('sun') } });
