// The viewer's frame timer (src/view/frame-timer.ts) against a fake WebGL2 context: timer
// queries read frames later (never in the frame that issued them), a disjoint drops what is in
// flight, and requestAnimationFrame deltas without the extension (idle gaps left out).
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { join } from 'node:path';
import { root } from '../helpers.mjs';

const { FrameTimer, IDLE_GAP_MS } = await import(join(root, 'dist', 'view', 'frame-timer.js'));

/** A fake context: each query's result becomes available `lag` end() calls after it ended. */
function fakeGl({ timer = true, lag = 2 } = {}) {
  const ext = { TIME_ELAPSED_EXT: 0x88bf, GPU_DISJOINT_EXT: 0x8fbb };
  const gl = {
    QUERY_RESULT: 0x8866, QUERY_RESULT_AVAILABLE: 0x8867,
    calls: [], frame: 0, disjoint: false, nextNs: 1e6, live: new Set(), readPixels() { throw new Error('readPixels'); },
    getExtension: (name) => (timer && name === 'EXT_disjoint_timer_query_webgl2' ? ext : null),
    createQuery() { const q = { ns: 0, ended: -1 }; gl.live.add(q); return q; },
    deleteQuery(q) { gl.live.delete(q); },
    beginQuery(target, q) { assert.equal(target, ext.TIME_ELAPSED_EXT); gl.calls.push('begin'); q.ns = gl.nextNs; gl.active = q; },
    endQuery(target) { assert.equal(target, ext.TIME_ELAPSED_EXT); gl.calls.push('end'); gl.active.ended = gl.frame; gl.active = null; },
    getParameter(p) { assert.equal(p, ext.GPU_DISJOINT_EXT); const d = gl.disjoint; gl.disjoint = false; return d; },
    getQueryParameter(q, p) {
      assert.ok(q.ended >= 0, 'a query read before it ended');
      if (p === gl.QUERY_RESULT_AVAILABLE) return gl.frame - q.ended >= lag;
      assert.ok(gl.frame - q.ended >= lag, 'a result read before it is available');
      return q.ns;
    },
  };
  return gl;
}

test('with EXT_disjoint_timer_query_webgl2: GPU times, read frames later, median of the last second', () => {
  const gl = fakeGl();
  const t = new FrameTimer(gl);
  assert.equal(t.source, 'gpu');
  const ms = [3, 5, 4, 100, 4];
  let now = 0;
  for (let f = 0; f < ms.length; f++) {
    gl.frame = f;
    gl.nextNs = ms[f] * 1e6;
    t.begin();
    t.end(now += 16);
    // No result in the frame that issued its query: nothing at all after the first two frames.
    if (f < 2) assert.equal(t.median(now), 0);
  }
  assert.equal(t.median(now), 4, 'median of 3, 5, 4 (the later queries still in flight)');
  for (let f = ms.length; f < ms.length + 3; f++) { gl.frame = f; gl.nextNs = 4e6; t.begin(); t.end(now += 16); }
  assert.equal(t.median(now), 4);
  assert.equal(t.median(now + 2000), 0, 'samples older than a second are dropped');
  assert.deepEqual(gl.calls.slice(0, 4), ['begin', 'end', 'begin', 'end']);
  t.dispose();
  assert.equal(gl.live.size, 0, 'every query deleted');
});

test('a disjoint drops every result in flight', () => {
  const gl = fakeGl();
  const t = new FrameTimer(gl);
  let now = 0;
  for (let f = 0; f < 2; f++) { gl.frame = f; gl.nextNs = 50e6; t.begin(); t.end(now += 16); }
  gl.disjoint = true;
  for (let f = 2; f < 4; f++) { gl.frame = f; gl.nextNs = 2e6; t.begin(); t.end(now += 16); }
  // The 50 ms results were in flight at the disjoint: gone; the later ones are not ready yet.
  assert.equal(t.median(now), 0);
  for (let f = 4; f < 7; f++) { gl.frame = f; gl.nextNs = 2e6; t.begin(); t.end(now += 16); }
  assert.equal(t.median(now), 2);
});

test('without the extension: the time between requestAnimationFrame frames, idle gaps left out', () => {
  const gl = fakeGl({ timer: false });
  const t = new FrameTimer(gl);
  assert.equal(t.source, 'frame');
  t.begin(); t.end(1000);
  assert.equal(t.median(1000), 0, 'one frame has no delta');
  for (const now of [1016.7, 1033.4, 1050.1]) { t.begin(); t.end(now); }
  assert.ok(Math.abs(t.median(1050.1) - 16.7) < 1e-9);
  // The view idled (nothing to redraw): that gap is not a frame time.
  t.end(1050.1 + IDLE_GAP_MS + 500);
  assert.ok(Math.abs(t.median(1050.1 + IDLE_GAP_MS + 500) - 16.7) < 1e-9);
  assert.deepEqual(gl.calls, [], 'no query calls');
});

test('the HUD names what it shows: GPU time or frame time with fps', async () => {
  const { formatHud } = await import(join(root, 'dist', 'app', 'ui', 'hud.js'));
  const base = { shadeMs: 1, shadeHalf: false, slices: 10, lod: 0, textureBytes: 0, dims: null, step: null, pathtrace: null };
  assert.match(formatHud({ ...base, frameMs: 3.21, frameSource: 'gpu', fps: 0 }), /^gpu\s+3\.2 ms/);
  assert.match(formatHud({ ...base, frameMs: 16.7, frameSource: 'frame', fps: 60 }), /^frame\s+16\.7 ms\s+\(60 fps\)/);
  // nothing measured in the last second (an idle page): no '0.0 ms'
  assert.match(formatHud({ ...base, frameMs: 0, frameSource: 'gpu', fps: 0 }), /^gpu\s+-\s+\(idle\)/);
  assert.match(formatHud({ ...base, frameMs: 0, frameSource: 'frame', fps: 0 }), /^frame\s+-\s+\(idle\)/);
});

test('the HUD shows the scene when one is drawn: instances, impostors, shadings', async () => {
  const { formatHud } = await import(join(root, 'dist', 'app', 'ui', 'hud.js'));
  const base = { shadeMs: 1, shadeHalf: false, slices: 10, lod: 0, textureBytes: 0, dims: null, step: null, pathtrace: null, frameMs: 5, frameSource: 'gpu', fps: 0 };
  const scene = { instances: 71, impostors: 70, captured: 0, deferred: 0, atlas: [1, 1, 1], shadings: 1, textureBytes: 0 };
  assert.doesNotMatch(formatHud({ ...base, scene: null }), /scene/);
  assert.match(formatHud({ ...base, scene }), /\nscene\s+71 instances \(70 as impostors\)(\n|$)/);
  assert.match(formatHud({ ...base, scene: { ...scene, instances: 1, impostors: 0 } }), /\nscene\s+1 instance(\n|$)/);
  assert.match(formatHud({ ...base, scene: { ...scene, shadings: 3 } }), /\nscene\s+71 instances \(70 as impostors\), 3 shadings \(turned copies\)/);
});
