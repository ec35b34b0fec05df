// Half resolution (thesis section 7.2): the mean of each 2x2x2 block (edge blocks average
// what they have), for shading while the light is dragged.

export function downsample2(data: Float32Array, dims: readonly [number, number, number]): { dims: [number, number, number]; data: Float32Array } {
  const [nx, ny, nz] = dims;
  const mx = Math.ceil(nx / 2), my = Math.ceil(ny / 2), mz = Math.ceil(nz / 2);
  const out = new Float32Array(mx * my * mz);
  for (let k = 0; k < mz; k++) {
    for (let j = 0; j < my; j++) {
      for (let i = 0; i < mx; i++) {
        let sum = 0, count = 0;
        for (let c = 2 * k; c < Math.min(nz, 2 * k + 2); c++) {
          for (let b = 2 * j; b < Math.min(ny, 2 * j + 2); b++) {
            for (let a = 2 * i; a < Math.min(nx, 2 * i + 2); a++) {
              sum += data[a + nx * (b + ny * c)];
              count++;
            }
          }
        }
        out[i + mx * (j + my * k)] = sum / count;
      }
    }
  }
  return { dims: [mx, my, mz], data: out };
}
