// OBJ meshes: any file either loads (with tangents) or is rejected with a SceneError naming it.
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <string>

#include "programs/geometry.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const std::string path = "/tmp/cgpipe-fuzz-" + std::to_string(::getpid()) + ".obj";
  FILE* f = std::fopen(path.c_str(), "wb");
  if (!f) return 0;
  std::fwrite(data, 1, size, f);
  std::fclose(f);
  cgprog::ObjLimits limits;
  limits.max_elements = 100000;  // keep each run small; the limit check itself is what is tested
  try {
    cgprog::Mesh m = cgprog::read_obj(path, limits);
    (void)m;
  } catch (const cgprog::SceneError&) {
  }
  return 0;
}
