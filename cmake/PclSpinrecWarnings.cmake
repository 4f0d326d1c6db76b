# Warnings are set per target (never globally), -Werror when the CI environment variable is set.
function(pcl_spinrec_set_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -Wnon-virtual-dtor
                                           -Woverloaded-virtual)
  # -Wshadow=local is GCC's; clang (fuzz and TSan builds) does not know it.
  if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
    target_compile_options(${target} PRIVATE -Wshadow=local)
  endif()
  # GCC 12 reports -Warray-bounds false positives inside Eigen's SSE loads when PCL's
  # registration headers (ICP, Umeyama) are inlined into our code (GCC bug 106247 family); the
  # warning is not ours to fix and would break -Werror builds.
  if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_GREATER_EQUAL 12)
    target_compile_options(${target} PRIVATE -Wno-array-bounds)
  endif()
  if(DEFINED ENV{CI})
    target_compile_options(${target} PRIVATE -Werror)
  endif()
endfunction()
