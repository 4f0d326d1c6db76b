// parseSceneJson() (the simulator's scene description) on arbitrary text.
#include <cstdint>
#include <string>

#include "pcl_spinrec/simulation/scene_description.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  pcl_spinrec::SceneDescription scene;
  std::string why;
  const bool ok = pcl_spinrec::parseSceneJson(text, "/nonexistent-fuzz-dir", scene, &why);
  if (!ok && why.empty()) __builtin_trap();
  return 0;
}
