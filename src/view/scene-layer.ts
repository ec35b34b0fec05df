// The view's scene of clouds (src/scene, src/render/scene-renderer.ts): whether a shaded field is
// drawn as a scene, and the atlas it is drawn from. A scene when the physical path is on (not the
// GPU sweep) and the field splits into two or more clouds (clouds 'auto'; 'split' also for one)
// or copies are placed; otherwise the single-volume renderer draws it, as before.
import { SceneRenderer, type SceneDrawParams } from '../render/scene-renderer.js';
import { buildAtlas, type TurnedShadings } from '../scene/atlas.js';
import { voxelBounds } from '../formats/grid.js';
import type { Camera } from '../render/camera.js';
import type { ShadedClouds } from './protocol.js';
import type { ViewState } from './state.js';
import type { SceneStats } from '../render/scene-renderer.js';
import { IMPOSTOR_DEFAULTS, type ImpostorOptions } from '../scene/lod.js';

export interface SceneUpload {
  dims: [number, number, number];
  spacing: [number, number, number];
  texels: Uint8Array | Uint16Array;
  model: ViewState['model'];
  gpu: boolean;
  clouds?: ShadedClouds;
  flashT?: Uint16Array;
  turned?: TurnedShadings;
}

export class SceneLayer {
  private renderer: SceneRenderer | null = null;
  /** What the atlas was built from (the upload and the split), so a redraw does not rebuild it. */
  private built: { upload: SceneUpload; split: boolean } | null = null;
  private placeKey = '';
  /** True while the last upload is drawn as a scene. */
  active = false;
  /** When far clouds become impostors and are captured again (the renderer reads this object). */
  readonly impostorOptions: ImpostorOptions = { ...IMPOSTOR_DEFAULTS };

  constructor(private gl: WebGL2RenderingContext) {}

  /** Whether the shade request should label the clouds. */
  static wantsClouds(s: ViewState): boolean {
    return s.clouds !== 'whole' && s.model !== 'thesis';
  }

  /** Takes a new upload (or the same one under a new state); returns whether the scene draws it. */
  update(upload: SceneUpload | null, s: ViewState): boolean {
    const cloudCount = upload?.clouds?.list.length ?? 0;
    const half = upload && upload.texels instanceof Uint16Array;
    const split = s.clouds === 'split' || (s.clouds === 'auto' && cloudCount >= 2);
    const want = !!upload && !!half && upload.model !== 'thesis' && !upload.gpu && ((split && !!upload.clouds) || s.place.length > 0);
    this.active = want;
    if (!want || !upload) return false;
    const useSplit = split && !!upload.clouds;
    if (!this.built || this.built.upload !== upload || this.built.split !== useSplit) {
      if (!this.renderer) {
        this.renderer = new SceneRenderer(this.gl);
        this.renderer.options = this.impostorOptions;
      }
      const texels = upload.texels as Uint16Array;
      const n = upload.dims[0] * upload.dims[1] * upload.dims[2];
      const clouds = useSplit ? upload.clouds!.list : [];
      const whole = useSplit ? null : voxelBounds(texels.subarray(0, 2 * n), upload.dims, 2, 'nonzero');
      const atlas = buildAtlas(texels, upload.dims, useSplit ? clouds : whole ? [{ label: 0, bounds: whole }] : [],
        useSplit ? upload.clouds!.labels : null, this.renderer.maxTextureSide, upload.flashT, upload.turned);
      this.renderer.setScene(atlas, upload.dims, upload.spacing, s.place, s.up);
      this.built = { upload, split: useSplit };
      this.placeKey = JSON.stringify([s.place, s.up]);
    } else if (JSON.stringify([s.place, s.up]) !== this.placeKey) {
      this.renderer!.setPlacements(s.place, s.up);
      this.placeKey = JSON.stringify([s.place, s.up]);
    }
    return true;
  }


  draw(camera: Camera, params: SceneDrawParams, width: number, height: number): void {
    this.renderer?.draw(camera, params, width, height);
  }

  get stats(): SceneStats | null {
    return this.active && this.renderer ? this.renderer.stats : null;
  }

  /** Impostors the last frame left for later frames (0 when not a scene). */
  get deferredCaptures(): number {
    return this.active && this.renderer ? this.renderer.stats.deferred : 0;
  }

  get textureBytes(): number {
    return this.renderer?.stats.textureBytes ?? 0;
  }

  /** The context was lost: the textures are gone. */
  lost(): void {
    this.renderer = null;
    this.built = null;
  }

  dispose(): void {
    this.renderer?.dispose();
    this.renderer = null;
    this.built = null;
  }
}
