// SpinImageMRR (paper §3.1, §4.4) through its PCL interface on arbitrary small clouds: coincident
// and non-finite points, zero/NaN/non-unit normals, arbitrary keypoint indices (out-of-range
// ones included), a search surface different from the input, and hostile parameters. The
// output type (byte 0) fixes the descriptor size: MRR256 (W 16), MRR64 (W 8), Image153 (PCL).
#include <pcl/point_types.h>

#include <cstdint>
#include <vector>

#include "fuzz_pcl_util.h"
#include "pcl_spinrec/features/spin_image_mrr.h"
#include "pcl_spinrec/point_types.h"

namespace {

using Cloud = pcl::PointCloud<pcl::PointNormal>;
using Normals = pcl::PointCloud<pcl::Normal>;

void makeCloud(FuzzedDataProvider& in, int count, Cloud& points, Normals& normals) {
  for (int i = 0; i < count; ++i) {
    pcl::PointNormal p;
    p.getVector3fMap() = pcl_spinrec::fuzz::point(in, 0.05f);
    p.getNormalVector3fMap() = pcl_spinrec::fuzz::point(in, 0.5f);
    p.curvature = 0.f;
    points.push_back(p);
    pcl::Normal n;
    n.getNormalVector3fMap() = p.getNormalVector3fMap();
    normals.push_back(n);
  }
}

template <typename OutT>
void run(FuzzedDataProvider& in, std::uint8_t flags) {
  auto input = std::make_shared<Cloud>();
  auto input_normals = std::make_shared<Normals>();
  makeCloud(in, in.ConsumeIntegralInRange<int>(0, 48), *input, *input_normals);

  pcl_spinrec::SpinImageMRR<pcl::PointNormal, pcl::Normal, OutT> estimator;
  estimator.setInputCloud(input);
  if (flags & 0x04) {
    // A separate search surface; origin normals then come from the input's own normals.
    auto surface = std::make_shared<Cloud>();
    auto surface_normals = std::make_shared<Normals>();
    makeCloud(in, in.ConsumeIntegralInRange<int>(0, 48), *surface, *surface_normals);
    estimator.setSearchSurface(surface);
    estimator.setInputNormals((flags & 0x08) ? input_normals : surface_normals);
    if (flags & 0x10) estimator.setInputOriginNormals(input_normals);
  } else {
    estimator.setInputNormals(input_normals);
  }
  if (flags & 0x20) {
    auto indices = std::make_shared<pcl::Indices>();
    const int count = in.ConsumeIntegralInRange<int>(0, 16);
    for (int i = 0; i < count; ++i)
      indices->push_back(in.ConsumeIntegralInRange<int>(-2, static_cast<int>(input->size()) + 2));
    estimator.setIndices(indices);
  }
  const std::uint8_t which = in.ConsumeIntegral<std::uint8_t>();
  if (which & 1) estimator.setImageWidth(in.ConsumeIntegralInRange<int>(-2, 33));
  if (which & 2) estimator.setBinSize(pcl_spinrec::fuzz::parameter(in, 0.005f, 1.f));
  if (which & 4) estimator.setRadiusSearch(pcl_spinrec::fuzz::parameter(in, 0.01f, 2.f));
  if (which & 8) estimator.setSupportAngleDegrees(pcl_spinrec::fuzz::parameter(in, 0.f, 200.f));
  if (which & 16) estimator.setSupportAngleCos(pcl_spinrec::fuzz::parameter(in, -1.5f, 1.5f));
  if (which & 32)
    estimator.setMinPointCountInNeighbourhood(in.ConsumeIntegralInRange<unsigned>(0, 64));
  if (which & 64)
    estimator.setLayout(in.ConsumeBool() ? pcl_spinrec::SpinImageLayout::kJohnson
                                         : pcl_spinrec::SpinImageLayout::kPcl);
  estimator.setStoreMrr(which & 128);
  estimator.setNumberOfThreads(in.ConsumeIntegralInRange<unsigned>(0, 2));
  if (flags & 0x40) estimator.setKSearch(in.ConsumeIntegralInRange<int>(0, 4));

  pcl::PointCloud<OutT> output;
  estimator.compute(output);
  // Descriptors are finite or all-NaN rows.
  for (const auto& d : output) {
    constexpr int kSize = sizeof(d.histogram) / sizeof(float);
    const bool nan_row = std::isnan(d.histogram[0]);
    for (int k = 0; k < kSize; ++k)
      if (nan_row ? !std::isnan(d.histogram[k]) : !std::isfinite(d.histogram[k])) __builtin_trap();
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const bool quiet = (pcl_spinrec::fuzz::quietPcl(), true);
  (void)quiet;
  FuzzedDataProvider in(data, size);
  const std::uint8_t flags = in.ConsumeIntegral<std::uint8_t>();
  switch (flags & 3) {
    case 0:
      run<pcl_spinrec::SpinImageMRR256>(in, flags);
      break;
    case 1:
      run<pcl_spinrec::SpinImageMRR64>(in, flags);
      break;
    default:
      run<pcl_spinrec::SpinImage153>(in, flags);
      break;
  }
  return 0;
}
