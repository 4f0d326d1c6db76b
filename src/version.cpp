#include "pcl_spinrec/version.h"

namespace pcl_spinrec {
const char* version() { return PCL_SPINREC_VERSION_STRING; }
}  // namespace pcl_spinrec
