// The precompiled header of the tests that link the PCL adapters (test/CMakeLists.txt,
// PCL_SPINREC_TEST_PCH): GoogleTest, the PCL, Eigen and standard headers most of them include,
// and the project's most included public headers. Each test still includes what it uses; this
// file only saves parsing them once per test (2-3 s of each test's 5-15 s of compile time).
#pragma once

#include <gtest/gtest.h>
#include <pcl/io/pcd_io.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/search/kdtree.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <memory>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "pcl_spinrec/core/pipeline.h"
#include "pcl_spinrec/core/recognition.h"
#include "pcl_spinrec/features/spin_image_mrr.h"
#include "pcl_spinrec/filters/fast_marching_resampler.h"
#include "pcl_spinrec/mesh/mesh_io.h"
#include "pcl_spinrec/recognition/recognizer.h"
