// Scene files: any bytes either parse into a Scene that validate() accepts or rejects with a
// SceneError; anything else (another exception, a crash, a sanitizer report) is a bug.
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "programs/scene.h"
#include "programs/scene_json.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  try {
    cgprog::Scene s = cgprog::scene_from_json(std::string_view(reinterpret_cast<const char*>(data), size), "fuzz.json");
    cgprog::validate(s);
    (void)cgprog::to_json(s).dump();
  } catch (const cgprog::SceneError&) {
  }
  return 0;
}
