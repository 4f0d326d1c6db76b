# The evaluation support library: ground-truth readers of the data sets, the matching of found
# instances to ground truth, ADD / ADD-S. One copy used by the tests, the benchmark harness and
# pcl_spinrec_recognize's --gt; not installed (headers under src/, included as
# "evaluation/...").
find_package(nlohmann_json 3 REQUIRED)
add_library(pcl_spinrec_evaluation STATIC ground_truth.cpp pose_distance.cpp datasets.cpp)
target_include_directories(pcl_spinrec_evaluation PUBLIC ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(pcl_spinrec_evaluation PUBLIC pcl_spinrec PRIVATE nlohmann_json::nlohmann_json)
set_target_properties(pcl_spinrec_evaluation PROPERTIES POSITION_INDEPENDENT_CODE ON)
pcl_spinrec_set_warnings(pcl_spinrec_evaluation)
