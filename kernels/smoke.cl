// The smallest real kernel: proves that a device runs furrow's programs (tests, `furrow kernels`).
#ifndef OFFSET
#define OFFSET 0.0f
#endif

__kernel void scale_add(__global const float* a, __global const float* b, __global float* out,
                        const float scale) {
  const size_t i = get_global_id(0);
  out[i] = a[i] * scale + b[i] + OFFSET;
}
