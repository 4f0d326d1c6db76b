# libFuzzer targets (PCL_SPINREC_BUILD_FUZZERS, clang only). Run one with scripts/fuzz.sh TARGET
# SECONDS; scripts/fuzz_ci.sh builds and runs all of them briefly plus the committed regressions.

# pcl_spinrec_add_fuzzer(NAME SOURCES a.cpp ... [CORE_ONLY]): links libFuzzer's main and the
# library (only the PCL-free core with CORE_ONLY).
function(pcl_spinrec_add_fuzzer name)
  cmake_parse_arguments(arg "CORE_ONLY" "" "SOURCES" ${ARGN})
  add_executable(${name} ${arg_SOURCES})
  if(arg_CORE_ONLY)
    target_link_libraries(${name} PRIVATE pcl_spinrec_core)
  else()
    target_link_libraries(${name} PRIVATE pcl_spinrec)
  endif()
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  pcl_spinrec_set_warnings(${name})
endfunction()

# Writes the seed corpora of every target (tiny files made by our own code).
add_executable(pcl_spinrec_fuzz_seeds make_seeds.cpp)
target_link_libraries(pcl_spinrec_fuzz_seeds PRIVATE pcl_spinrec)
pcl_spinrec_set_warnings(pcl_spinrec_fuzz_seeds)

pcl_spinrec_add_fuzzer(fuzz_mesh_load SOURCES fuzz_mesh_load.cpp)
pcl_spinrec_add_fuzzer(fuzz_cloud_load SOURCES fuzz_cloud_load.cpp)
pcl_spinrec_add_fuzzer(fuzz_scan_load SOURCES fuzz_scan_load.cpp)
pcl_spinrec_add_fuzzer(fuzz_e57_load SOURCES fuzz_e57_load.cpp)
target_include_directories(fuzz_e57_load PRIVATE ${PROJECT_SOURCE_DIR}/src/io)  # e57_format.h
pcl_spinrec_add_fuzzer(fuzz_scene_json SOURCES fuzz_scene_json.cpp)
pcl_spinrec_add_fuzzer(fuzz_resample CORE_ONLY SOURCES fuzz_resample.cpp)
pcl_spinrec_add_fuzzer(fuzz_spin_image SOURCES fuzz_spin_image.cpp)
pcl_spinrec_add_fuzzer(fuzz_recognizer SOURCES fuzz_recognizer.cpp)
