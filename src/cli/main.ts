// cloudview command line: info | shade | render | bench | simulate. Exits 0 on success, 1 on bad input
// or a failure (with a message naming the problem), 2 on a usage error.
import { UsageError } from './args.js';
import { consoleOutput, type Output } from './output.js';
import { info } from './commands/info.js';
import { shade } from './commands/shade.js';
import { bench } from './commands/bench.js';
import { render } from './commands/render.js';
import { simulate } from './commands/simulate.js';

export const USAGE = `usage:
  cloudview info FILE [--json] [--clouds [--connectivity 6|26 (26)] [--threshold T (0)]]
                  [--dims NX,NY,NZ --type float32|uint8|uint16 [--endian little|big]]
  cloudview shade FILE [--light X,Y,Z | --sun X,Y,Z|auto] [--model thesis|thesis-physical|physical|exact]
                  [--order quick|radix|slab (thesis models)] [--sigma-t S (30)] [--step H (0.25, exact)]
                  [--field intensity|transmittance] [-o OUT.nrrd] [--json] [--dims ... --type ...]
                  (render's radiance flags are accepted and echoed)
  cloudview render FILE [--light X,Y,Z | --sun X,Y,Z|auto] --camera EX,EY,EZ -o OUT.png|OUT.pfm
                  [--target X,Y,Z (0,0,0)] [--up X,Y,Z (0,0,1)] [--fov DEG (50)] [--size WxH (512x512)]
                  [--slices N (100)] [--jitter J (0.5)] [--color R,G,B (1,1,1)] [--intensity X (1)]
                  [--background R,G,B (0,0,0)] [--no-quantize] [--model thesis|physical|exact]
                  [--order quick|radix|slab (thesis)] [--json] [--dims ... --type ...]
                  physical|exact (linear radiance; .png tone-mapped 1 - exp(-exposure L), sRGB):
                  [--irradiance E (3, --sun) | --intensity I (7500, --light)] [--sigma-t S (30)]
                  [--albedo A (0.99999)] [--g G (0.85)] [--ms 0|1|volume (volume)] [--octaves N (4)] [--ambient A (0.15)]
                  [--ambient-occlusion Q (0.5)] [--exposure X (1)]
                  --model pathtrace (the unbiased path tracer; physical's flags but --ms, --octaves,
                  --ambient-occlusion, --slices, --jitter, --no-quantize): [--spp N (64)] [--seed S (1)]
                  [--max-depth D (0: unlimited; 1: single scattering)]
  cloudview bench [--quick] [--suite all|orders|models] [--sizes 32,64,128,256] [--repeats N] [--out DIR]
                  [--no-native] [--no-real]
  cloudview bench --suite pathtrace [--quick]   (every model against the path tracer on the real clouds; minutes)
  cloudview simulate [--case thermal|bomex|bubble|dry (thermal)] [--size NX,NY,NZ (case's)] (--steps N | --hours H)
                  [--every K | --every-s SECONDS (600 bomex, 60 thermal)] [--seed S (1)] -o PREFIX [--json]
                  (the core's LES: ql in kg/kg as PREFIX-NNNN.nrrd, statistics in PREFIX.json)

  every command that reads a file: [--var NAME | --var A+B+C (summed)] [--time T (0-based)]
  shade, render: [--vertical-exaggeration F (1, stretches z)] [--cubic (ignore the file's spacing)]

FILE is NRRD, Mitsuba .vol, NetCDF-3, NetCDF-4/HDF5 (WRF, xarray), OpenVDB .vdb, NanoVDB .nvdb,
AT3D/SHDOM LES text (.txt), raw with --dims and --type (or a .json sidecar beside it), a directory
holding a Zarr v2/v3 store, or an http(s):// URL of one.
--light is a point light in world units (the grid's longest side spans [-1, 1]); --sun points toward the sun.
Without either (or --sun auto): the sun at the file's place and --time (WRF, CF NetCDF), else 45 degrees high
from the south-west.
Voxels keep the file's spacing (true proportions); uneven vertical levels are resampled to even ones.`;

type Command = (argv: readonly string[], out: Output) => Promise<number>;
const COMMANDS: Record<string, Command> = { info, shade, render, bench, simulate };

export async function main(argv: readonly string[], out: Output = consoleOutput): Promise<number> {
  const [name, ...rest] = argv;
  if (!name || name === '--help' || name === '-h' || name === 'help') {
    out.line(USAGE);
    return name ? 0 : 2;
  }
  const command = COMMANDS[name];
  try {
    if (!command) throw new UsageError(`unknown command "${name}"`);
    return await command(rest, out);
  } catch (e) {
    const err = e as Error;
    if (err instanceof UsageError) {
      process.stderr.write(`cloudview ${name}: ${err.message}\n${USAGE}\n`);
      return 2;
    }
    process.stderr.write(`cloudview ${name}: ${err.message ?? String(e)}\n`);
    if (process.env.CLOUDVIEW_DEBUG) process.stderr.write(`${err.stack}\n`);
    return 1;
  }
}
