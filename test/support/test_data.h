#pragma once

#include <string>

namespace pcl_spinrec::test {

/// Absolute path of a file under the shared data folder (PCL_SPINREC_DATA_DIR).
std::string dataPath(const std::string& relative);

/// True when the file exists. Tests call PCL_SPINREC_REQUIRE_DATA instead.
bool dataAvailable(const std::string& relative);

}  // namespace pcl_spinrec::test

/// Skips the test (with a message saying where data goes) when a data file is missing.
#define PCL_SPINREC_REQUIRE_DATA(relative)                                             \
  do {                                                                                 \
    if (!::pcl_spinrec::test::dataAvailable(relative)) {                               \
      GTEST_SKIP() << "test data '" << (relative) << "' not found under "              \
                   << ::pcl_spinrec::test::dataPath("")                                \
                   << " (configure with -DPCL_SPINREC_DATA_DIR=/path/to/shared/data)"; \
    }                                                                                  \
  } while (0)
