// The heads-up display: the frame time (median of the last second), saying which it is: the
// GPU time of the draw (a timer query) or the time from frame to frame with its fps; the last
// shading time, slices, level, grid dims and texture memory; the scene's instances when it draws
// one; with the path-traced still on, its
// samples per pixel and size.
import type { ViewStats } from '../../view/cloud-view.js';

export function formatHud(s: ViewStats): string {
  const mb = (s.textureBytes / (1024 * 1024)).toFixed(1);
  return [
    // No time in the last second: the page is idle (it draws only when something changes).
    !(s.frameMs > 0) ? `${s.frameSource === 'gpu' ? 'gpu  ' : 'frame'}    -  (idle)`
      : s.frameSource === 'gpu' ? `gpu      ${s.frameMs.toFixed(1)} ms  (draw, timer query)`
        : `frame    ${s.frameMs.toFixed(1)} ms  (${s.fps.toFixed(0)} fps)`,
    `shade    ${s.shadeMs.toFixed(1)} ms${s.shadeHalf ? ' (half res)' : ''}${s.shadeGpu ? ' (gpu sweep, queued)' : ''}`,
    `slices   ${s.slices}${s.lod ? '  (half-res texture)' : ''}`,
    `grid     ${s.dims ? s.dims.join(' x ') : '-'}`,
    `texture  ${mb} MB`,
    // The scene of clouds (docs/scene.md): instances are clouds x copies.
    ...(s.scene ? [`scene    ${s.scene.instances} instance${s.scene.instances === 1 ? '' : 's'}${s.scene.impostors ? ` (${s.scene.impostors} as impostors)` : ''}`
      + `${s.scene.shadings > 1 ? `, ${s.scene.shadings} shadings (turned copies)` : ''}`] : []),
    ...(s.pathtrace ? [`path tracer ${s.pathtrace.spp} spp${s.pathtrace.spp >= s.pathtrace.maxSpp ? ' (done)' : ''}  (${s.pathtrace.width} x ${s.pathtrace.height}, flat background)`] : []),
    ...(s.step ? [`step     ${s.step.time + 1} / ${s.step.times}${s.step.cached ? '  (shaded ahead)' : ''}`] : []),
  ].join('\n');
}
