// Links the installed library and runs a real op: the quaternion gain on the default device.
#include <cstdio>

#include "furrow/opencl/runtime.hpp"
#include "furrow/ops/quaternion_ops.hpp"

int main() {
  furrow::opencl::Runtime rt(furrow::opencl::RuntimeOptions{"cpu", "off"});
  furrow::map::Map q(3, 2, 4);
  for (std::size_t i = 0; i < q.texel_count(); ++i) {
    q.set(4 * i + 0, 0.6f);
    q.set(4 * i + 3, 0.8f);
  }
  const auto out = furrow::ops::gain(rt, q, 0.0f);  // gain 0: the identity everywhere
  for (std::size_t i = 0; i < out.texel_count(); ++i)
    if (out.get(4 * i + 3) < 0.9999f) return 1;
  std::printf("consumer: furrow linked and ran on %s\n", rt.info().name.c_str());
  return 0;
}
