// Where commands print: human-readable lines, and with --json one JSON object on the last line.

export interface Output {
  line(text: string): void;
  /** Prints the machine-readable result when enabled; commands call it last. */
  json(value: unknown, enabled: boolean): void;
}

export const consoleOutput: Output = {
  line(text) {
    process.stdout.write(text + '\n');
  },
  json(value, enabled) {
    if (enabled) process.stdout.write(JSON.stringify(value) + '\n');
  },
};
