// GLSL ES 3.00 for the ray-slicer. The math is the CPU reference's (wasm/render.c): the same
// camera rays, sample positions t_m = (m + j) * ds from the eye, opacity correction, front-to-
// back compositing and early termination, so that the two images can be compared (PSNR).

export const VERTEX_SHADER = `#version 300 es
// A full-screen triangle; the fragment shader builds each pixel's ray itself.
void main() {
  vec2 p = vec2(float((gl_VertexID << 1) & 2), float(gl_VertexID & 2));
  gl_Position = vec4(p * 2.0 - 1.0, 0.0, 1.0);
}`;

export const MAX_STEPS = 4096;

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
uniform float uVoxel;           // h, the voxel size the stored opacity refers to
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
  vec2 s = (2.0 * gl_FragCoord.xy / uViewport - 1.0) * vec2(uTanHalf, uTanHalf * uViewport.y / uViewport.x);
  vec3 dir = normalize(uForward + s.x * uRight + s.y * uUp);
  vec3 safe = mix(dir, vec3(1e-12), equal(dir, vec3(0.0)));
  vec3 inv = 1.0 / safe;
  vec3 ta = (uSkipMin - uEye) * inv, tb = (uSkipMax - uEye) * inv;
  vec3 tlo = min(ta, tb), thi = max(ta, tb);
  float t0 = max(max(tlo.x, tlo.y), max(tlo.z, 0.0));
  float t1 = min(min(thi.x, thi.y), thi.z);
  vec3 C = vec3(0.0);
  float A = 0.0;
  if (t1 >= t0) {
    float j = uJitter >= 0.0 ? uJitter : hash(gl_FragCoord.xy);
    float m0 = max(0.0, ceil(t0 / uStep - j));
    float expo = uStep / uVoxel;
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
