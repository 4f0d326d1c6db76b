# PCL_SPINREC_BUILD_FUZZERS: every target is compiled with the libFuzzer coverage hooks and
# ASan+UBSan; the fuzz executables in test/fuzz link libFuzzer's main (-fsanitize=fuzzer).
# Use a separate build directory: CC=clang CXX=clang++ cmake -B build-fuzz ...
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "PCL_SPINREC_BUILD_FUZZERS needs clang (libFuzzer), not "
                      "${CMAKE_CXX_COMPILER_ID}: configure with CC=clang CXX=clang++")
endif()
if(PCL_SPINREC_SANITIZE)
  message(FATAL_ERROR "PCL_SPINREC_BUILD_FUZZERS already enables ASan+UBSan; "
                      "leave PCL_SPINREC_SANITIZE off")
endif()
add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer
                    -fno-sanitize-recover=undefined -gline-tables-only)
add_link_options(-fsanitize=address,undefined)
# Same reason as PCL_SPINREC_SANITIZE (top-level CMakeLists.txt): keep the distro PCL's Eigen
# allocator ABI under ASan, or Eigen's handmade aligned allocator pairs with PCL's plain free.
add_compile_definitions(EIGEN_MALLOC_ALREADY_ALIGNED=1)
