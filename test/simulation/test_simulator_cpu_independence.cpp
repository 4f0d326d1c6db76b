// The simulated scan is the same on every x86-64 CPU (issue 23): Embree's intersection kernels
// are fixed (SSE4.2) instead of picked by the CPU, so capping the ISA as an older CPU would
// (PCL_SPINREC_EMBREE_MAX_ISA) changes nothing. Before the kernels were fixed, this machine's
// AVX-512 kernels and the SSE4.2 ones gave scan vertices up to 5e-7 m apart.
#include <gtest/gtest.h>

#include <cstdlib>
#include <string>

#include "pcl_spinrec/simulation/simulated_scene.h"

namespace pcl_spinrec {
namespace {

SimulatedScene simulateWithCap(const char* cap) {
  if (cap)
    setenv("PCL_SPINREC_EMBREE_MAX_ISA", cap, 1);
  else
    unsetenv("PCL_SPINREC_EMBREE_MAX_ISA");
  SimulationOptions options;
  options.resolution_factor = 0.5;
  SimulatedScene scene;
  std::string why;
  EXPECT_TRUE(simulatePreset("case1", options, scene, &why)) << why;
  unsetenv("PCL_SPINREC_EMBREE_MAX_ISA");
  return scene;
}

TEST(SimulatorCpuIndependence, EveryEmbreeIsaCapGivesTheSameScan) {
  const SimulatedScene reference = simulateWithCap(nullptr);
  ASSERT_GT(reference.scan_mesh.numVertices(), 1000u);
  for (const char* cap : {"sse2", "sse4.2", "avx", "avx2", "avx512"}) {
    const SimulatedScene s = simulateWithCap(cap);
    ASSERT_EQ(s.scan_mesh.numVertices(), reference.scan_mesh.numVertices()) << cap;
    ASSERT_EQ(s.scan_mesh.numTriangles(), reference.scan_mesh.numTriangles()) << cap;
    std::size_t differ = 0;
    for (std::size_t i = 0; i < s.scan_mesh.numVertices(); ++i)
      differ += s.scan_mesh.vertices()[i] != reference.scan_mesh.vertices()[i];
    EXPECT_EQ(differ, 0u) << "vertices that differ with the ISA capped at " << cap;
    EXPECT_TRUE(s.scan_mesh.triangles() == reference.scan_mesh.triangles()) << cap;
  }
}

}  // namespace
}  // namespace pcl_spinrec
