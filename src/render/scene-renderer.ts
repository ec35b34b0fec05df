// A scene of many clouds drawn in one pass (SCENE_FRAGMENT_SHADER): the clouds of a shaded field
// in one atlas texture (src/scene/atlas.ts), in one or more copies (src/scene/placement.ts),
// each instance's level of detail chosen per frame (src/scene/lod.ts), and far instances drawn
// from impostors: images of the cloud on a camera-facing quad, captured with the same shader and
// captured again when the view has turned by more than impostorDeg or the light has changed.
// The physical path only (density and T in the texture).
import { createProgram, setRayUniforms, type Program } from './gl-util.js';
import { VERTEX_SHADER } from './shaders.js';
import { SCENE_FRAGMENT_SHADER } from './scene-shaders.js';
import { uploadVolume, type VolumeTexture } from './volume-texture.js';
import { cameraRays, type Camera, type Vec3 } from './camera.js';
import { hazeLayer, setFlashUniforms, setMediumUniforms, setSkyUniforms, upAxisIndex, type SkyParams } from './physical-uniforms.js';
import { uploadRGBA16F } from './volume-texture.js';
import type { Flash } from '../scene/flashes.js';
import { fullMedium, type Light, type Medium, type Spacing } from '../core/scene.js';
import { voxelSizes, boxHalf } from '../core/voxel-size.js';
import { EXPOSURE_DEFAULT, toneMap } from './tonemap.js';
import type { Atlas } from '../scene/atlas.js';
import { boxBlock, findOccluders, instanceTable, sceneInstances, TABLE_TEXELS, type Instance, type InstanceDraw } from '../scene/instances.js';
import type { Placement } from '../scene/placement.js';
import { binTiles, TILE_FLOATS } from '../scene/tiles.js';
import { GROUND_MAP_RES, groundRect, type GroundRect } from '../scene/ground-map.js';
import { chooseDraws, impostorBasis, impostorStale, IMPOSTOR_DEFAULTS, type ImpostorOptions, type ImpostorView } from '../scene/lod.js';

export interface SceneDrawParams {
  slices: number;
  jitter: number;
  lightColor: Vec3;
  lightIntensity: number;
  /** Background radiance (linear), seen where there is no sky. */
  background: Vec3;
  medium: Medium;
  exposure?: number;
  sky?: SkyParams;
  /** Far clouds as impostors (default on where the context can render half floats). */
  impostors?: boolean;
  /** The half-resolution level for instances whose voxels are under half a pixel (default on). */
  lod?: boolean;
  /** Point lights besides medium.light, lit through the atlas's flashT. */
  flashes?: readonly Flash[];
  /** With the sky: light shafts in a haze from the ground to the lowest cloud's base (vertical optical depth). */
  haze?: number;
}

/** The uniform buffer binding point of the instances' boxes. */
const BOXES_BINDING = 0;

/** Texels per side of an impostor's image. */
export const IMPOSTOR_RES = 128;

export interface SceneStats {
  instances: number;
  impostors: number;
  /** Impostors captured during the last frame. */
  captured: number;
  /** Impostors wanted but left for later frames (over maxCapturesPerFrame; marched this frame):
   * the view draws again until none are, and is not ready before. */
  deferred: number;
  atlas: [number, number, number];
  /** Shadings in the atlas: the field's, and one per turn of the copies (Atlas.turns). */
  shadings: number;
  textureBytes: number;
}

export class SceneRenderer {
  private program: Program;
  private vao: WebGLVertexArrayObject | null;
  private atlasTex: VolumeTexture | null = null;
  private flashTex: { texture: WebGLTexture; dims: [number, number, number] } | null = null;
  private table: WebGLTexture | null = null;
  private boxes: WebGLBuffer | null = null;
  private tiles: WebGLTexture | null = null;
  /** The ground's shadow map, its rectangle, and the light and instances it was drawn for. */
  private groundMap: { texture: WebGLTexture; fbo: WebGLFramebuffer } | null = null;
  private groundMapRect: GroundRect | null = null;
  private groundMapKey = '';
  private instancesVersion = 0;
  private atlas: Atlas | null = null;
  private dims: [number, number, number] = [1, 1, 1];
  private spacing: Spacing | undefined;
  private instances: Instance[] = [];
  private occluders: number[][] = [];
  private occludersKey = '';
  private impostorKey = '';
  /** Impostor images: one layer per instance that has one, and what each was captured from. */
  private impostorTex: WebGLTexture | null = null;
  private impostorLayers = 0;
  private fbo: WebGLFramebuffer | null = null;
  private views: (ImpostorView | null)[] = [];
  private freeLayers: number[] = [];
  private readonly canImpostors: boolean;
  options: ImpostorOptions = { ...IMPOSTOR_DEFAULTS };
  stats: SceneStats = { instances: 0, impostors: 0, captured: 0, deferred: 0, atlas: [0, 0, 0], shadings: 0, textureBytes: 0 };

  constructor(private gl: WebGL2RenderingContext) {
    this.program = createProgram(gl, VERTEX_SHADER, SCENE_FRAGMENT_SHADER);
    // Once: setting a block's binding changes the program (ANGLE rebuilds its pipeline), so
    // doing it per frame cost SwiftShader ~0.5 s a frame.
    gl.uniformBlockBinding(this.program.program, gl.getUniformBlockIndex(this.program.program, 'Boxes'), BOXES_BINDING);
    this.vao = gl.createVertexArray();
    this.canImpostors = gl.getExtension('EXT_color_buffer_float') !== null;
  }

  /** The largest 3D texture side this context allows (the atlas's limit). */
  get maxTextureSide(): number {
    return this.gl.getParameter(this.gl.MAX_3D_TEXTURE_SIZE) as number;
  }

  /** Uploads an atlas of the field's clouds (dims, spacing: the field's) and places its copies
   * (up: the axis they turn about). */
  setScene(atlas: Atlas, dims: [number, number, number], spacing: Spacing | undefined, placements: readonly Placement[], up: 'y' | 'z' = 'z'): void {
    this.atlas = atlas;
    this.dims = dims;
    this.spacing = spacing;
    this.atlasTex = uploadVolume(this.gl, this.atlasTex, atlas.dims, atlas.texels);
    if (atlas.flashT) this.flashTex = uploadRGBA16F(this.gl, this.flashTex, atlas.dims, atlas.flashT);
    this.setPlacements(placements, up);
  }

  /** New placements of the same atlas (no upload). */
  setPlacements(placements: readonly Placement[], up: 'y' | 'z' = 'z'): void {
    if (!this.atlas) return;
    this.instances = sceneInstances(this.atlas, this.dims, this.spacing, placements, up);
    this.instancesVersion++;
    this.occludersKey = '';
    this.resetImpostors();
  }

  get instanceList(): readonly Instance[] {
    return this.instances;
  }

  private occludersFor(light: Light): number[][] {
    const key = JSON.stringify(light);
    if (key !== this.occludersKey) {
      this.occluders = findOccluders(this.instances, light);
      this.occludersKey = key;
    }
    return this.occluders;
  }

  /** Impostors hold the radiance of the medium and lights they were captured with (not the
   * light's colour or the exposure, applied after): any change of those makes them stale. */
  private checkImpostors(m: ReturnType<typeof fullMedium>, flashes: readonly Flash[] | undefined): void {
    const key = JSON.stringify([m, flashes ?? [], this.instancesVersion]);
    if (key !== this.impostorKey) {
      this.impostorKey = key;
      this.resetImpostors();
    }
  }

  draw(camera: Camera, params: SceneDrawParams, width: number, height: number): void {
    const gl = this.gl;
    const m = fullMedium(params.medium);
    const exposure = params.exposure ?? EXPOSURE_DEFAULT;
    if (!this.atlas || !this.atlasTex || !this.instances.length) {
      const c = params.background.map((v) => toneMap(v, exposure));
      gl.bindFramebuffer(gl.FRAMEBUFFER, null);
      gl.viewport(0, 0, width, height);
      gl.clearColor(c[0], c[1], c[2], 1);
      gl.clear(gl.COLOR_BUFFER_BIT);
      return;
    }
    const occluders = this.occludersFor(m.light);
    this.checkImpostors(m, params.flashes);
    const useImpostors = (params.impostors ?? true) && this.canImpostors;
    const wanted = chooseDraws(this.instances, camera, width, useImpostors ? this.options : null,
      Math.max(...voxelSizes(this.dims, this.spacing)), params.lod === false ? 1 : this.atlasTex.levels);
    const draws: InstanceDraw[] = wanted.map((w) => ({ stepScale: w.stepScale, level: w.level, impostor: null }));
    // Layers: released by the instances marched this frame, enough for those that want one.
    wanted.forEach((w, i) => { if (!w.impostor) this.release(i); });
    this.ensureImpostorLayers(wanted.filter((w) => w.impostor).length);
    // Capture the stale impostors (at most maxCapturesPerFrame; the rest are marched this frame).
    const toCapture: number[] = [];
    let deferred = 0;
    wanted.forEach((w, i) => {
      if (!w.impostor) return;
      let v = this.views[i];
      if (!v || impostorStale(v, this.instances[i], camera, this.options)) {
        if (toCapture.length >= this.options.maxCapturesPerFrame) { deferred++; return; }
        v = { ...impostorBasis(this.instances[i], camera.eye, camera.up), layer: v?.layer ?? this.freeLayers.pop()! };
        this.views[i] = v;
        toCapture.push(i);
      }
      draws[i].impostor = v;
    });
    const common = (p: Program) => this.setCommon(p, params, m, exposure);
    if (toCapture.length) {
      // Captures read the table without impostors.
      const plain = draws.map((d) => ({ stepScale: d.stepScale, level: d.level, impostor: null }));
      this.uploadTable(instanceTable(this.instances, this.atlas, this.dims, this.spacing, occluders, plain), plain);
      for (const i of toCapture) this.capture(i, this.views[i]!, params, common);
    }
    const layers = draws.filter((d) => d.impostor).length;
    const captured = toCapture.length;
    this.uploadTable(instanceTable(this.instances, this.atlas, this.dims, this.spacing, occluders, draws), draws);
    // The ground's shadow map also lights the haze (light shafts) with the ground off.
    const groundMap = params.sky && (params.sky.groundAlbedo || (params.haze ?? 0) > 0) ? this.updateGroundMap(params, m, common) : false;
    const grid = binTiles(this.instances, camera, width, height);
    this.uploadTiles(grid.data);
    const p = this.program;
    gl.bindFramebuffer(gl.FRAMEBUFFER, null);
    gl.viewport(0, 0, width, height);
    gl.useProgram(p.program);
    common(p);
    setRayUniforms(gl, p, cameraRays(camera), width, height);
    gl.uniform1i(p.uniform('uCapture'), 0);
    gl.uniform1i(p.uniform('uFirst'), 0);
    gl.uniform1i(p.uniform('uCount'), this.instances.length);
    gl.uniform1i(p.uniform('uUseTiles'), 1);
    gl.uniform1i(p.uniform('uTileColumns'), grid.columns);
    this.setGroundMapUniforms(p, groundMap);
    this.fullScreen();
    gl.uniform1i(p.uniform('uUseTiles'), 0);
    this.stats = { instances: this.instances.length, impostors: layers, captured, deferred, atlas: [...this.atlas.dims], shadings: this.atlas.turns?.length ?? 1,
      textureBytes: this.atlasTex.bytes + this.impostorLayers * IMPOSTOR_RES * IMPOSTOR_RES * 8 };
  }

  /** Draws instance i alone into impostor layer `layer`, from the camera's eye toward its centre. */
  private capture(i: number, view: ImpostorView, params: SceneDrawParams, common: (p: Program) => void): void {
    const gl = this.gl, p = this.program;
    this.fbo ??= gl.createFramebuffer();
    gl.bindFramebuffer(gl.FRAMEBUFFER, this.fbo);
    gl.framebufferTextureLayer(gl.FRAMEBUFFER, gl.COLOR_ATTACHMENT0, this.impostorTex, 0, view.layer);
    gl.viewport(0, 0, IMPOSTOR_RES, IMPOSTOR_RES);
    gl.useProgram(p.program);
    common(p);
    // Not sampling the images while drawing into one of them (a feedback loop WebGL refuses).
    gl.activeTexture(gl.TEXTURE3);
    gl.bindTexture(gl.TEXTURE_2D_ARRAY, null);
    gl.activeTexture(gl.TEXTURE0);
    const dist = Math.hypot(view.centre[0] - view.eye[0], view.centre[1] - view.eye[1], view.centre[2] - view.eye[2]);
    // The quad spans the bounding sphere's radius on each side of the centre.
    setRayUniforms(gl, p, { eye: view.eye, forward: view.normal, right: view.right, up: view.up, tanHalf: view.radius / dist }, IMPOSTOR_RES, IMPOSTOR_RES);
    gl.uniform1i(p.uniform('uCapture'), 1);
    gl.uniform1i(p.uniform('uFirst'), i);
    gl.uniform1i(p.uniform('uCount'), 1);
    // A fixed sample offset: the image is magnified and filtered, per-pixel noise would show.
    gl.uniform1f(p.uniform('uJitter'), params.jitter >= 0 ? params.jitter : 0.5);
    this.fullScreen();
    gl.bindFramebuffer(gl.FRAMEBUFFER, null);
  }

  private setCommon(p: Program, params: SceneDrawParams, m: ReturnType<typeof fullMedium>, exposure: number): void {
    const gl = this.gl;
    gl.useProgram(p.program);
    const ms = m.ms === 'volume' && this.atlasTex!.ms ? this.atlasTex!.ms : null;
    gl.activeTexture(gl.TEXTURE0);
    gl.bindTexture(gl.TEXTURE_3D, this.atlasTex!.texture);
    gl.uniform1i(p.uniform('uAtlas'), 0);
    gl.activeTexture(gl.TEXTURE1);
    gl.bindTexture(gl.TEXTURE_3D, ms);
    gl.uniform1i(p.uniform('uAtlasMs'), 1);
    gl.activeTexture(gl.TEXTURE2);
    gl.bindTexture(gl.TEXTURE_2D, this.table);
    gl.uniform1i(p.uniform('uTable'), 2);
    gl.activeTexture(gl.TEXTURE3);
    gl.bindTexture(gl.TEXTURE_2D_ARRAY, this.impostorTex);
    gl.uniform1i(p.uniform('uImpostors'), 3);
    // Every sampler its own unit, bound or not: two sampler types on one unit fail the draw.
    gl.uniform1i(p.uniform('uTiles'), 4);
    gl.uniform1i(p.uniform('uGroundMap'), 5);
    gl.activeTexture(gl.TEXTURE0);
    const a = this.atlas!.dims;
    gl.uniform3f(p.uniform('uAtlasInv'), 1 / a[0], 1 / a[1], 1 / a[2]);
    const h = voxelSizes(this.dims, this.spacing);
    const half = boxHalf(this.dims, this.spacing);
    gl.uniform1f(p.uniform('uStep'), 2 * Math.hypot(half[0], half[1], half[2]) / Math.max(1, params.slices));
    gl.uniform3f(p.uniform('uInvVoxel'), 1 / h[0], 1 / h[1], 1 / h[2]);
    gl.uniform1f(p.uniform('uJitter'), params.jitter);
    gl.uniform3fv(p.uniform('uLightColor'), params.lightColor.map((c) => c * params.lightIntensity));
    gl.uniform3fv(p.uniform('uBackground'), params.background);
    setMediumUniforms(gl, p, m, exposure, ms !== null);
    const flashes = this.atlas!.flashT && this.flashTex ? params.flashes : undefined;
    setFlashUniforms(gl, p, flashes, !!flashes);
    gl.activeTexture(gl.TEXTURE6);
    gl.bindTexture(gl.TEXTURE_3D, flashes ? this.flashTex!.texture : null);
    gl.uniform1i(p.uniform('uAtlasFlash'), 6);
    gl.activeTexture(gl.TEXTURE0);
    // The ground: the bottom of the field's box along the up axis.
    const axis = params.sky ? upAxisIndex(params.sky.up) : 2;
    // The haze fills the air under the clouds: from the ground to the base of the lowest cloud
    // of some size (a quarter of the largest's radius: a wisp near the ground does not count).
    const big = Math.max(...this.instances.map((inst) => inst.radius));
    const base = Math.min(...this.instances.filter((inst) => inst.radius >= big / 4).map((inst) => inst.min[axis]));
    setSkyUniforms(gl, p, params.sky, -half[axis], hazeLayer(params.haze ?? 0, half, axis, base));
  }

  /** Draws the ground's shadow map when the light or the instances changed; false: none (no
   * light reaches the ground, or the context cannot render to half floats). */
  private updateGroundMap(params: SceneDrawParams, m: ReturnType<typeof fullMedium>, common: (p: Program) => void): boolean {
    if (!this.canImpostors || !params.sky) return false;
    const axis = upAxisIndex(params.sky.up);
    const level = -boxHalf(this.dims, this.spacing)[axis];
    const key = JSON.stringify([m.light, this.instancesVersion, axis, level]);
    if (key === this.groundMapKey) return this.groundMapRect !== null;
    this.groundMapKey = key;
    this.groundMapRect = groundRect(this.instances, m.light, axis, level);
    if (!this.groundMapRect) return false;
    const gl = this.gl, p = this.program;
    if (!this.groundMap) {
      const texture = gl.createTexture()!, fbo = gl.createFramebuffer()!;
      gl.bindTexture(gl.TEXTURE_2D, texture);
      gl.texStorage2D(gl.TEXTURE_2D, 1, gl.R16F, GROUND_MAP_RES, GROUND_MAP_RES);
      gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_MIN_FILTER, gl.LINEAR);
      gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_MAG_FILTER, gl.LINEAR);
      gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_WRAP_S, gl.CLAMP_TO_EDGE);
      gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_WRAP_T, gl.CLAMP_TO_EDGE);
      gl.bindFramebuffer(gl.FRAMEBUFFER, fbo);
      gl.framebufferTexture2D(gl.FRAMEBUFFER, gl.COLOR_ATTACHMENT0, gl.TEXTURE_2D, texture, 0);
      this.groundMap = { texture, fbo };
    }
    gl.bindFramebuffer(gl.FRAMEBUFFER, this.groundMap.fbo);
    gl.viewport(0, 0, GROUND_MAP_RES, GROUND_MAP_RES);
    gl.useProgram(p.program);
    common(p);
    // Not reading the map while drawing it.
    gl.activeTexture(gl.TEXTURE5);
    gl.bindTexture(gl.TEXTURE_2D, null);
    gl.activeTexture(gl.TEXTURE0);
    gl.uniform1i(p.uniform('uGroundPass'), 1);
    gl.uniform1i(p.uniform('uHasGroundMap'), 0);
    gl.uniform2f(p.uniform('uViewport'), GROUND_MAP_RES, GROUND_MAP_RES);
    gl.uniform3fv(p.uniform('uGroundOrigin'), this.groundMapRect.origin);
    gl.uniform3fv(p.uniform('uGroundU'), this.groundMapRect.u);
    gl.uniform3fv(p.uniform('uGroundV'), this.groundMapRect.v);
    gl.uniform1i(p.uniform('uFirst'), 0);
    gl.uniform1i(p.uniform('uCount'), this.instances.length);
    this.fullScreen();
    gl.uniform1i(p.uniform('uGroundPass'), 0);
    gl.bindFramebuffer(gl.FRAMEBUFFER, null);
    return true;
  }

  private setGroundMapUniforms(p: Program, on: boolean): void {
    const gl = this.gl;
    gl.uniform1i(p.uniform('uHasGroundMap'), on ? 1 : 0);
    if (!on || !this.groundMap || !this.groundMapRect) return;
    gl.activeTexture(gl.TEXTURE5);
    gl.bindTexture(gl.TEXTURE_2D, this.groundMap.texture);
    gl.activeTexture(gl.TEXTURE0);
    gl.uniform3fv(p.uniform('uGroundOrigin'), this.groundMapRect.origin);
    gl.uniform3fv(p.uniform('uGroundU'), this.groundMapRect.u);
    gl.uniform3fv(p.uniform('uGroundV'), this.groundMapRect.v);
  }

  private uploadTiles(data: Float32Array): void {
    const gl = this.gl;
    this.tiles ??= gl.createTexture();
    gl.activeTexture(gl.TEXTURE4);
    gl.bindTexture(gl.TEXTURE_2D, this.tiles);
    gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_MIN_FILTER, gl.NEAREST);
    gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_MAG_FILTER, gl.NEAREST);
    gl.pixelStorei(gl.UNPACK_ALIGNMENT, 4);
    gl.texImage2D(gl.TEXTURE_2D, 0, gl.RGBA32F, TILE_FLOATS / 4, data.length / TILE_FLOATS, 0, gl.RGBA, gl.FLOAT, data);
    gl.activeTexture(gl.TEXTURE0);
  }

  private uploadTable(data: Float32Array, draws: readonly InstanceDraw[]): void {
    const gl = this.gl;
    this.boxes ??= gl.createBuffer();
    gl.bindBuffer(gl.UNIFORM_BUFFER, this.boxes);
    gl.bufferData(gl.UNIFORM_BUFFER, boxBlock(this.instances, draws), gl.DYNAMIC_DRAW);
    gl.bindBufferBase(gl.UNIFORM_BUFFER, BOXES_BINDING, this.boxes);
    this.table ??= gl.createTexture();
    gl.activeTexture(gl.TEXTURE2);
    gl.bindTexture(gl.TEXTURE_2D, this.table);
    gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_MIN_FILTER, gl.NEAREST);
    gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_MAG_FILTER, gl.NEAREST);
    gl.pixelStorei(gl.UNPACK_ALIGNMENT, 4);
    gl.texImage2D(gl.TEXTURE_2D, 0, gl.RGBA32F, TABLE_TEXELS, data.length / (4 * TABLE_TEXELS), 0, gl.RGBA, gl.FLOAT, data);
    gl.activeTexture(gl.TEXTURE0);
  }

  /** Makes room for n impostor images; a larger texture starts every impostor afresh. */
  private ensureImpostorLayers(n: number): void {
    if (n === 0 || n <= this.impostorLayers) return;
    const gl = this.gl;
    if (this.impostorTex) gl.deleteTexture(this.impostorTex);
    const layers = Math.max(n, 2 * this.impostorLayers, 8);
    this.impostorTex = gl.createTexture();
    gl.bindTexture(gl.TEXTURE_2D_ARRAY, this.impostorTex);
    gl.texStorage3D(gl.TEXTURE_2D_ARRAY, 1, gl.RGBA16F, IMPOSTOR_RES, IMPOSTOR_RES, layers);
    gl.texParameteri(gl.TEXTURE_2D_ARRAY, gl.TEXTURE_MIN_FILTER, gl.LINEAR);
    gl.texParameteri(gl.TEXTURE_2D_ARRAY, gl.TEXTURE_MAG_FILTER, gl.LINEAR);
    gl.texParameteri(gl.TEXTURE_2D_ARRAY, gl.TEXTURE_WRAP_S, gl.CLAMP_TO_EDGE);
    gl.texParameteri(gl.TEXTURE_2D_ARRAY, gl.TEXTURE_WRAP_T, gl.CLAMP_TO_EDGE);
    this.impostorLayers = layers;
    this.resetImpostors();
  }

  /** Forgets every impostor image (the light or the placements changed, or the texture grew). */
  private resetImpostors(): void {
    this.views = this.instances.map(() => null);
    this.freeLayers = Array.from({ length: this.impostorLayers }, (_, l) => this.impostorLayers - 1 - l);
  }

  private release(i: number): void {
    const v = this.views[i];
    if (!v) return;
    this.freeLayers.push(v.layer);
    this.views[i] = null;
  }

  private fullScreen(): void {
    const gl = this.gl;
    gl.disable(gl.BLEND);
    gl.disable(gl.DEPTH_TEST);
    gl.bindVertexArray(this.vao);
    gl.drawArrays(gl.TRIANGLES, 0, 3);
    gl.bindVertexArray(null);
  }

  dispose(): void {
    const gl = this.gl;
    if (this.atlasTex) {
      gl.deleteTexture(this.atlasTex.texture);
      if (this.atlasTex.ms) gl.deleteTexture(this.atlasTex.ms);
    }
    if (this.table) gl.deleteTexture(this.table);
    if (this.boxes) gl.deleteBuffer(this.boxes);
    if (this.tiles) gl.deleteTexture(this.tiles);
    if (this.flashTex) gl.deleteTexture(this.flashTex.texture);
    this.flashTex = null;
    if (this.groundMap) {
      gl.deleteTexture(this.groundMap.texture);
      gl.deleteFramebuffer(this.groundMap.fbo);
    }
    this.groundMap = null;
    if (this.impostorTex) gl.deleteTexture(this.impostorTex);
    if (this.fbo) gl.deleteFramebuffer(this.fbo);
    gl.deleteProgram(this.program.program);
    gl.deleteVertexArray(this.vao);
    this.atlasTex = null;
    this.atlas = null;
  }
}
