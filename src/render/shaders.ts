// GLSL ES 3.00 for the ray-slicer. The math is the CPU reference's (wasm/render.c): the same
// camera rays, sample positions t_m = (m + j) * ds from the eye (ds: the ray's step, rayStep),
// opacity correction, front-to-back compositing and early termination, so that the two images
// can be compared (PSNR).

import { TONEMAP_GLSL } from './tonemap.js';
import { MEDIUM_MAX_OCTAVES, MEDIUM_MIN_R2, RENDER_MAX_SLICES } from '../core/scene.js';
import { MAX_FLASHES } from '../scene/flashes.js';

/** A point light's irradiance is I / max(r^2, this) (MEDIUM_MIN_R2), as a GLSL float literal. */
const MIN_R2_GLSL = MEDIUM_MIN_R2.toExponential();

export const VERTEX_SHADER = `#version 300 es
// A full-screen triangle; the fragment shader builds each pixel's ray itself.
void main() {
  vec2 p = vec2(float((gl_VertexID << 1) & 2), float(gl_VertexID & 2));
  gl_Position = vec4(p * 2.0 - 1.0, 0.0, 1.0);
}`;

/** Most samples a ray takes on its lattice (rayStep's floor), as the CPU reference. */
export const MAX_RAY_SAMPLES = RENDER_MAX_SLICES;
/** The marching loops' bound: one iteration per lattice sample (at most MAX_RAY_SAMPLES + 3
 * with the last one at t1), plus n more per optically thick step marched in n parts. Never reached: each thick step takes
 * the view's transmittance down by at least e^-(TAU_MAX / 2), so a ray stops after ~21 of them
 * (at most 21 * 65 iterations); the CPU reference has no such bound. */
export const MAX_STEPS = 8192;
/** A step of optical depth over TAU_MAX is marched in ceil(tau / TAU_MAX) parts, at most
 * MAX_SUBSTEPS (CV_RENDER_TAU_MAX, CV_RENDER_MAX_SUBSTEPS in wasm/render.c). */
export const TAU_MAX = 0.5;
export const MAX_SUBSTEPS = 64;

/** Both paths' ray: the CPU reference's camera convention, the span [t0, t1] of the ray
 * inside the non-empty sub-box (the slab method; t0 >= 0 so the camera may be inside), and b0,
 * its entry into the grid's box (where the first sample's step begins). */
const RAY_SETUP = `  vec2 s = (2.0 * gl_FragCoord.xy / uViewport - 1.0) * vec2(uTanHalf, uTanHalf * uViewport.y / uViewport.x);
  vec3 dir = normalize(uForward + s.x * uRight + s.y * uUp);
  vec3 safe = mix(dir, vec3(1e-12), equal(dir, vec3(0.0)));
  vec3 inv = 1.0 / safe;
  vec3 ta = (uSkipMin - uEye) * inv, tb = (uSkipMax - uEye) * inv;
  vec3 tlo = min(ta, tb), thi = max(ta, tb);
  float t0 = max(max(tlo.x, tlo.y), max(tlo.z, 0.0));
  float t1 = min(min(thi.x, thi.y), thi.z);
  vec3 ba = (-uBoxHalf - uEye) * inv, bb = (uBoxHalf - uEye) * inv;
  vec3 blo = min(ba, bb);
  float b0 = min(max(max(blo.x, blo.y), max(blo.z, 0.0)), t0);`;

/** The ray's step (wasm/render.c, ray_step, in float): the lattice step uStep (box diagonal /
 * slices), shortened so that no axis advances more than k = max(1, uStep / max(h)) voxels per
 * step, then at least (t1 - t0) / MAX_RAY_SAMPLES. Cubic voxels: always uStep. Flat voxels at a
 * grazing angle: exactly one thin level per step, so a thin layer's optical depth does not
 * depend on the pixel's jitter (docs/sampling.md). */
const RAY_STEP = `float rayStep(vec3 dir, float t0, float t1) {
  vec3 q3 = abs(dir) * uInvVoxel;
  float q = max(max(q3.x, q3.y), q3.z);
  float k = max(1.0, uStep * min(min(uInvVoxel.x, uInvVoxel.y), uInvVoxel.z));
  float ds = uStep;
  if (q > 0.0 && k < uStep * q) ds = k / q;
  return max(ds, (t1 - t0) / ${MAX_RAY_SAMPLES.toFixed(1)});
}

// How many equal parts a step of optical depth tau is marched in (wasm/render.c, substeps):
// 1 up to TAU_MAX, else ceil(tau / TAU_MAX), at most MAX_SUBSTEPS.
int substeps(float tau) {
  return tau > ${TAU_MAX.toFixed(4)} ? int(min(ceil(tau / ${TAU_MAX.toFixed(4)}), ${MAX_SUBSTEPS.toFixed(1)})) : 1;
}`;

/** Both paths' march (wasm/render.c, march_ray): the loop's head, which picks the iteration's
 * sample t and the step w it stands for (see the thesis shader's comment); the body follows. */
const SAMPLE_LOOP_HEAD = `    float i = 0.0, tc = 0.0, w = ds, h = ds;
    int k = 0, n = 1;
    bool last = false;
    for (int it = 0; it < ${MAX_STEPS}; it++) {
      float t;
      if (k == 0) {
        if (last) break;
        float tl = (m0 + i + j) * ds;
        if (tl > t1) {
          last = true;
          t = t1;
          w = t1 - max(tl - ds, b0);
          if (!(w > 0.0)) break;
        } else {
          t = tl;
          w = max(0.0, min(ds, tl - b0));
        }
      } else {
        t = tc - w + float(k) * h;
      }
`;

export const FRAGMENT_SHADER = `#version 300 es
precision highp float;
precision highp sampler3D;

uniform sampler3D uVolume;      // R: density (opacity per voxel length), G: light fraction
uniform vec3 uEye;
uniform vec3 uForward;
uniform vec3 uRight;
uniform vec3 uUp;
uniform float uTanHalf;         // tan(horizontal fov / 2)
uniform vec2 uViewport;         // width, height in pixels
uniform vec3 uBoxHalf;          // half extents of the grid's box (world units)
uniform vec3 uSkipMin;          // the non-empty sub-box: rays only march inside it
uniform vec3 uSkipMax;
uniform float uStep;            // the lattice step: box diagonal / slices (rayStep)
uniform vec3 uInvVoxel;         // 1 / h per axis: the stored opacity is per voxel traversed
uniform float uJitter;          // fixed offset j in [0, 1), or < 0 for a per-pixel hash
uniform float uLod;             // texture level: 0 full, 1 half resolution
uniform vec3 uLightColor;       // light colour times intensity
uniform vec3 uBackground;
out vec4 outColor;

float hash(vec2 p) {
  // Interleaved gradient noise (Jimenez 2014): cheap, stable per pixel.
  return fract(52.9829189 * fract(dot(p, vec2(0.06711056, 0.00583715))));
}

${RAY_STEP}

void main() {
${RAY_SETUP}
  vec3 C = vec3(0.0);
  float A = 0.0;
  if (t1 >= t0) {
    float j = uJitter >= 0.0 ? uJitter : hash(gl_FragCoord.xy);
    float ds = rayStep(dir, t0, t1);
    float m0 = max(0.0, ceil(t0 / ds - j));
    // One voxel along dir is 1 / |dir / h| long (h for cubic voxels), as cv_chord in the core;
    // a step h has the opacity exponent h / chord.
    float invChord = length(dir * uInvVoxel) / length(dir);
    vec3 toTex = 0.5 / uBoxHalf;
    // One sample per iteration (wasm/render.c, march_ray): lattice sample i at tl = (m0 + i + j) ds
    // for the step (tl - ds, tl] of the ray in the box (w = min(ds, tl - b0)), then a last one at
    // t1 for (t_last, t1]; or part k = 1..n of an optically thick step (tc - w, tc] (substeps), at
    // tc - w + k w / n. One loop with one texture read and one compositing per iteration (a
    // nested loop of parts added ~45% to every sample's cost in SwiftShader, this ~15%).
${SAMPLE_LOOP_HEAD}      if (A >= 0.995) break;
      vec2 v = textureLod(uVolume, (uEye + t * dir) * toTex + 0.5, uLod).rg;
      bool add = false;
      if (k == 0) {
        if (v.r > 0.0) {
          n = v.r >= 1.0 ? ${MAX_SUBSTEPS} : substeps(-w * invChord * log(1.0 - v.r));
          if (n > 1) { k = 1; tc = t; h = w / float(n); } else { add = true; h = w; }
        }
        if (k == 0) i += 1.0;
      } else {
        add = v.r > 0.0;
        k++;
        if (k > n) { k = 0; i += 1.0; }
      }
      if (add) {
        float a = v.r >= 1.0 ? 1.0 : 1.0 - pow(1.0 - v.r, h * invChord);
        C += (1.0 - A) * a * v.g * uLightColor;
        A += (1.0 - A) * a;
      }
    }
  }
  outColor = vec4(C + (1.0 - A) * uBackground, 1.0);
}`;

/** Samples per segment of the haze (light shafts) march. */
export const HAZE_SAMPLES = 16;
/** The haze's Henyey-Greenstein asymmetry: aerosols scatter forward (shafts show toward the sun). */
export const HAZE_G = 0.7;

/** What a ray sees behind the clouds (both physical shaders): the background, or the sky and the
 * ground, the ground's direct light times groundT(hit) (each shader's shadow of its clouds),
 * its sky light not; and rayEnd, the ray's far end for the haze. Needs the sky and medium
 * uniforms and groundT declared before it. */
export const BEHIND_GLSL = `vec3 behind(vec3 dir) {
  if (!uSky) return uBackground;
  float up = dot(dir, uSkyUp);
  float height = dot(uEye, uSkyUp) - uGroundLevel;
  if (uHasGround && up < 0.0 && height > 0.0) {
    // The ground: irradiance from the light (a sun's E cos; a point light's I cos / r^2 at the
    // hit point) and from the sky (pi A for a uniform sky of radiance A, the medium's ambient).
    vec3 hit = uEye + dir * (height / -up);
    float E = 0.0;
    if (uPointLight) {
      vec3 r = uLight - hit;
      float r2 = dot(r, r);
      E = uPower * max(0.0, dot(r, uSkyUp)) / (sqrt(r2) * max(r2, ${MIN_R2_GLSL}));
    } else {
      E = uPower * max(0.0, -dot(uLight, uSkyUp));
    }
    if (E > 0.0) E *= groundT(hit);
    return uGround * (E + 3.14159265 * uAmbient) * uLightColor;
  }
  return mix(uSkyHorizon, uSkyZenith, sqrt(clamp(up, 0.0, 1.0)));
}

// The ray's far end for the haze: the ground, or (looking up) far past the layer.
float rayEnd(vec3 dir) {
  float up = dot(dir, uSkyUp), h0 = dot(uEye, uSkyUp) - uGroundLevel;
  return up < -1e-6 && uHasGround && h0 > 0.0 ? h0 / -up : 1e4;
}`;

/** Light shafts: a thin haze under the clouds, from the ground up to uHazeTop (the clouds' base),
 * marched in the shader along the ray's parts outside the clouds ([0, the first cloud sample) in
 * front, [the last, the ground or the layer's top] behind). Single scattering of the main light,
 * shadowed by the clouds through shaftT(x) (the light's transmittance at x, which each shader
 * defines: one volume's groundShadow(x), the scene's ground map along the light), with
 * HG(HAZE_G), plus the sky's ambient A; extinction uHaze per world unit. Needs the sky, medium
 * and shaftT declared before it. */
export const HAZE_GLSL = `uniform float uHaze;            // the haze's extinction per world unit (0: none)
uniform float uHazeTop;         // the layer's top above the ground: the clouds' base (world units)
uniform float uHazeReach;       // how far from the eye the haze is marched (world units)

// The haze between ta and tb along dir: C += Tv alpha S, Tv *= 1 - alpha per sample.
void haze(float ta, float tb, vec3 dir, float cosSun, float j, inout float C, inout float Tv) {
  if (uHaze <= 0.0 || !uSky) return;
  // Clip to the layer (heights 0 to uHazeTop above the ground) and to uHazeReach from the eye:
  // the haze fades out there rather than at the field's sides.
  float h0 = dot(uEye, uSkyUp) - uGroundLevel, up = dot(dir, uSkyUp);
  if (abs(up) > 1e-6) {
    float tBottom = -h0 / up, tTop = (uHazeTop - h0) / up;
    ta = max(ta, min(tBottom, tTop));
    tb = min(tb, max(tBottom, tTop));
  } else if (h0 < 0.0 || h0 > uHazeTop) return;
  tb = min(tb, uHazeReach);
  if (!(tb > ta)) return;
  float dt = (tb - ta) / ${HAZE_SAMPLES}.0;
  for (int s = 0; s < ${HAZE_SAMPLES}; s++) {
    float t = ta + (float(s) + j) * dt;
    vec3 x = uEye + t * dir;
    // Thinning out over the last half of the reach (no edge where the march stops).
    float keep = exp(-uHaze * dt * (1.0 - smoothstep(0.5 * uHazeReach, uHazeReach, t)));
    float E, c;
    lightAt(x, dir, cosSun, E, c);
    float q = ${(1 + HAZE_G * HAZE_G).toFixed(4)} - ${(2 * HAZE_G).toFixed(4)} * c;
    float P = ${((1 - HAZE_G * HAZE_G) / (4 * Math.PI)).toFixed(6)} / (q * sqrt(q));
    C += Tv * (1.0 - keep) * (E * shaftT(x) * P + uAmbient);
    Tv *= keep;
  }
}`;

// --- physically based radiance ---------------------------------------------------------------
export const MAX_OCTAVES = MEDIUM_MAX_OCTAVES;

/** What both physical shaders (this one and scene-shaders.ts) scatter toward the eye per unit
 * extinction at x (wasm/cloudview.h's model): albedo (E P(T) + Ms + A T^q) for the main light,
 * P the octave sum (with ms 'volume': the first octave, the reduced beam and the volume's
 * M0 + M1 . w instead), plus each flash's I_k / r_k^2 P(T_k) (its T from TF). Needs the medium's
 * uniforms declared before it. */
export const SCATTER_GLSL = `uniform int uFlashes;            // point lights besides the main one (0..${MAX_FLASHES})
uniform vec3 uFlashPos[${MAX_FLASHES}];
uniform float uFlashPower[${MAX_FLASHES}];

// x^y for x in [0, 1], y >= 0, with x^0 = 1 also for x = 0 (GLSL's pow leaves that undefined).
float pow01(float x, float y) {
  return y == 0.0 ? 1.0 : (x > 0.0 ? pow(x, y) : 0.0);
}

// The octave sum P = sum_i b^i T^(c^i) p_HG(cos, g a^i).
float octaveSum(float T, float c) {
  float P = 0.0;
  for (int k = 0; k < ${MAX_OCTAVES}; k++) {
    if (k >= uOctaves) break;
    float q = uOctK2[k] - uOctK3[k] * c;
    P += uOctW[k] * pow01(T, uOctE[k]) * (uOctK1[k] / (q * sqrt(q)));
  }
  return P;
}

// The main light at x for a ray along dir: its irradiance E (a sun's, or a point light's
// I / max(r^2, MIN_R2)) and the cosine c of the scattering angle (a sun's: cosSun).
void lightAt(vec3 x, vec3 dir, float cosSun, out float E, out float c) {
  E = uPower;
  c = cosSun;
  if (uPointLight) {
    vec3 r = x - uLight;
    float r2 = dot(r, r), len = sqrt(r2);
    E = uPower / max(r2, ${MIN_R2_GLSL});
    c = len > 0.0 ? -dot(r, dir) / len : 0.0;
  }
}

float scatter(vec3 x, float T, vec4 M, vec4 TF, vec3 dir, float cosSun) {
  float E, c;
  lightAt(x, dir, cosSun, E, c);
  float P = octaveSum(T, c);
  float Ms = 0.0;
  if (uMsVolume) {
    float beam = pow01(T, uBeamExp) - T;
    if (beam > 0.0) {
      float qb = uBeamK2 - uBeamK3 * c;
      P += beam * (uBeamK1 / (qb * sqrt(qb)));
    }
    Ms = uPower * max(0.0, M.r - dot(M.gba, dir));
  }
  float S = E * P + Ms + uAmbient * pow01(T, uAmbientExp);
  for (int f = 0; f < ${MAX_FLASHES}; f++) {
    if (f >= uFlashes) break;
    vec3 r = x - uFlashPos[f];
    float r2 = dot(r, r), len = sqrt(r2);
    float cf = len > 0.0 ? -dot(r, dir) / len : 0.0;
    S += uFlashPower[f] / max(r2, ${MIN_R2_GLSL}) * octaveSum(TF[f], cf);
  }
  return uAlbedo * S;
}`;
// The CPU reference is cv_render_physical (wasm/render.c; model in wasm/cloudview.h): the same
// rays, sample positions, sub-box and trilinear (density, T) samples as above, then per sample
// dtau = sigma_t rho ds, alpha = 1 - exp(-dtau), S = albedo (E(x) P + A T^q) with the octave
// sum P = sum_i b^i T^(c^i) p_HG(cos, g a^i) (with ms 'volume' only i = 0, plus the forward
// beam (T^(1 - albedo g) - T) p_HG(cos, g_b) and the multiple-scattering volume's
// power max(0, M0 + M1 . w) from the second texture, w = -dir), C += Tv alpha S,
// Tv *= 1 - alpha, stop when Tv < 0.005; the linear result C * colour + Tv * background is tone-mapped as tonemap.ts does.
export const PHYSICAL_FRAGMENT_SHADER = `#version 300 es
precision highp float;
precision highp sampler3D;

uniform sampler3D uVolume;      // R: density rho in [0, 1], G: the light's transmittance T
uniform bool uSplitT;           // T from uLightT's R instead (the GPU sweep's textures, gpu-sweep.ts)
uniform sampler3D uLightT;
uniform vec3 uEye;
uniform vec3 uForward;
uniform vec3 uRight;
uniform vec3 uUp;
uniform float uTanHalf;
uniform vec2 uViewport;
uniform vec3 uBoxHalf;
uniform vec3 uSkipMin;
uniform vec3 uSkipMax;
uniform float uStep;            // the lattice step: box diagonal / slices (rayStep)
uniform vec3 uInvVoxel;         // 1 / h per axis
uniform float uJitter;
uniform float uLod;
uniform vec3 uLightColor;       // light colour times intensity
uniform vec3 uBackground;       // background radiance (linear)
// The page's sky (opt-in, DrawParams.sky): behind the cloud a horizon-to-zenith gradient, and
// below the box's bottom a Lambertian ground lit by the light (shadowed by the cloud) and the sky.
uniform bool uSky;
uniform vec3 uSkyUp;            // the up axis
uniform vec3 uSkyZenith;        // radiances (linear)
uniform vec3 uSkyHorizon;
uniform bool uHasGround;
uniform vec3 uGround;           // ground albedo / pi per channel
uniform float uGroundLevel;     // the box's bottom along the up axis (world units)
uniform bool uPointLight;       // true: uLight is the light's position; false: the direction it travels
uniform vec3 uLight;
uniform float uPower;           // sun: irradiance E; point: radiant intensity I
uniform float uSigmaT;          // extinction per unit density per world unit
uniform float uAlbedo;
uniform float uAmbient;         // sky radiance A
uniform float uAmbientExp;      // q: the sky term is A T^q
uniform int uOctaves;           // N (1 without multiple scattering)
uniform float uOctW[${MAX_OCTAVES}];       // b^i
uniform float uOctE[${MAX_OCTAVES}];       // c^i
uniform float uOctK1[${MAX_OCTAVES}];      // HG(g_i) = k1 / (k2 - k3 cos)^1.5, g_i = g a^i
uniform float uOctK2[${MAX_OCTAVES}];
uniform float uOctK3[${MAX_OCTAVES}];
uniform float uExposure;
uniform bool uMsVolume;         // ms 'volume': uMs holds the multiple-scattering volume
uniform sampler3D uMs;          // R: M0, GBA: the vector M1 (world frame)
uniform float uBeamExp;         // ms 'volume': T* = T^(1 - albedo max(g, 0)), the reduced beam
uniform float uBeamK1;          // and HG(g_b) of its forward-scattered part T* - T
uniform float uBeamK2;
uniform float uBeamK3;
uniform sampler3D uFlashT;      // the flashes' T (RGBA: flash 0, 1, 2), when uFlashes > 0
out vec4 outColor;
${TONEMAP_GLSL}

float hash(vec2 p) {
  return fract(52.9829189 * fract(dot(p, vec2(0.06711056, 0.00583715))));
}

${RAY_STEP}

${SCATTER_GLSL}

// (density, T) at world point x: trilinear, from the volume texture or the GPU sweep's two.
vec2 fetch(vec3 x, vec3 toTex) {
  vec2 v = textureLod(uVolume, x * toTex + 0.5, uLod).rg;
  if (uSplitT) v.g = textureLod(uLightT, x * toTex + 0.5, uLod).r;
  return vec2(clamp(v.r, 0.0, 1.0), clamp(v.g, 0.0, 1.0));
}

// The cloud's shadow on the ground point g (wasm/render.c, ground_shadow): the light's
// transmittance T where the ray from g toward the light enters the grid's box (slab method; the
// point clamped into the box). T at a point is the light's transmittance through everything
// between the light and that point, and below the entry the ray is outside the box, where there
// is no cloud: one fetch gives the shadow, exact to the sweep's accuracy. A ray that misses the
// box, or (point light) meets it only beyond the light, is unshadowed.
float groundShadow(vec3 g) {
  vec3 l = uPointLight ? uLight - g : -uLight; // point: the light at t = 1
  vec3 inv = 1.0 / mix(l, vec3(1e-12), equal(l, vec3(0.0)));
  vec3 ta = (-uBoxHalf - g) * inv, tb = (uBoxHalf - g) * inv;
  vec3 tlo = min(ta, tb), thi = max(ta, tb);
  float te = max(max(tlo.x, tlo.y), max(tlo.z, 0.0));
  float tx = min(min(thi.x, thi.y), thi.z);
  if (tx < te || (uPointLight && te >= 1.0)) return 1.0;
  return fetch(clamp(g + te * l, -uBoxHalf, uBoxHalf), 0.5 / uBoxHalf).y;
}

// The ground's shadow: the cloud's (groundShadow).
float groundT(vec3 hit) { return groundShadow(hit); }

${BEHIND_GLSL}

// The light's transmittance at a point of the haze (under the cloud: where the ray toward the
// light enters the box, as on the ground).
float shaftT(vec3 x) { return groundShadow(x); }

${HAZE_GLSL}

// One sample of density rho = v.x > 0 and light transmittance T = v.y at x, standing for a
// step h of the ray: C += Tv alpha S, Tv *= 1 - alpha.
void addSample(vec3 x, vec2 v, float h, vec3 dir, float cosSun, vec3 toTex, inout float C, inout float Tv) {
  float keep = exp(-uSigmaT * v.x * h);
  vec4 M = uMsVolume ? textureLod(uMs, x * toTex + 0.5, uLod) : vec4(0.0);
  vec4 TF = uFlashes > 0 ? textureLod(uFlashT, x * toTex + 0.5, 0.0) : vec4(1.0);
  C += Tv * (1.0 - keep) * scatter(x, v.y, M, TF, dir, cosSun);
  Tv *= keep;
}

void main() {
${RAY_SETUP}
  float C = 0.0;
  float Tv = 1.0;
  float jh = uJitter >= 0.0 ? uJitter : hash(gl_FragCoord.xy);
  float cosL = -dot(uLight, dir);
  bool cloud = t1 >= t0 && uSigmaT > 0.0;
  // The haze in front of the cloud (or, with no cloud on this ray, all of it).
  haze(0.0, cloud ? t0 : rayEnd(dir), dir, cosL, jh, C, Tv);
  if (cloud) {
    float j = jh;
    float ds = rayStep(dir, t0, t1);
    float m0 = max(0.0, ceil(t0 / ds - j));
    vec3 toTex = 0.5 / uBoxHalf;
    // A sun's phase angle is the same all along the ray.
    float cosSun = -dot(uLight, dir);
    // One sample per iteration, as in the thesis shader (wasm/render.c, march_ray).
${SAMPLE_LOOP_HEAD}      vec3 x = uEye + t * dir;
      vec2 v = fetch(x, toTex);
      bool add = false;
      if (k == 0) {
        if (v.x > 0.0) {
          n = substeps(uSigmaT * v.x * w);
          if (n > 1) { k = 1; tc = t; h = w / float(n); } else { add = true; h = w; }
        }
        if (k == 0) i += 1.0;
      } else {
        add = v.x > 0.0;
        k++;
        if (k > n) { k = 0; i += 1.0; }
      }
      if (add) {
        addSample(x, v, h, dir, cosSun, toTex, C, Tv);
        if (Tv < 0.005) break;
      }
    }
    // The haze behind the cloud.
    if (Tv >= 0.005) haze(t1, rayEnd(dir), dir, cosL, jh, C, Tv);
  }
  outColor = vec4(toneMap(C * uLightColor + Tv * behind(dir), uExposure), 1.0);
}`;

/** A still image (RGBA8, rows from the top) over the whole canvas, nearest texel: the path
 * tracer's progressive image, tone-mapped on the CPU (src/render/tonemap.ts). */
export const IMAGE_FRAGMENT_SHADER = `#version 300 es
precision highp float;
precision highp int;
uniform highp sampler2D uImage;
uniform vec2 uViewport;
out vec4 outColor;
void main() {
  ivec2 size = textureSize(uImage, 0);
  // Canvas pixel -> image texel; the image's first row is the top of the canvas.
  int x = min(size.x - 1, int(floor(gl_FragCoord.x * float(size.x) / uViewport.x)));
  int y = min(size.y - 1, int(floor((uViewport.y - gl_FragCoord.y) * float(size.y) / uViewport.y)));
  outColor = vec4(texelFetch(uImage, ivec2(x, y), 0).rgb, 1.0);
}`;
