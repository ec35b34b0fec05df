// Builds DOM with text only: user data (file names, URL values, error messages) always goes in
// textContent, never innerHTML.

type Attrs = Record<string, string | number | boolean | undefined>;

export function el<K extends keyof HTMLElementTagNameMap>(tag: K, attrs: Attrs = {},
  ...children: (Node | string | null | undefined)[]): HTMLElementTagNameMap[K] {
  const e = document.createElement(tag);
  for (const [k, v] of Object.entries(attrs)) {
    if (v === undefined || v === false) continue;
    if (k === 'text') e.textContent = String(v);
    else e.setAttribute(k, v === true ? '' : String(v));
  }
  for (const c of children) if (c !== null && c !== undefined) e.append(typeof c === 'string' ? document.createTextNode(c) : c);
  return e;
}

export function labelled(text: string, control: HTMLElement): HTMLLabelElement {
  return el('label', {}, el('span', { text }), control);
}

export function select(options: readonly (readonly [string, string])[], value: string): HTMLSelectElement {
  const s = el('select');
  for (const [v, t] of options) s.append(el('option', { value: v, text: t }));
  s.value = value;
  return s;
}
