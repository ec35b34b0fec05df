// GLSL ES 3.00 for the ray-slicer. The math is the CPU reference's (wasm/render.c): the same
// camera rays, sample positions t_m = (m + j) * ds from the eye, opacity correction, front-to-
// back compositing and early termination, so that the two images can be compared (PSNR).

import { TONEMAP_GLSL } from './tonemap.js';
import { MEDIUM_MAX_OCTAVES, MEDIUM_MIN_R2 } from '../core/cloudview.js';

export const VERTEX_SHADER = `#version 300 es
// A full-screen triangle; the fragment shader builds each pixel's ray itself.
void main() {
  vec2 p = vec2(float((gl_VertexID << 1) & 2), float(gl_VertexID & 2));
  gl_Position = vec4(p * 2.0 - 1.0, 0.0, 1.0);
}`;

export const MAX_STEPS = 4096;

/** Both paths' ray: the CPU reference's camera convention, and the span [t0, t1] of the ray
 * inside the non-empty sub-box (the slab method; t0 >= 0 so the camera may be inside). */
const RAY_SETUP = `  vec2 s = (2.0 * gl_FragCoord.xy / uViewport - 1.0) * vec2(uTanHalf, uTanHalf * uViewport.y / uViewport.x);
  vec3 dir = normalize(uForward + s.x * uRight + s.y * uUp);
  vec3 safe = mix(dir, vec3(1e-12), equal(dir, vec3(0.0)));
  vec3 inv = 1.0 / safe;
  vec3 ta = (uSkipMin - uEye) * inv, tb = (uSkipMax - uEye) * inv;
  vec3 tlo = min(ta, tb), thi = max(ta, tb);
  float t0 = max(max(tlo.x, tlo.y), max(tlo.z, 0.0));
  float t1 = min(min(thi.x, thi.y), thi.z);`;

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
uniform float uStep;            // ds = box diagonal / slices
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

void main() {
${RAY_SETUP}
  vec3 C = vec3(0.0);
  float A = 0.0;
  if (t1 >= t0) {
    float j = uJitter >= 0.0 ? uJitter : hash(gl_FragCoord.xy);
    float m0 = max(0.0, ceil(t0 / uStep - j));
    // One voxel along dir is 1 / |dir / h| long (h for cubic voxels), as cv_chord in the core.
    float expo = uStep * length(dir * uInvVoxel) / length(dir);
    vec3 toTex = 0.5 / uBoxHalf;
    for (int i = 0; i < ${MAX_STEPS}; i++) {
      float t = (m0 + float(i) + j) * uStep;
      if (t > t1 || A >= 0.995) break;
      vec3 tc = (uEye + t * dir) * toTex + 0.5;
      vec2 v = textureLod(uVolume, tc, uLod).rg;
      float a = v.r >= 1.0 ? 1.0 : 1.0 - pow(1.0 - v.r, expo);
      C += (1.0 - A) * a * v.g * uLightColor;
      A += (1.0 - A) * a;
    }
  }
  outColor = vec4(C + (1.0 - A) * uBackground, 1.0);
}`;

// --- physically based radiance ---------------------------------------------------------------
export const MAX_OCTAVES = MEDIUM_MAX_OCTAVES;
const MIN_R2_GLSL = MEDIUM_MIN_R2.toExponential(); // "1e-4", a GLSL float literal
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
uniform float uStep;
uniform float uJitter;
uniform float uLod;
uniform vec3 uLightColor;       // light colour times intensity
uniform vec3 uBackground;       // background radiance (linear)
// The page's sky (opt-in, DrawParams.sky): behind the cloud a horizon-to-zenith gradient, and
// below the box's bottom a Lambertian ground lit by the light and the sky (no cloud shadows).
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
out vec4 outColor;
${TONEMAP_GLSL}

float hash(vec2 p) {
  return fract(52.9829189 * fract(dot(p, vec2(0.06711056, 0.00583715))));
}

// x^y for x in [0, 1], y >= 0, with x^0 = 1 also for x = 0 (GLSL's pow leaves that undefined).
float pow01(float x, float y) {
  return y == 0.0 ? 1.0 : (x > 0.0 ? pow(x, y) : 0.0);
}

// What a ray sees behind the cloud: the background, or the sky and the ground.
vec3 behind(vec3 dir) {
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
    return uGround * (E + 3.14159265 * uAmbient) * uLightColor;
  }
  return mix(uSkyHorizon, uSkyZenith, sqrt(clamp(up, 0.0, 1.0)));
}

void main() {
${RAY_SETUP}
  float C = 0.0;
  float Tv = 1.0;
  if (t1 >= t0 && uSigmaT > 0.0) {
    float j = uJitter >= 0.0 ? uJitter : hash(gl_FragCoord.xy);
    float m0 = max(0.0, ceil(t0 / uStep - j));
    vec3 toTex = 0.5 / uBoxHalf;
    // A sun's phase angle is the same all along the ray.
    float cosSun = -dot(uLight, dir);
    for (int i = 0; i < ${MAX_STEPS}; i++) {
      float t = (m0 + float(i) + j) * uStep;
      if (t > t1) break;
      vec3 x = uEye + t * dir;
      vec2 v = textureLod(uVolume, x * toTex + 0.5, uLod).rg;
      if (uSplitT) v.g = textureLod(uLightT, x * toTex + 0.5, uLod).r;
      float rho = clamp(v.r, 0.0, 1.0);
      if (!(rho > 0.0)) continue;
      float keep = exp(-uSigmaT * rho * uStep);
      float T = clamp(v.g, 0.0, 1.0);
      float E = uPower, c = cosSun;
      if (uPointLight) {
        vec3 r = x - uLight;
        float r2 = dot(r, r), len = sqrt(r2);
        E = uPower / max(r2, ${MIN_R2_GLSL});
        c = len > 0.0 ? -dot(r, dir) / len : 0.0;
      }
      float P = 0.0;
      for (int k = 0; k < ${MAX_OCTAVES}; k++) {
        if (k >= uOctaves) break;
        float q = uOctK2[k] - uOctK3[k] * c;
        P += uOctW[k] * pow01(T, uOctE[k]) * (uOctK1[k] / (q * sqrt(q)));
      }
      float Ms = 0.0;
      if (uMsVolume) {
        float beam = pow01(T, uBeamExp) - T;
        if (beam > 0.0) {
          float qb = uBeamK2 - uBeamK3 * c;
          P += beam * (uBeamK1 / (qb * sqrt(qb)));
        }
        vec4 M = textureLod(uMs, x * toTex + 0.5, uLod);
        Ms = uPower * max(0.0, M.r - dot(M.gba, dir));
      }
      C += Tv * (1.0 - keep) * uAlbedo * (E * P + Ms + uAmbient * pow01(T, uAmbientExp));
      Tv *= keep;
      if (Tv < 0.005) break;
    }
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
