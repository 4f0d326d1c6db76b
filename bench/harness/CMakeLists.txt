# pcl_spinrec_bench: the suites of issue 9 (scripts/bench.sh drives it). Not a Google Benchmark
# binary: it runs each measurement in a child process and writes JSON + Markdown reports.
find_package(nlohmann_json 3 REQUIRED)
# main.cpp: the command line; tasks/cases/methods_*/diagnostics/evaluate: the child's one
# measurement; suites/suite_jobs/child_process/components: the parent; report*: the reports.
add_executable(pcl_spinrec_bench
  main.cpp
  common.cpp
  tasks.cpp
  cases.cpp
  methods_ours.cpp
  methods_pcl.cpp
  diagnostics.cpp
  evaluate.cpp
  child_process.cpp
  suites.cpp
  suite_jobs.cpp
  components.cpp
  report.cpp
  report_suites.cpp
  report_generalization.cpp
  ${PROJECT_SOURCE_DIR}/bench/peers/opencv_ppf.cpp)
target_link_libraries(pcl_spinrec_bench PRIVATE pcl_spinrec pcl_spinrec_evaluation
                                                nlohmann_json::nlohmann_json)
target_include_directories(pcl_spinrec_bench PRIVATE ${PROJECT_SOURCE_DIR}/bench)
target_compile_definitions(pcl_spinrec_bench PRIVATE PCL_SPINREC_DATA_DIR="${PCL_SPINREC_DATA_DIR}")
pcl_spinrec_set_warnings(pcl_spinrec_bench)

# OpenCV's point-pair-feature detector (peer "ppf"; Debian libopencv-contrib-dev, which ships no
# OpenCVConfig.cmake without libopencv-dev): found by header and library; without it the ppf rows
# say "not built".
find_path(PCL_SPINREC_OPENCV_INCLUDE_DIR opencv2/surface_matching.hpp PATH_SUFFIXES opencv4)
find_library(PCL_SPINREC_OPENCV_SURFACE_MATCHING opencv_surface_matching)
find_library(PCL_SPINREC_OPENCV_CORE opencv_core)
if(PCL_SPINREC_OPENCV_INCLUDE_DIR AND PCL_SPINREC_OPENCV_SURFACE_MATCHING AND PCL_SPINREC_OPENCV_CORE)
  target_include_directories(pcl_spinrec_bench SYSTEM PRIVATE ${PCL_SPINREC_OPENCV_INCLUDE_DIR})
  target_link_libraries(pcl_spinrec_bench PRIVATE ${PCL_SPINREC_OPENCV_SURFACE_MATCHING}
                        ${PCL_SPINREC_OPENCV_CORE})
  target_compile_definitions(pcl_spinrec_bench PRIVATE PCL_SPINREC_HAVE_OPENCV_PPF)
  message(STATUS "pcl_spinrec_bench: OpenCV surface_matching found (peer ppf)")
else()
  message(STATUS "pcl_spinrec_bench: no OpenCV surface_matching (libopencv-contrib-dev): no ppf peer")
endif()
