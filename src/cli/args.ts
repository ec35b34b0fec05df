// A small command-line parser: positional arguments and --flags (with or without values).

export class UsageError extends Error {
  constructor(message: string) {
    super(message);
    this.name = 'UsageError';
  }
}

export interface ParsedArgs {
  positional: string[];
  flags: Map<string, string | true>;
}

/**
 * Parses argv against the set of flags a command accepts. `valued` flags take the next
 * argument (or `--flag=value`); `bare` flags take none. Unknown flags are usage errors.
 */
export function parseArgs(argv: readonly string[], valued: readonly string[], bare: readonly string[]): ParsedArgs {
  const positional: string[] = [];
  const flags = new Map<string, string | true>();
  for (let i = 0; i < argv.length; i++) {
    const a = argv[i];
    if (a === '--') {
      positional.push(...argv.slice(i + 1));
      break;
    }
    if (!a.startsWith('-') || a === '-' || /^-\d/.test(a)) {
      positional.push(a);
      continue;
    }
    const eq = a.indexOf('=');
    const name = eq > 0 ? a.slice(0, eq) : a;
    if (valued.includes(name)) {
      const value = eq > 0 ? a.slice(eq + 1) : argv[++i];
      if (value === undefined) throw new UsageError(`${name} needs a value`);
      if (flags.has(name)) throw new UsageError(`${name} given twice`);
      flags.set(name, value);
    } else if (bare.includes(name) && eq < 0) {
      flags.set(name, true);
    } else {
      throw new UsageError(`unknown option ${name}`);
    }
  }
  return { positional, flags };
}

export function flagString(args: ParsedArgs, name: string): string | undefined {
  const v = args.flags.get(name);
  return typeof v === 'string' ? v : undefined;
}

/** Parses "X,Y,Z" into three finite numbers. */
export function parseVec3(flag: string, s: string): [number, number, number] {
  const parts = s.split(',').map((p) => p.trim());
  const v = parts.map(Number);
  if (parts.length !== 3 || parts.some((p) => p === '') || v.some((x) => !Number.isFinite(x))) {
    throw new UsageError(`${flag} expects three finite numbers X,Y,Z, found "${s}"`);
  }
  return [v[0], v[1], v[2]];
}

export function oneOf<T extends string>(flag: string, value: string | undefined, allowed: readonly T[], fallback: T): T {
  if (value === undefined) return fallback;
  if (!(allowed as readonly string[]).includes(value)) {
    throw new UsageError(`${flag} must be one of ${allowed.join('|')}, found "${value}"`);
  }
  return value as T;
}
