#include "support/test_data.h"

#include <fstream>

namespace pcl_spinrec::test {

std::string dataPath(const std::string& relative) {
  return std::string(PCL_SPINREC_DATA_DIR) + "/" + relative;
}

bool dataAvailable(const std::string& relative) { return std::ifstream(dataPath(relative)).good(); }

}  // namespace pcl_spinrec::test
