// Converts the real clouds in the shared data folder into the small files the repository ships:
//   public/samples/wdas_cloud.nrrd              Disney cloud, 1/16 resolution, quantized to uchar, gzip
//   tests/fixtures/real/rico32x37x26_lwc.nrrd   RICO LES liquid water content (g m-3), float, gzip
// No dependencies. Reads from shared/ or ../shared (next to the repository) when present and
// does nothing otherwise (the outputs are committed). Idempotent: gzip output carries no time
// stamp, and a file whose bytes would not change is not rewritten.
//   node scripts/samples/make-samples.mjs
import { existsSync, readFileSync, writeFileSync, mkdirSync } from 'node:fs';
import { join, dirname, relative } from 'node:path';
import { fileURLToPath } from 'node:url';
import { gzipSync, constants } from 'node:zlib';

const root = join(dirname(fileURLToPath(import.meta.url)), '..', '..');
const shared = [join(root, 'shared'), join(root, '..', 'shared')].find((d) => existsSync(join(d, 'data', 'real')));
if (!shared) {
  console.log('make-samples: no shared/data/real next to the repository; the committed samples stay as they are');
  process.exit(0);
}
const real = join(shared, 'data', 'real');

const SAMPLES = [
  {
    src: 'wdas_cloud/wdas_cloud_sixteenth_dense_126x86x154_f32le_xfastest',
    out: 'public/samples/wdas_cloud.nrrd',
    dims: [126, 86, 154],
    type: 'uchar',
    spacings: [1, 1, 1],
    content: 'Walt Disney Animation Studios cloud, 1/16 resolution (CC BY-SA 3.0)',
    keyValues: [['up', 'y']],
    comments: ['derivative of wdas_cloud_sixteenth.vdb: density 0..1 quantized to 8 bits, round(v*255)',
      'licence: CC BY-SA 3.0, Walt Disney Animation Studios; see LICENSE-wdas_cloud.txt'],
  },
  {
    src: 'les_at3d/rico32x37x26_lwc_32x37x26_f32le',
    out: 'tests/fixtures/real/rico32x37x26_lwc.nrrd',
    dims: [32, 37, 26],
    type: 'float',
    spacings: [20, 20, 40],
    content: 'RICO shallow cumulus LES (JPL LES via AT3D), liquid water content',
    keyValues: [['units', 'g m-3'], ['spacing units', 'm'], ['z levels', '0.44 to 1.44 km, every 0.04 km']],
    comments: ['from AT3D at3d/data/synthetic_cloud_fields/jpl_les/rico32x37x26.txt (GPL-3.0); see LICENSE-rico.txt'],
  },
];

function readF32(path, count) {
  const b = readFileSync(path);
  if (b.length !== count * 4) throw new Error(`${path}: expected ${count * 4} bytes, found ${b.length}`);
  const out = new Float32Array(count);
  const v = new DataView(b.buffer, b.byteOffset, b.length);
  for (let i = 0; i < count; i++) out[i] = v.getFloat32(4 * i, true);
  return out;
}

function payload(values, type) {
  if (type === 'uchar') {
    const u = new Uint8Array(values.length);
    for (let i = 0; i < values.length; i++) {
      const x = Math.round(values[i] * 255);
      u[i] = x > 255 ? 255 : x > 0 ? x : 0; // NaN and negatives -> 0
    }
    return u;
  }
  const b = new Uint8Array(values.length * 4);
  const v = new DataView(b.buffer);
  for (let i = 0; i < values.length; i++) v.setFloat32(4 * i, values[i], true);
  return b;
}

function nrrd(s, values) {
  const lines = ['NRRD0004', ...s.comments.map((c) => `# ${c}`), `content: ${s.content}`, `type: ${s.type}`,
    'dimension: 3', `sizes: ${s.dims.join(' ')}`, `spacings: ${s.spacings.join(' ')}`, 'endian: little',
    'encoding: gzip', ...s.keyValues.map(([k, v]) => `${k}:=${v}`), '', ''];
  const head = Buffer.from(lines.join('\n'), 'utf8');
  const body = gzipSync(payload(values, s.type), { level: 9, strategy: constants.Z_DEFAULT_STRATEGY });
  return Buffer.concat([head, body]);
}

for (const s of SAMPLES) {
  const count = s.dims[0] * s.dims[1] * s.dims[2];
  const src = join(real, `${s.src}.raw`);
  if (!existsSync(src)) {
    console.log(`make-samples: ${relative(root, src)} is absent; ${s.out} left as it is`);
    continue;
  }
  const side = JSON.parse(readFileSync(join(real, `${s.src}.json`), 'utf8'));
  if (side.dims_xyz.join() !== s.dims.join()) throw new Error(`${s.src}: sidecar dims ${side.dims_xyz} differ from ${s.dims}`);
  const bytes = nrrd(s, readF32(src, count));
  const out = join(root, s.out);
  mkdirSync(dirname(out), { recursive: true });
  const same = existsSync(out) && Buffer.compare(readFileSync(out), bytes) === 0;
  if (!same) writeFileSync(out, bytes);
  console.log(`make-samples: ${s.out} ${bytes.length} bytes${same ? ' (unchanged)' : ''}`);
}
