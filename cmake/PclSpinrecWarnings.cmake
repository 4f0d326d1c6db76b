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
  # Clang reports every `#pragma omp simd` loop its vectoriser leaves alone as "loop not
  # vectorized" (-Wpass-failed); at -O1 (the sanitizer build) the vectoriser is off, so every
  # such loop warns. Whether a loop vectorises is the Release build's business, not a warning.
  if(CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    target_compile_options(${target} PRIVATE -Wno-pass-failed)
  endif()
  if(DEFINED ENV{CI})
    target_compile_options(${target} PRIVATE -Werror)
  endif()
endfunction()
