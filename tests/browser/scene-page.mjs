// Helpers of tests/browser/scene.test.mjs: a page of the modules' origin with one canvas, and a
// function that draws a list of frames with VolumeRenderer (the field whole) or SceneRenderer
// (an atlas and its placements) in it and reads each frame's pixels back (RGBA, rows bottom-up).
// One renderer draws all the frames of a call, so the scene's impostors carry from frame to
// frame as in the page.

/** Opens a blank page of `base` (the dist/ server) holding a W x H canvas. */
export async function scenePage(b, base, W, H) {
  const page = await b.page(W, H);
  await page.route('**/favicon.ico', (route) => route.fulfill({ status: 204, body: '' }));
  await page.goto(base + 'public/samples/index.json'); // any page of the modules' origin
  await page.setContent(`<canvas id="view" width="${W}" height="${H}"></canvas>`);
  return page;
}

/**
 * Draws `frames` ({ camera, params, inject? }) in the page. spec: { kind: 'single', dims, texels,
 * flashT? } or { kind: 'scene', dims, atlas: { dims, tiles, texels, flashT?, turns?, clouds? }, placements, up?, options? }
 * (flashT: the flashes' T, setVolume's and the atlas's). Texels and flashT are
 * plain arrays of half-float bits. inject (scene only, before the frame): 'swap' exchanges the
 * right and up axes of every kept impostor, 'offset:DX,DY,DZ' moves every impostor's quad (and
 * its instance's centre, so that it is not captured again) by that world vector: test-only
 * faults, to show that the impostor check catches them. Returns per frame { data, stats }.
 */
export async function drawFrames(page, spec, frames) {
  return page.evaluate(async ([spec, frames]) => {
    const canvas = document.getElementById('view');
    const gl = canvas.getContext('webgl2', { antialias: false, preserveDrawingBuffer: true, alpha: false });
    const W = canvas.width, H = canvas.height;
    let renderer, scene = false;
    if (spec.kind === 'single') {
      const { VolumeRenderer } = await import('/render/renderer.js');
      renderer = new VolumeRenderer(gl);
      renderer.setVolume(spec.dims, Uint16Array.from(spec.texels), spec.spacing, spec.flashT ? Uint16Array.from(spec.flashT) : undefined);
    } else {
      const { SceneRenderer } = await import('/render/scene-renderer.js');
      renderer = new SceneRenderer(gl);
      scene = true;
      Object.assign(renderer.options, spec.options ?? {});
      const a = spec.atlas;
      renderer.setScene({ dims: a.dims, tiles: a.tiles, texels: Uint16Array.from(a.texels), ...(a.flashT ? { flashT: Uint16Array.from(a.flashT) } : {}),
        ...(a.turns ? { turns: a.turns, clouds: a.clouds } : {}) }, spec.dims, spec.spacing, spec.placements, spec.up ?? 'z');
    }
    const out = [];
    for (const f of frames) {
      if (f.inject) {
        // Reaches into SceneRenderer's kept impostor views (private fields, test-only).
        const views = renderer.views, instances = renderer.instances;
        if (!Array.isArray(views) || !Array.isArray(instances)) throw new Error('inject: SceneRenderer has no views/instances arrays');
        views.forEach((v, i) => {
          if (!v) return;
          if (f.inject === 'swap') views[i] = { ...v, right: v.up, up: v.right };
          else if (f.inject.startsWith('offset:')) {
            const d = f.inject.slice(7).split(',').map(Number);
            const c = v.centre.map((x, a) => x + d[a]);
            views[i] = { ...v, centre: c };
            instances[i].centre = [...c];
          }
        });
      }
      renderer.draw(f.camera, f.params, W, H);
      const px = new Uint8Array(W * H * 4);
      gl.readPixels(0, 0, W, H, gl.RGBA, gl.UNSIGNED_BYTE, px);
      out.push({ data: Array.from(px), stats: scene ? { ...renderer.stats } : null });
    }
    const err = gl.getError();
    renderer.dispose?.();
    if (err) throw new Error(`GL error 0x${err.toString(16)}`);
    return out;
  }, [spec, frames]);
}

/** Pixel (column, row from the top) that world point p falls on, for the shaders' camera: the
 * fov spans the width, the height gets tan(fov / 2) H / W. */
export function project(camera, p, W, H) {
  const sub = (a, b) => a.map((v, i) => v - b[i]), dot = (a, b) => a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
  const cross = (a, b) => [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]];
  const unit = (a) => { const l = Math.hypot(...a); return a.map((v) => v / l); };
  const f = unit(sub(camera.target, camera.eye)), r = unit(cross(f, camera.up)), v = cross(r, f);
  const d = sub(p, camera.eye), t = Math.tan((camera.fovDeg * Math.PI) / 360);
  const sx = dot(d, r) / dot(d, f), sy = dot(d, v) / dot(d, f);
  return [((sx / t + 1) / 2) * W - 0.5, ((1 - sy / (t * (H / W))) / 2) * H - 0.5];
}
