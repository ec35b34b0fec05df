// OrbitControls: turns pointer, touch, wheel and key input on an element into camera and light
// changes, as three.js's OrbitControls does. Drag orbits the camera about its target, the wheel
// and a two-finger pinch zoom; in 'full' mode also a right or shift drag moves the light, a
// middle or ctrl drag (and two fingers) pans, and WASDQE fly and the arrow keys look, applied
// each frame by update(). dispose() removes every listener.
import { distance, fly, look, orbit, pan, rotate, zoom, basis, cross, normalize, type Camera, type Vec3 } from '../render/camera.js';
import type { Light } from '../core/scene.js';

/** What the controls move: the view's camera and light. */
export interface ControlsTarget {
  /** The camera now (its up vector is the grid's up axis). */
  getCamera(): Camera;
  setCamera(camera: Camera): void;
  getLight(): Light;
  setLight(light: Light): void;
  /** A light drag starts or ends. */
  setDragging(on: boolean): void;
  /** A key went down: frames are wanted (each calls update()). */
  requestRedraw(): void;
}

export class OrbitControls {
  private keys = new Set<string>();
  private cleanups: (() => void)[] = [];

  /** minimal: orbit and zoom; full: also pan, fly (keys), light drag. */
  constructor(private element: HTMLElement, private target: ControlsTarget, mode: 'minimal' | 'full' = 'full') {
    const c = element;
    const full = mode === 'full';
    c.style.touchAction = 'none';
    if (!c.hasAttribute('tabindex')) c.tabIndex = 0;
    const pointers = new Map<number, { x: number; y: number }>();
    let drag: 'orbit' | 'pan' | 'light' | null = null;
    let pinch = 0;
    this.listen('contextmenu', (e) => e.preventDefault());
    this.listen('pointerdown', (e) => {
      c.setPointerCapture(e.pointerId);
      pointers.set(e.pointerId, { x: e.clientX, y: e.clientY });
      if (pointers.size === 2) {
        const [a, b] = [...pointers.values()];
        pinch = Math.hypot(a.x - b.x, a.y - b.y);
        drag = 'pan';
        return;
      }
      drag = full && (e.shiftKey || e.button === 2) ? 'light' : full && (e.button === 1 || e.ctrlKey || e.metaKey) ? 'pan' : 'orbit';
      if (drag === 'light') target.setDragging(true);
    });
    const end = (e: PointerEvent) => {
      pointers.delete(e.pointerId);
      if (drag === 'light') target.setDragging(false);
      if (pointers.size === 0) drag = null;
    };
    this.listen('pointerup', end);
    this.listen('pointercancel', end);
    this.listen('pointermove', (e) => {
      const prev = pointers.get(e.pointerId);
      if (!prev || !drag) return;
      const dx = e.clientX - prev.x, dy = e.clientY - prev.y;
      pointers.set(e.pointerId, { x: e.clientX, y: e.clientY });
      const k = 2 * Math.PI / Math.max(200, c.clientWidth);
      if (pointers.size === 2) {
        const [a, b] = [...pointers.values()];
        const d = Math.hypot(a.x - b.x, a.y - b.y);
        if (pinch > 0 && d > 0) target.setCamera(zoom(target.getCamera(), pinch / d));
        pinch = d;
        if (full) target.setCamera(this.panBy(dx / 2, dy / 2));
      } else if (drag === 'orbit') {
        target.setCamera(orbit(target.getCamera(), -dx * k, -dy * k));
      } else if (drag === 'pan') {
        target.setCamera(this.panBy(dx, dy));
      } else if (drag === 'light') {
        this.moveLight(-dx * k, -dy * k);
      }
    });
    this.listen('wheel', (e) => {
      e.preventDefault();
      target.setCamera(zoom(target.getCamera(), Math.exp(Math.sign(e.deltaY) * Math.min(0.5, Math.abs(e.deltaY) / 400))));
    }, { passive: false });
    if (full) {
      this.listen('keydown', (e) => {
        if (/^(Key[WASDQE]|Arrow(Up|Down|Left|Right))$/.test(e.code)) {
          e.preventDefault();
          this.keys.add(e.code);
          target.requestRedraw();
        }
      });
      this.listen('keyup', (e) => this.keys.delete(e.code));
      this.listen('blur', () => this.keys.clear());
    }
  }

  /** Applies the keys held (one frame's fly and look); true when some are held (more frames wanted). */
  update(): boolean {
    const k = this.keys;
    if (!k.size) return false;
    let cam = this.target.getCamera();
    const step = 0.03 * Math.max(0.2, distance(cam, cam.target));
    const f = (k.has('KeyW') ? 1 : 0) - (k.has('KeyS') ? 1 : 0);
    const r = (k.has('KeyD') ? 1 : 0) - (k.has('KeyA') ? 1 : 0);
    const u = (k.has('KeyE') ? 1 : 0) - (k.has('KeyQ') ? 1 : 0);
    if (f || r || u) cam = fly(cam, f * step, r * step, u * step);
    const yaw = (k.has('ArrowLeft') ? 1 : 0) - (k.has('ArrowRight') ? 1 : 0);
    const pitch = (k.has('ArrowUp') ? 1 : 0) - (k.has('ArrowDown') ? 1 : 0);
    if (yaw || pitch) cam = look(cam, yaw * 0.03, pitch * 0.03);
    this.target.setCamera(cam);
    return true;
  }

  dispose(): void {
    for (const c of this.cleanups) c();
    this.cleanups = [];
    this.keys.clear();
  }

  private listen<K extends keyof HTMLElementEventMap>(type: K, fn: (e: HTMLElementEventMap[K]) => void, opts?: AddEventListenerOptions): void {
    const el = this.element;
    el.addEventListener(type, fn as EventListener, opts);
    this.cleanups.push(() => el.removeEventListener(type, fn as EventListener, opts));
  }

  /** The camera moved by a drag of (dx, dy) pixels in the view plane. */
  private panBy(dxPx: number, dyPx: number): Camera {
    const cam = this.target.getCamera();
    const world = 2 * distance(cam, cam.target) * Math.tan((cam.fovDeg * Math.PI) / 360) / Math.max(1, this.element.clientWidth);
    return pan(cam, -dxPx * world, dyPx * world);
  }

  /** Moves the light on a sphere around the grid centre (the sun's direction likewise). */
  private moveLight(yaw: number, pitch: number): void {
    const cam = this.target.getCamera();
    const up = cam.up;
    const b = basis(cam);
    const light = this.target.getLight();
    let v = rotate(light.xyz, up, yaw);
    const axis = normalize(cross(up, v).some((x) => x !== 0) ? cross(v, up) : b.right);
    const pitched = rotate(v, axis, pitch);
    if (Math.abs(normalize(pitched)[0] * up[0] + normalize(pitched)[1] * up[1] + normalize(pitched)[2] * up[2]) < 0.999) v = pitched;
    this.target.setLight({ kind: light.kind, xyz: v.map((x) => Number(x.toPrecision(6))) as Vec3 });
  }
}
