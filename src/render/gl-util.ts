// Thin WebGL2 helpers: compile/link with readable errors, a cache of uniform locations, and the
// full-screen shaders' ray uniforms.
import type { Rays } from './camera.js';

export class GLError extends Error {
  constructor(message: string) {
    super(message);
    this.name = 'GLError';
  }
}

function compile(gl: WebGL2RenderingContext, type: number, source: string): WebGLShader {
  const shader = gl.createShader(type);
  if (!shader) throw new GLError('createShader failed (context lost?)');
  gl.shaderSource(shader, source);
  gl.compileShader(shader);
  if (!gl.getShaderParameter(shader, gl.COMPILE_STATUS) && !gl.isContextLost()) {
    const log = gl.getShaderInfoLog(shader);
    gl.deleteShader(shader);
    throw new GLError(`shader compile failed: ${log}`);
  }
  return shader;
}

export interface Program {
  program: WebGLProgram;
  /** Uniform locations by name (null when the compiler removed an unused one). */
  uniform(name: string): WebGLUniformLocation | null;
}

/** The ray uniforms of the full-screen shaders (uEye, uForward, uRight, uUp, uTanHalf, uViewport). */
export function setRayUniforms(gl: WebGL2RenderingContext, p: Program, r: Rays, width: number, height: number): void {
  gl.uniform3fv(p.uniform('uEye'), r.eye);
  gl.uniform3fv(p.uniform('uForward'), r.forward);
  gl.uniform3fv(p.uniform('uRight'), r.right);
  gl.uniform3fv(p.uniform('uUp'), r.up);
  gl.uniform1f(p.uniform('uTanHalf'), r.tanHalf);
  gl.uniform2f(p.uniform('uViewport'), width, height);
}

export function createProgram(gl: WebGL2RenderingContext, vs: string, fs: string): Program {
  const program = gl.createProgram();
  if (!program) throw new GLError('createProgram failed (context lost?)');
  const v = compile(gl, gl.VERTEX_SHADER, vs), f = compile(gl, gl.FRAGMENT_SHADER, fs);
  gl.attachShader(program, v);
  gl.attachShader(program, f);
  gl.linkProgram(program);
  gl.deleteShader(v);
  gl.deleteShader(f);
  if (!gl.getProgramParameter(program, gl.LINK_STATUS) && !gl.isContextLost()) {
    throw new GLError(`program link failed: ${gl.getProgramInfoLog(program)}`);
  }
  const cache = new Map<string, WebGLUniformLocation | null>();
  return {
    program,
    uniform(name) {
      if (!cache.has(name)) cache.set(name, gl.getUniformLocation(program, name));
      return cache.get(name)!;
    },
  };
}
