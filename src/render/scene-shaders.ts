// GLSL ES 3.00 for a scene of many clouds in one full-screen pass (src/render/scene-renderer.ts).
// The clouds sit in one 3D texture (the atlas, src/scene/atlas.ts); each instance (a cloud in a
// copy) is a row of the instance table (src/scene/instances.ts): an affine map from world to
// atlas voxels, its box, its tile's clamp, its occluders and, far away, its impostor.
//
// Per pixel: the ray's spans in every instance's box (at most MAX_HITS, nearest first) and the
// impostors it crosses (at most MAX_IMPOSTOR_HITS); then one march along the ray on the lattice
// t = (m + j) ds of the single-volume shader (shaders.ts), jumping over the gaps between
// spans. A sample sums the densities of every span it is in (the clouds of one field never
// share a trilinear cell, so a field split into clouds draws as the field; overlapping copies
// add up, in the right order whatever their boxes do) and takes the density-weighted mean of
// their T and multiple-scattering values; an impostor composites where the ray crosses its
// plane. The light's transmittance from other copies is looked up along the light (occluders:
// T of the occluder at the point where the ray toward the light enters its box is the light's
// transmittance through it); the ground is shadowed the same way.
import { TONEMAP_GLSL } from './tonemap.js';
import { BEHIND_GLSL, HAZE_GLSL, MAX_OCTAVES, MAX_STEPS, MAX_SUBSTEPS, TAU_MAX, MAX_RAY_SAMPLES, SCATTER_GLSL } from './shaders.js';
import { MAX_INSTANCES, MAX_OCCLUDERS } from '../scene/instances.js';
import { TILE_MAX, TILE_PX } from '../scene/tiles.js';

/** Most instance spans one ray keeps (the nearest). */
export const MAX_HITS = 8;
/** Most impostors one ray composites (the nearest). */
export const MAX_IMPOSTOR_HITS = 4;


export const SCENE_FRAGMENT_SHADER = `#version 300 es
precision highp float;
precision highp int;
precision highp sampler3D;
precision highp sampler2D;
precision highp sampler2DArray;

uniform sampler3D uAtlas;       // RG: density rho in [0, 1], the light's transmittance T
uniform sampler3D uAtlasMs;     // RGBA: M0, M1 (ms 'volume')
uniform vec3 uAtlasInv;         // 1 / the atlas's size in voxels
uniform sampler2D uTable;       // the instance table: TABLE_TEXELS RGBA32F texels per row
// The instances' world boxes (the table's texels 0 and 1) in a uniform block: every ray tests
// every box, and a block is read far faster than a texture (SwiftShader: ~3x per instance).
layout(std140) uniform Boxes {
  vec4 uBoxMin[${MAX_INSTANCES}];   // xyz | copy (group)
  vec4 uBoxMax[${MAX_INSTANCES}];   // xyz | step multiplier
};
uniform int uFirst;             // the instances drawn: rows uFirst .. uFirst + uCount - 1
uniform int uCount;
uniform sampler2DArray uImpostors; // RGBA16F: R the impostor's radiance, A its opacity
uniform bool uCapture;          // drawing an impostor: out (C, 0, 0, 1 - Tv), no sky, no impostors
// Screen tiles (src/scene/tiles.ts): the instances each TILE_PX block of pixels may see, as a
// count then indices, TILE_FLOATS floats per row of uTiles; off: every instance (uFirst, uCount).
uniform bool uUseTiles;
uniform sampler2D uTiles;
uniform int uTileColumns;
// The ground's shadow as a map over the ground (drawn by the uGroundPass pass): texel (u, v)
// of the rectangle uGroundOrigin + u uGroundU + v uGroundV holds the light's transmittance.
uniform bool uGroundPass;
uniform bool uHasGroundMap;
uniform sampler2D uGroundMap;
uniform vec3 uGroundOrigin;
uniform vec3 uGroundU;          // the rectangle's sides (world units)
uniform vec3 uGroundV;
uniform vec3 uEye;
uniform vec3 uForward;
uniform vec3 uRight;
uniform vec3 uUp;
uniform float uTanHalf;
uniform vec2 uViewport;
uniform float uStep;            // the lattice step at step multiplier 1
uniform vec3 uInvVoxel;         // 1 / h per axis (the field's world voxel)
uniform float uJitter;
uniform vec3 uLightColor;
uniform vec3 uBackground;
uniform bool uSky;
uniform vec3 uSkyUp;
uniform vec3 uSkyZenith;
uniform vec3 uSkyHorizon;
uniform bool uHasGround;
uniform vec3 uGround;
uniform float uGroundLevel;
uniform bool uPointLight;
uniform vec3 uLight;
uniform float uPower;
uniform float uSigmaT;
uniform float uAlbedo;
uniform float uAmbient;
uniform float uAmbientExp;
uniform int uOctaves;
uniform float uOctW[${MAX_OCTAVES}];
uniform float uOctE[${MAX_OCTAVES}];
uniform float uOctK1[${MAX_OCTAVES}];
uniform float uOctK2[${MAX_OCTAVES}];
uniform float uOctK3[${MAX_OCTAVES}];
uniform float uExposure;
uniform bool uMsVolume;
uniform float uBeamExp;
uniform float uBeamK1;
uniform float uBeamK2;
uniform float uBeamK3;
uniform sampler3D uAtlasFlash;  // the flashes' T in the atlas's layout (RGBA: flash 0, 1, 2)
out vec4 outColor;
${TONEMAP_GLSL}
${SCATTER_GLSL}

float hash(vec2 p) {
  return fract(52.9829189 * fract(dot(p, vec2(0.06711056, 0.00583715))));
}


vec4 row(int i, int c) { return texelFetch(uTable, ivec2(c, i), 0); }

// The span [t0, t1] of the ray o + t d inside the box [lo, hi] (t0 >= 0); empty when t1 < t0.
vec2 slab(vec3 o, vec3 d, vec3 lo, vec3 hi) {
  vec3 inv = 1.0 / mix(d, vec3(1e-12), equal(d, vec3(0.0)));
  vec3 ta = (lo - o) * inv, tb = (hi - o) * inv;
  vec3 tl = min(ta, tb), th = max(ta, tb);
  return vec2(max(max(tl.x, tl.y), max(tl.z, 0.0)), min(min(th.x, th.y), th.z));
}

// The span of the ray o + t d in instance i's world box (a bound of its placed box).
vec2 worldSpan(int i, vec3 o, vec3 d) {
  return slab(o, d, uBoxMin[i].xyz, uBoxMax[i].xyz);
}

// The span of the ray o + t d in instance i's placed box, found in atlas voxels (the map is
// affine, so t carries over; a turned copy's box is not axis-aligned in the world): the ray's
// origin a and direction ad there, and the span.
vec2 atlasSpan(int i, vec3 o, vec3 d, out vec3 a, out vec3 ad) {
  vec4 r0 = row(i, 2), r1 = row(i, 3), r2 = row(i, 4);
  a = vec3(dot(r0.xyz, o) + r0.w, dot(r1.xyz, o) + r1.w, dot(r2.xyz, o) + r2.w);
  ad = vec3(dot(r0.xyz, d), dot(r1.xyz, d), dot(r2.xyz, d));
  return slab(a, ad, row(i, 13).xyz, row(i, 14).xyz);
}

// The direction toward the light from x (a point light: up to it, at t = 1), and how far.
vec3 towardLight(vec3 x) { return uPointLight ? uLight - x : -uLight; }
float lightReach() { return uPointLight ? 1.0 : 1e30; }

// The light's transmittance through instance i from x: T of i where the ray toward the light
// enters i's box (T there is the light's transmittance through all of i between it and the
// light); 1 when the ray misses the box.
float throughInstance(int i, vec3 x, vec3 L) {
  vec2 s = worldSpan(i, x, L);
  if (s.y < s.x || s.x > lightReach()) return 1.0;
  vec3 a, ad;
  s = atlasSpan(i, x, L, a, ad);
  if (s.y < s.x || s.x > lightReach()) return 1.0;
  vec3 e = clamp(a + s.x * ad, row(i, 5).xyz, row(i, 6).xyz);
  return clamp(textureLod(uAtlas, e * uAtlasInv, 0.0).g, 0.0, 1.0);
}

// The ray's spans, nearest first, packed four floats at a time (SwiftShader indexes a few vec4
// arrays far faster than many float ones): A = atlas origin | t0, B = atlas direction | t1,
// L = clamp min | extinction multiplier, U = clamp max | step multiplier, and the occluders.
vec4 hA[${MAX_HITS}];
vec4 hB[${MAX_HITS}];
vec4 hL[${MAX_HITS}];
vec4 hU[${MAX_HITS}];
ivec4 hOcc[${MAX_HITS}];
float hLevel[${MAX_HITS}];       // the atlas level to sample (0 or 1)
int nHits = 0;
// The impostors the ray crosses, nearest first: where, and the texel it reads (uv | layer).
float pT[${MAX_IMPOSTOR_HITS}];
vec3 pUv[${MAX_IMPOSTOR_HITS}];
int nImp = 0;

void addHit(int id, vec3 o, vec3 d, vec2 s) {
  if (nHits == ${MAX_HITS} && s.x >= hA[${MAX_HITS - 1}].w) return;
  int j = min(nHits, ${MAX_HITS - 1});
  for (int q = ${MAX_HITS - 1}; q > 0; q--) {
    if (q > j) continue;
    if (hA[q - 1].w <= s.x) break;
    hA[q] = hA[q - 1]; hB[q] = hB[q - 1]; hL[q] = hL[q - 1]; hU[q] = hU[q - 1]; hOcc[q] = hOcc[q - 1]; hLevel[q] = hLevel[q - 1];
    j = q - 1;
  }
  hA[j] = vec4(o, s.x);
  hB[j] = vec4(d, s.y);
  // Level 1 samples between its own texel centres in the slot, so it never blends two clouds.
  vec4 lvl1 = row(id, 12);
  hLevel[j] = lvl1.w;
  hL[j] = vec4(row(id, 5).xyz + (lvl1.w > 0.0 ? 0.5 : 0.0), row(id, 5).w);
  hU[j] = vec4(lvl1.w > 0.0 ? lvl1.xyz : row(id, 6).xyz, uBoxMax[id].w);
  hOcc[j] = ivec4(row(id, 7));
  nHits = min(nHits + 1, ${MAX_HITS});
}

void addImpostor(float t, vec3 uv) {
  if (nImp == ${MAX_IMPOSTOR_HITS} && t >= pT[${MAX_IMPOSTOR_HITS - 1}]) return;
  int j = min(nImp, ${MAX_IMPOSTOR_HITS - 1});
  for (int q = ${MAX_IMPOSTOR_HITS - 1}; q > 0; q--) {
    if (q > j) continue;
    if (pT[q - 1] <= t) break;
    pT[q] = pT[q - 1]; pUv[q] = pUv[q - 1];
    j = q - 1;
  }
  pT[j] = t; pUv[j] = uv;
  nImp = min(nImp + 1, ${MAX_IMPOSTOR_HITS});
}

void collectOne(int id, vec3 dir) {
  vec2 s = worldSpan(id, uEye, dir);
  if (s.y < s.x) return;
  float layer = row(id, 6).w;
  if (!uCapture && layer >= 0.0) {
    // An impostor: the camera-facing quad through the cloud's centre it was captured on.
    vec4 c = row(id, 8);
    vec3 nrm = row(id, 9).xyz;
    float dn = dot(dir, nrm);
    if (dn <= 1e-6) return;
    float tp = dot(c.xyz - uEye, nrm) / dn;
    vec3 p = uEye + tp * dir - c.xyz;
    vec2 uv = vec2(dot(p, row(id, 10).xyz), dot(p, row(id, 11).xyz)) / (2.0 * c.w) + 0.5;
    if (tp > 0.0 && all(greaterThanEqual(uv, vec2(0.0))) && all(lessThanEqual(uv, vec2(1.0)))) addImpostor(tp, vec3(uv, layer));
    return;
  }
  vec3 a, ad;
  s = atlasSpan(id, uEye, dir, a, ad);
  if (s.y < s.x) return;
  addHit(id, a, ad, s);
}

void collect(vec3 dir) {
  if (uUseTiles) {
    int tile = int(gl_FragCoord.y) / ${TILE_PX} * uTileColumns + int(gl_FragCoord.x) / ${TILE_PX};
    vec4 head = texelFetch(uTiles, ivec2(0, tile), 0);
    int count = int(head.x);
    vec4 ids = head;
    for (int k = 1; k <= ${TILE_MAX}; k++) {
      if (k > count) break;
      if (k % 4 == 0) ids = texelFetch(uTiles, ivec2(k / 4, tile), 0);
      collectOne(int(ids[k % 4]), dir);
    }
    return;
  }
  for (int n = 0; n < ${MAX_INSTANCES}; n++) {
    if (n >= uCount) break;
    collectOne(uFirst + n, dir);
  }
}

// The light's transmittance to a ground point through every instance: within a copy the T of
// the first box entered (the copy's clouds were shaded together), across copies the product.
float groundShadow(vec3 g) {
  vec3 L = towardLight(g);
  float T = 1.0, copyT = 1.0, group = -1.0;
  for (int n = 0; n < ${MAX_INSTANCES}; n++) {
    if (n >= uCount) break;
    int id = uFirst + n;
    float gi = uBoxMin[id].w;
    if (gi != group) { T *= copyT; copyT = 1.0; group = gi; }
    copyT = min(copyT, throughInstance(id, g, L));
  }
  return T * copyT;
}

// The ground map's T at a ground point (1 outside its rectangle, where no shadow falls).
float groundMapT(vec3 g) {
  vec3 r = g - uGroundOrigin;
  vec2 uv = vec2(dot(r, uGroundU) / dot(uGroundU, uGroundU), dot(r, uGroundV) / dot(uGroundV, uGroundV));
  return all(greaterThanEqual(uv, vec2(0.0))) && all(lessThanEqual(uv, vec2(1.0))) ? texture(uGroundMap, uv).r : 1.0;
}

// The light's transmittance at a point x of the haze, which lies under every cloud (the layer
// ends at their base): the same clouds shadow x as shadow the ground point under x along the
// light, so the ground map gives it in one fetch (every cloud tested per haze sample would
// cost a haze march ~1000 box tests a pixel).
float shaftT(vec3 x) {
  if (!uHasGroundMap) return 1.0;
  float hx = dot(x, uSkyUp) - uGroundLevel;
  vec3 g;
  if (uPointLight) {
    float hl = dot(uLight, uSkyUp) - uGroundLevel;
    if (hl <= hx) return 1.0;
    g = uLight + (x - uLight) * (hl / (hl - hx));
  } else {
    float lu = -dot(uLight, uSkyUp);
    if (lu <= 1e-3) return 1.0;
    g = x + uLight * (hx / lu);
  }
  return groundMapT(g);
}

${HAZE_GLSL}

// The ground's shadow: the map where there is one, else every instance tested.
float groundT(vec3 hit) { return uHasGroundMap ? groundMapT(hit) : groundShadow(hit); }

${BEHIND_GLSL}

// One span's sample at t (x: the world point, L: toward the light), added to rho, T and M.
void sampleSpan(vec4 A, vec4 B, vec4 lo, vec4 hi, ivec4 occ, float level, float t, vec3 x, vec3 L, inout float rho, inout float T, inout vec4 M, inout vec4 TF) {
  vec3 a = clamp(A.xyz + t * B.xyz, lo.xyz, hi.xyz) * uAtlasInv;
  vec2 v = textureLod(uAtlas, a, level).rg;
  float r = clamp(v.x, 0.0, 1.0) * lo.w;
  if (r <= 0.0) return;
  // Other copies between x and the light dim all the light that reaches x from it: the direct
  // beam's T and the multiple-scattering volume's radiance (shaded with this copy alone) alike.
  float occT = 1.0;
  for (int o = 0; o < ${MAX_OCCLUDERS}; o++) {
    int b = occ[o];
    if (b < 0) break;
    occT *= throughInstance(b, x, L);
  }
  rho += r;
  T += r * clamp(v.y, 0.0, 1.0) * occT;
  if (uMsVolume) M += r * occT * textureLod(uAtlasMs, a, level);
  if (uFlashes > 0) TF += r * textureLod(uAtlasFlash, a, 0.0);
}

int substeps(float tau) {
  return tau > ${TAU_MAX.toFixed(4)} ? int(min(ceil(tau / ${TAU_MAX.toFixed(4)}), ${MAX_SUBSTEPS.toFixed(1)})) : 1;
}

void main() {
  if (uGroundPass) {
    vec3 g = uGroundOrigin + (gl_FragCoord.x / uViewport.x) * uGroundU + (gl_FragCoord.y / uViewport.y) * uGroundV;
    outColor = vec4(groundShadow(g), 0.0, 0.0, 1.0);
    return;
  }
  vec2 sc = (2.0 * gl_FragCoord.xy / uViewport - 1.0) * vec2(uTanHalf, uTanHalf * uViewport.y / uViewport.x);
  vec3 dir = normalize(uForward + sc.x * uRight + sc.y * uUp);
  collect(dir);
  float C = 0.0, Tv = 1.0;
  int pi = 0;
  // Light shafts: the haze in front of the first span and behind the last (not in impostors).
  float jh = uJitter >= 0.0 ? uJitter : hash(gl_FragCoord.xy);
  float cosL = -dot(uLight, dir);
  float tLast = 0.0;
  for (int k = 0; k < ${MAX_HITS}; k++) { if (k >= nHits) break; tLast = max(tLast, hB[k].w); }
  if (!uCapture) haze(0.0, nHits > 0 ? hA[0].w : rayEnd(dir), dir, cosL, jh, C, Tv);
  if (nHits > 0 && uSigmaT > 0.0) {
    float j = jh;
    // Whether any two spans overlap along this ray; if none do (the common case), the march
    // follows one span at a time from copies in plain variables (no array indexing per sample).
    float tEnd = 0.0;
    bool overlap = false;
    for (int k = 0; k < ${MAX_HITS}; k++) {
      if (k >= nHits) break;
      if (hA[k].w <= tEnd && k > 0) overlap = true;
      tEnd = max(tEnd, hB[k].w);
    }
    int cur = 0;
    vec4 cA = hA[0], cB = hB[0], cL = hL[0], cU = hU[0];
    ivec4 cO = hOcc[0];
    float cLevel = hLevel[0];
    // The single-volume shader's step (rayStep): at most about one voxel along any axis.
    vec3 q3 = abs(dir) * uInvVoxel;
    float qm = max(max(q3.x, q3.y), q3.z);
    float kv = max(1.0, uStep * min(min(uInvVoxel.x, uInvVoxel.y), uInvVoxel.z));
    float ds = uStep;
    if (qm > 0.0 && kv < uStep * qm) ds = kv / qm;
    ds = max(ds, (tEnd - hA[0].w) / ${MAX_RAY_SAMPLES.toFixed(1)});
    float cosSun = -dot(uLight, dir);
    // One sample per iteration, as the single-volume shader: the lattice sample tl, or part k of
    // n of an optically thick step (tc - w, tc], at tc - w + k w / n.
    float tl = (max(0.0, ceil(hA[0].w / ds - j)) + j) * ds;
    float tc = 0.0, w = ds, h = ds;
    int k = 0, n = 1;
    for (int it = 0; it < ${MAX_STEPS}; it++) {
      float t = k == 0 ? tl : tc - w + float(k) * h;
      if (k == 0) {
        if (t > tEnd || Tv < 0.005) break;
        for (int q = 0; q < ${MAX_IMPOSTOR_HITS}; q++) {
          if (pi >= nImp || pT[pi] > t) break;
          vec4 m = texture(uImpostors, pUv[pi]);
          C += Tv * m.r;
          Tv *= 1.0 - clamp(m.a, 0.0, 1.0);
          pi++;
        }
      }
      // The spans' sample at t: the summed density (times each span's extinction multiplier),
      // the density-weighted T and multiple-scattering values, the smallest step multiplier.
      vec3 x = uEye + t * dir;
      vec3 L = towardLight(x);
      float rho = 0.0, T = 0.0, stepScale = 1e30, next = 1e30;
      vec4 M = vec4(0.0), TF = vec4(0.0);
      if (!overlap) {
        // Past the current span: on to the next (spans are sorted by t0 and do not overlap).
        if (t > cB.w && cur + 1 < nHits) {
          cur++;
          cA = hA[cur]; cB = hB[cur]; cL = hL[cur]; cU = hU[cur]; cO = hOcc[cur]; cLevel = hLevel[cur];
        }
        if (t < cA.w) next = cA.w;
        else if (t <= cB.w) {
          stepScale = cU.w;
          sampleSpan(cA, cB, cL, cU, cO, cLevel, t, x, L, rho, T, M, TF);
        }
      } else {
        for (int e = 0; e < ${MAX_HITS}; e++) {
          if (e >= nHits) break;
          if (t < hA[e].w) { next = min(next, hA[e].w); continue; }
          if (t > hB[e].w) continue;
          stepScale = min(stepScale, hU[e].w);
          sampleSpan(hA[e], hB[e], hL[e], hU[e], hOcc[e], hLevel[e], t, x, L, rho, T, M, TF);
        }
      }
      if (rho > 0.0) { T /= rho; M /= rho; TF /= rho; }
      if (k == 0) {
        if (stepScale > 1e29) {
          // A gap between spans: on to the lattice sample at or after the next span's start.
          if (next > 1e29) break;
          tl = max(tl + ds, (ceil(next / ds - j) + j) * ds);
          continue;
        }
        w = ds * stepScale;
        if (rho > 0.0) {
          n = substeps(uSigmaT * rho * w);
          if (n > 1) { k = 1; tc = t; h = w / float(n); continue; }
        }
        h = w;
        tl = t + w;
      } else {
        k++;
        if (k > n) { k = 0; tl = tc + w; }
      }
      if (rho > 0.0) {
        float keep = exp(-uSigmaT * rho * h);
        C += Tv * (1.0 - keep) * scatter(x, T, M, TF, dir, cosSun);
        Tv *= keep;
      }
    }
  }
  // Impostors behind the last sample.
  for (int q = 0; q < ${MAX_IMPOSTOR_HITS}; q++) {
    if (pi >= nImp || Tv < 0.005) break;
    vec4 m = texture(uImpostors, pUv[pi]);
    C += Tv * m.r;
    Tv *= 1.0 - clamp(m.a, 0.0, 1.0);
    pi++;
  }
  if (!uCapture && nHits > 0 && Tv >= 0.005) haze(tLast, rayEnd(dir), dir, cosL, jh, C, Tv);
  if (uCapture) outColor = vec4(C, 0.0, 0.0, 1.0 - Tv);
  else outColor = vec4(toneMap(C * uLightColor + Tv * behind(dir), uExposure), 1.0);
}`;
