find_package(GTest REQUIRED)
include(GoogleTest)

# Where ../shared/data is. With CI set, a missing folder is a configure error; elsewhere the
# data-dependent tests skip and say where the data goes.
if(NOT EXISTS "${PCL_SPINREC_DATA_DIR}/pcl/bun0.pcd")
  if(DEFINED ENV{CI})
    message(FATAL_ERROR "PCL_SPINREC_DATA_DIR='${PCL_SPINREC_DATA_DIR}' has no test data "
                        "(expected pcl/bun0.pcd). Put ../shared/data beside the checkout or pass "
                        "-DPCL_SPINREC_DATA_DIR=/path/to/shared/data.")
  else()
    message(WARNING "No test data at PCL_SPINREC_DATA_DIR='${PCL_SPINREC_DATA_DIR}': "
                    "data-dependent tests will skip.")
  endif()
endif()

add_library(pcl_spinrec_test_support STATIC support/test_data.cpp support/meshes.cpp)
target_include_directories(pcl_spinrec_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(pcl_spinrec_test_support
                           PUBLIC PCL_SPINREC_DATA_DIR="${PCL_SPINREC_DATA_DIR}")
target_link_libraries(pcl_spinrec_test_support PUBLIC pcl_spinrec_core GTest::gtest)

# One precompiled header (support/test_pch.h) for the tests that link the PCL adapters: parsed
# once instead of in each of them. Its donor is an executable like the tests, so that it is
# compiled with their flags (-fPIE, warnings, definitions); a compiler that finds the header
# unusable says so (-Winvalid-pch, an error under CI's -Werror) instead of silently parsing.
option(PCL_SPINREC_TEST_PCH "Precompile the headers most tests include" ON)
if(PCL_SPINREC_TEST_PCH)
  add_executable(pcl_spinrec_test_pch support/test_pch_anchor.cpp)
  target_link_libraries(pcl_spinrec_test_pch PRIVATE pcl_spinrec pcl_spinrec_test_support
                                                     GTest::gtest_main)
  pcl_spinrec_set_warnings(pcl_spinrec_test_pch)
  target_precompile_headers(pcl_spinrec_test_pch PRIVATE support/test_pch.h)
endif()

# pcl_spinrec_add_test(NAME SOURCES a.cpp b.cpp [CORE_ONLY] [NO_PCH] [EVALUATION] [LABELS l1 l2])
# CORE_ONLY tests link only the PCL-free core (they prove the core needs no PCL). NO_PCH: a
# test that defines macros before its first include (PCL_NO_PRECOMPILE) must not get the
# precompiled header, which would be included before them. EVALUATION: the test links the
# evaluation support library (src/evaluation: ground truth, matching, ADD / ADD-S).
function(pcl_spinrec_add_test name)
  cmake_parse_arguments(arg "CORE_ONLY;NO_PCH;EVALUATION" "" "SOURCES;LABELS" ${ARGN})
  string(JOIN "," labels ${arg_LABELS})
  if(NOT PCL_SPINREC_FULL_SUITE AND labels MATCHES "slow")
    return()
  endif()
  add_executable(${name} ${arg_SOURCES})
  if(arg_CORE_ONLY)
    target_link_libraries(${name} PRIVATE pcl_spinrec_core)
  else()
    target_link_libraries(${name} PRIVATE pcl_spinrec)
  endif()
  target_link_libraries(${name} PRIVATE pcl_spinrec_test_support GTest::gtest_main)
  if(arg_EVALUATION)
    target_link_libraries(${name} PRIVATE pcl_spinrec_evaluation)
  endif()
  pcl_spinrec_set_warnings(${name})
  if(PCL_SPINREC_TEST_PCH AND NOT arg_CORE_ONLY AND NOT arg_NO_PCH)
    target_precompile_headers(${name} REUSE_FROM pcl_spinrec_test_pch)
  endif()
  # gtest_discover_tests keeps only the first element of a list-valued property, so the labels
  # become one label joined by commas; ctest -L / -LE take regular expressions, so
  # `-LE slow` still excludes "integration,slow".
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES LABELS "${labels}")
endfunction()

add_subdirectory(mesh)
add_subdirectory(io)
add_subdirectory(normal_averaging)
add_subdirectory(spin_image)
add_subdirectory(fast_marching)
add_subdirectory(simulation)
add_subdirectory(recognition)
add_subdirectory(planar)
add_subdirectory(hardening)
if(PCL_SPINREC_BUILD_APPS)
  add_subdirectory(apps)
endif()

# The fuzz targets' committed crash inputs and seed corpus, replayed without libFuzzer
# (test/fuzz/replay_main.cpp): on by default in the sanitizer build, where scripts/test.sh runs
# them (ctest FuzzReplay.*); fuzzing itself is scripts/fuzz.sh, in a clang build.
option(PCL_SPINREC_FUZZ_REPLAY "Build and register the fuzz-input replay tests"
       ${PCL_SPINREC_SANITIZE})
if(PCL_SPINREC_FUZZ_REPLAY AND NOT PCL_SPINREC_BUILD_FUZZERS)
  # The targets read their bytes through LLVM's header-only FuzzedDataProvider (Debian
  # libclang-rt-14-dev, scripts/install_deps.sh). It sits among clang's own compiler headers,
  # which must not shadow GCC's: the one file is copied into the build tree.
  file(GLOB provider_candidates
       /usr/lib/llvm-*/lib/clang/*/include/fuzzer/FuzzedDataProvider.h)
  list(SORT provider_candidates)
  list(POP_BACK provider_candidates provider)
  if(NOT provider)
    message(FATAL_ERROR "PCL_SPINREC_FUZZ_REPLAY needs fuzzer/FuzzedDataProvider.h (Debian "
                        "package libclang-rt-14-dev; scripts/install_deps.sh installs it), or "
                        "configure with -DPCL_SPINREC_FUZZ_REPLAY=OFF")
  endif()
  configure_file(${provider} ${CMAKE_CURRENT_BINARY_DIR}/fuzz_include/fuzzer/FuzzedDataProvider.h
                 COPYONLY)
  set(fuzz_dir ${CMAKE_CURRENT_SOURCE_DIR}/fuzz)
  set(seed_dir ${CMAKE_CURRENT_BINARY_DIR}/fuzz_seeds)
  add_executable(pcl_spinrec_fuzz_replay_seeds ${fuzz_dir}/make_seeds.cpp)
  target_link_libraries(pcl_spinrec_fuzz_replay_seeds PRIVATE pcl_spinrec)
  pcl_spinrec_set_warnings(pcl_spinrec_fuzz_replay_seeds)
  add_test(NAME FuzzReplay.WriteSeeds COMMAND pcl_spinrec_fuzz_replay_seeds ${seed_dir})
  set_tests_properties(FuzzReplay.WriteSeeds PROPERTIES FIXTURES_SETUP fuzz_seeds LABELS fuzz)
  foreach(target fuzz_mesh_load fuzz_cloud_load fuzz_scan_load fuzz_e57_load fuzz_scene_json
                 fuzz_resample fuzz_spin_image fuzz_recognizer)
    add_executable(${target}_replay ${fuzz_dir}/${target}.cpp ${fuzz_dir}/replay_main.cpp)
    # (fuzz_e57_load reseals pages with the reader's private CRC: src/io/e57_format.h)
    target_include_directories(${target}_replay PRIVATE ${fuzz_dir} ${PROJECT_SOURCE_DIR}/src/io)
    target_include_directories(${target}_replay SYSTEM PRIVATE
                               ${CMAKE_CURRENT_BINARY_DIR}/fuzz_include)
    target_link_libraries(${target}_replay PRIVATE pcl_spinrec)
    pcl_spinrec_set_warnings(${target}_replay)
    set(inputs ${seed_dir}/${target})
    if(EXISTS ${fuzz_dir}/regressions/${target})
      list(APPEND inputs ${fuzz_dir}/regressions/${target})
    endif()
    add_test(NAME FuzzReplay.${target} COMMAND ${target}_replay ${inputs})
    set_tests_properties(FuzzReplay.${target} PROPERTIES FIXTURES_REQUIRED fuzz_seeds LABELS fuzz)
  endforeach()
endif()
