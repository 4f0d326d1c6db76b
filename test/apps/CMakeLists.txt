# pcl_spinrec_recognize (issue 8): command line, --params, progress, output files, result.json.
set(recognize $<TARGET_FILE:pcl_spinrec_recognize>)
set(prepare_models $<TARGET_FILE:pcl_spinrec_prepare_models>)
add_test(NAME prepare_models_help COMMAND ${prepare_models} --help)
set_tests_properties(prepare_models_help PROPERTIES PASS_REGULAR_EXPRESSION "--models.*--out.*--interval"
                                                    LABELS apps)
add_test(NAME recognize_help COMMAND ${recognize} --help)
set_tests_properties(recognize_help PROPERTIES PASS_REGULAR_EXPRESSION "--model.*--scene.*--demo"
                                               LABELS apps)

find_package(nlohmann_json 3 REQUIRED)
find_package(PNG REQUIRED)
set(recognize_dir ${PROJECT_SOURCE_DIR}/apps)

# Helpers of both suites: running the app, the JSON Schema subset, PNG decoding.
add_library(pcl_spinrec_app_test_support STATIC app_runner.cpp json_schema_lite.cpp
                                                png_decode.cpp)
target_compile_definitions(pcl_spinrec_app_test_support
                           PUBLIC PCL_SPINREC_RECOGNIZE_APP="${recognize}"
                                  PCL_SPINREC_PREPARE_MODELS_APP="${prepare_models}"
                                  PCL_SPINREC_RESULT_SCHEMA="${PROJECT_SOURCE_DIR}/docs/result_schema.json"
                                  PCL_SPINREC_PARTS_RESULT_SCHEMA="${PROJECT_SOURCE_DIR}/docs/parts_result_schema.json")
target_link_libraries(pcl_spinrec_app_test_support PUBLIC nlohmann_json::nlohmann_json PRIVATE PNG::PNG)
pcl_spinrec_set_warnings(pcl_spinrec_app_test_support)

# Fast: the app's own pieces plus every bad-input path, on inputs generated at run time.
pcl_spinrec_add_test(test_recognize_cli SOURCES test_recognize_cli.cpp LABELS apps)
# A real run (PCL milk scene at d = 1 cm; about 5-8 s in Release on 2 busy cores, so slow): schema, library poses, picture.
pcl_spinrec_add_test(test_recognize_result SOURCES test_recognize_result.cpp LABELS slow)
# The built-in demo end to end, with the planar filter: it runs, reports against its ground truth
# and writes the regions picture of §4.5 next to the other outputs (exit 0: instances found).
if(PCL_SPINREC_FULL_SUITE)
add_test(NAME recognize_demo_planar_filter
         COMMAND ${recognize} --demo --planar-filter --quiet --out
                 ${CMAKE_CURRENT_BINARY_DIR}/demo_planar_out)
set_tests_properties(recognize_demo_planar_filter
                     PROPERTIES PASS_REGULAR_EXPRESSION "ground truth: [1-9] found.*planar_regions.ply"
                                LABELS "apps,slow")
endif()
# Issue 10: hostile options, the memory budget, SIGINT and determinism (the demo and the milk
# pair, three runs each: slow). The first demo run is the README's demo command and is checked
# against its ground truth (DemoResultIsIdenticalAcrossRunsAndThreadCounts).
pcl_spinrec_add_test(test_recognize_hardening SOURCES test_recognize_hardening.cpp
                     LABELS "apps,slow")
pcl_spinrec_add_test(test_recognize_scenes SOURCES test_recognize_scenes.cpp LABELS "apps,slow")
pcl_spinrec_add_test(test_recognize_ycb_app SOURCES test_recognize_ycb_app.cpp EVALUATION LABELS "apps,slow")
pcl_spinrec_add_test(test_recognize_parts SOURCES test_recognize_parts.cpp LABELS "apps,slow")
pcl_spinrec_add_test(test_recognize_scanner SOURCES test_recognize_scanner.cpp LABELS "apps,slow")
foreach(t test_recognize_cli test_recognize_result test_recognize_hardening test_recognize_scenes
        test_recognize_ycb_app test_recognize_parts test_recognize_scanner)
  if(NOT TARGET ${t})  # slow ones, without PCL_SPINREC_FULL_SUITE
    continue()
  endif()
  target_link_libraries(${t} PRIVATE pcl_spinrec_recognize_parts pcl_spinrec_app_test_support)
  add_dependencies(${t} pcl_spinrec_recognize pcl_spinrec_prepare_models)
endforeach()

# pcl_spinrec_campaign (issue 27): journalled tasks, restart, failures, MPI ranks (when built
# with PCL_SPINREC_WITH_MPI: mpirun -np 3 on this machine, a worker killed and the campaign run
# again). Simulated small scans of case 1; about a minute, so slow.
set(campaign $<TARGET_FILE:pcl_spinrec_campaign>)
add_test(NAME campaign_help COMMAND ${campaign} --help)
set_tests_properties(campaign_help PROPERTIES PASS_REGULAR_EXPRESSION "--scans.*--models.*--out"
                                              LABELS apps)
add_test(NAME campaign_needs_out COMMAND ${campaign} --scan x.ply --model y.ply)
set_tests_properties(campaign_needs_out PROPERTIES PASS_REGULAR_EXPRESSION "--out DIR is required"
                                                   WILL_FAIL OFF LABELS apps)
pcl_spinrec_add_test(test_campaign SOURCES test_campaign.cpp LABELS "apps,slow")
if(TARGET test_campaign)
  target_link_libraries(test_campaign PRIVATE pcl_spinrec_app_test_support)
  target_compile_definitions(test_campaign PRIVATE PCL_SPINREC_CAMPAIGN_APP="${campaign}"
                             PCL_SPINREC_SIMULATE_APP="$<TARGET_FILE:pcl_spinrec_simulate_scan>")
  if(PCL_SPINREC_WITH_MPI)
    target_compile_definitions(test_campaign PRIVATE PCL_SPINREC_MPIEXEC="${MPIEXEC_EXECUTABLE}")
  endif()
  add_dependencies(test_campaign pcl_spinrec_campaign pcl_spinrec_simulate_scan)
endif()
