find_package(benchmark REQUIRED)

# pcl_spinrec_add_benchmark(NAME SOURCES ...): a Google Benchmark executable (not a test).
function(pcl_spinrec_add_benchmark name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE pcl_spinrec benchmark::benchmark)
  target_compile_definitions(${name} PRIVATE PCL_SPINREC_DATA_DIR="${PCL_SPINREC_DATA_DIR}")
  pcl_spinrec_set_warnings(${name})
endfunction()

add_subdirectory(spin_image)
add_subdirectory(fast_marching)
add_subdirectory(simulation)
add_subdirectory(recognition)
add_subdirectory(planar)
add_subdirectory(harness)
