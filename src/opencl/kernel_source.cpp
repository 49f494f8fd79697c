#include "furrow/opencl/kernel_source.hpp"

#include <cstdlib>
#include <fstream>
#include <set>
#include <sstream>

#include "furrow/error.hpp"

namespace furrow::opencl {
namespace detail {
struct EmbeddedKernel {
  const char* name;
  const unsigned char* data;
  std::size_t size;
};
extern const EmbeddedKernel g_embedded_kernels[];
}  // namespace detail

namespace {

std::string raw_source(const std::string& name) {
  if (const char* dir = std::getenv("FURROW_KERNEL_DIR"); dir && *dir) {
    const std::string path = std::string(dir) + "/" + name;
    std::ifstream in(path, std::ios::binary);
    if (!in)
      throw InputError("opencl::kernel_source(): FURROW_KERNEL_DIR is set but " + path +
                       " cannot be read; expected the kernel file there (unset the variable to "
                       "use the embedded kernels)");
    std::ostringstream text;
    text << in.rdbuf();
    return text.str();
  }
  for (const auto* k = detail::g_embedded_kernels; k->name; ++k)
    if (name == k->name) return std::string(reinterpret_cast<const char*>(k->data), k->size);
  throw InternalError("opencl::kernel_source(): no embedded kernel named \"" + name +
                      "\"; is it listed in FURROW_KERNELS in CMakeLists.txt?");
}

void expand(const std::string& name, std::set<std::string>& included, std::string& out) {
  if (!included.insert(name).second) return;
  std::istringstream in(raw_source(name));
  std::string line;
  while (std::getline(in, line)) {
    const auto pos = line.find("#include \"");
    if (pos != std::string::npos && line.find_first_not_of(" \t") == pos) {
      const auto end = line.find('"', pos + 10);
      expand(line.substr(pos + 10, end - pos - 10), included, out);
      continue;
    }
    out += line;
    out += '\n';
  }
}

}  // namespace

std::string kernel_source(const std::string& name) {
  std::set<std::string> included;
  std::string out;
  expand(name, included, out);
  return out;
}

std::vector<std::string> embedded_kernel_names() {
  std::vector<std::string> names;
  for (const auto* k = detail::g_embedded_kernels; k->name; ++k) names.emplace_back(k->name);
  return names;
}

}  // namespace furrow::opencl
