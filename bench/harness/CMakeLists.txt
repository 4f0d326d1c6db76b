# pcl_spinrec_bench: the suites of issue 9 (scripts/bench.sh drives it). Not a Google Benchmark
# binary: it runs each measurement in a child process and writes JSON + Markdown reports.
find_package(nlohmann_json 3 REQUIRED)
add_executable(pcl_spinrec_bench pcl_spinrec_bench.cpp)
target_link_libraries(pcl_spinrec_bench PRIVATE pcl_spinrec nlohmann_json::nlohmann_json)
target_include_directories(pcl_spinrec_bench PRIVATE ${PROJECT_SOURCE_DIR}/bench)
target_compile_definitions(pcl_spinrec_bench PRIVATE PCL_SPINREC_DATA_DIR="${PCL_SPINREC_DATA_DIR}")
pcl_spinrec_set_warnings(pcl_spinrec_bench)
