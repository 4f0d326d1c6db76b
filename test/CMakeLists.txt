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

# pcl_spinrec_add_test(NAME SOURCES a.cpp b.cpp [CORE_ONLY] [LABELS l1 l2])
# CORE_ONLY tests link only the PCL-free core (they prove the core needs no PCL).
function(pcl_spinrec_add_test name)
  cmake_parse_arguments(arg "CORE_ONLY" "" "SOURCES;LABELS" ${ARGN})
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
  pcl_spinrec_set_warnings(${name})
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
