cmake_minimum_required(VERSION 3.16)
# C is enabled because Debian's PCL/VTK config needs MPI::MPI_C at generate time.
project(pcl_spinrec VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

# Release only when the user (or a multi-config generator) has not chosen.
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(PCL_SPINREC_BUILD_TESTS "Build the GoogleTest suites" ON)
option(PCL_SPINREC_BUILD_BENCHMARKS "Build the benchmarks in bench/" OFF)
option(PCL_SPINREC_BUILD_APPS "Build the command-line apps" ON)
option(PCL_SPINREC_SANITIZE "Build with -fsanitize=address,undefined" OFF)
option(PCL_SPINREC_BUILD_FUZZERS "Build the libFuzzer targets in test/fuzz (clang only)" OFF)
# The sanitizer job of scripts/test.sh turns this off: it then builds neither the tests labelled
# slow (whole-pipeline runs on real and simulated scenes, which the Release job runs) nor the
# compile-only proofs and the examples, whose code paths the other tests already take.
option(PCL_SPINREC_FULL_SUITE "Build the slow tests, the compile-only tests and the examples" ON)
# pcl_spinrec_campaign over the ranks of an MPI job (mpirun, srun): Open MPI from Debian
# (libopenmpi-dev). Without it the tool runs a campaign's tasks in one process.
option(PCL_SPINREC_WITH_MPI "Build pcl_spinrec_campaign with MPI" OFF)
option(PCL_SPINREC_MARCH_NATIVE
       "Opt-in -march=native (breaks Eigen alignment against the distro PCL; see DESIGN)" OFF)
set(PCL_SPINREC_DATA_DIR "${PROJECT_SOURCE_DIR}/../shared/data"
    CACHE PATH "Folder with the shared test data (PCL scenes, bunny scans, CGAL meshes, ...)")

list(APPEND CMAKE_MODULE_PATH "${PROJECT_SOURCE_DIR}/cmake")
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)
include(PclSpinrecWarnings)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(OpenMP REQUIRED COMPONENTS CXX)
find_package(Boost REQUIRED COMPONENTS program_options filesystem)
find_package(FLANN QUIET)
# Debian's FLANN headers (flann/util/serialization.h, pulled in by pcl/kdtree) call LZ4 inline,
# but PCL's FLANN::FLANN target does not carry liblz4: link it ourselves, or every consumer of
# pcl::KdTreeFLANN fails with "DSO missing from command line".
find_package(PkgConfig REQUIRED)
pkg_check_modules(LZ4 REQUIRED IMPORTED_TARGET GLOBAL liblz4)
# E57's XML section (src/io/read_e57.cpp): Debian's libpugixml-dev, a small, maintained DOM
# parser; linked privately (the shared library carries it, consumers do not see it).
find_package(pugixml 1.11 REQUIRED)
find_package(PCL 1.13 REQUIRED
             COMPONENTS common io kdtree search features filters surface registration
                        recognition sample_consensus)

if(PCL_SPINREC_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer
                      -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
  # Eigen turns off EIGEN_MALLOC_ALREADY_ALIGNED under __SANITIZE_ADDRESS__ and then allocates with
  # its offset "handmade" allocator, while the distro PCL (built without ASan) uses plain malloc.
  # Template instantiations such as Eigen::umeyama are exported by libpcl_recognition too, so the
  # dynamic linker can pair one library's allocation with the other's free: a bad-free in CI.
  # glibc's and ASan's malloc are 16-byte aligned on x86_64, so keep the distro's Eigen ABI.
  add_compile_definitions(EIGEN_MALLOC_ALREADY_ALIGNED=1)
endif()
if(PCL_SPINREC_BUILD_FUZZERS)
  include(PclSpinrecFuzzing)  # libFuzzer + ASan/UBSan instrumentation of everything we build
endif()
if(PCL_SPINREC_MARCH_NATIVE)
  add_compile_options(-march=native)
endif()

# ---------------------------------------------------------------------------------------------
# Core: std + Eigen only (no PCL). Every algorithm lives here.
add_library(pcl_spinrec_core SHARED)
add_library(pcl_spinrec::pcl_spinrec_core ALIAS pcl_spinrec_core)
target_include_directories(pcl_spinrec_core PUBLIC
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(pcl_spinrec_core PUBLIC Eigen3::Eigen PRIVATE OpenMP::OpenMP_CXX)
set_target_properties(pcl_spinrec_core PROPERTIES VERSION ${PROJECT_VERSION}
                                                  SOVERSION ${PROJECT_VERSION_MAJOR}.${PROJECT_VERSION_MINOR})
pcl_spinrec_set_warnings(pcl_spinrec_core)

# PCL adapters: Feature / Filter / Registration subclasses and I/O.
add_library(pcl_spinrec SHARED)
add_library(pcl_spinrec::pcl_spinrec ALIAS pcl_spinrec)
target_include_directories(pcl_spinrec PUBLIC
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
# PCL's imported component targets (pcl_common, pcl_io, ...) carry their own include dirs.
set(PCL_SPINREC_PCL_TARGETS pcl_common pcl_io pcl_kdtree pcl_search pcl_features pcl_filters
                            pcl_surface pcl_registration pcl_recognition pcl_sample_consensus)
target_link_libraries(pcl_spinrec PUBLIC pcl_spinrec_core ${PCL_SPINREC_PCL_TARGETS}
                                         PkgConfig::LZ4 OpenMP::OpenMP_CXX
                                  PRIVATE pugixml::pugixml)
target_compile_definitions(pcl_spinrec PUBLIC ${PCL_DEFINITIONS})
set_target_properties(pcl_spinrec PROPERTIES VERSION ${PROJECT_VERSION}
                                             SOVERSION ${PROJECT_VERSION_MAJOR}.${PROJECT_VERSION_MINOR})
pcl_spinrec_set_warnings(pcl_spinrec)

configure_file(cmake/version.h.in ${PROJECT_BINARY_DIR}/include/pcl_spinrec/version.h @ONLY)
target_include_directories(pcl_spinrec_core PUBLIC $<BUILD_INTERFACE:${PROJECT_BINARY_DIR}/include>)
target_sources(pcl_spinrec_core PRIVATE src/version.cpp)
# The grouping's pair loop (pairTerms) is vectorised with `omp simd`; its selects (max(0, q),
# +inf for a zero scale) only become vector blends when float compares may not trap and sqrt
# need not set errno. Neither option changes a value: IEEE operations stay exactly rounded, in
# the order the code gives (no -ffast-math).
if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  set_source_files_properties(src/recognition/grouping.cpp
                              PROPERTIES COMPILE_OPTIONS "-fno-math-errno;-fno-trapping-math")
endif()
install(FILES ${PROJECT_BINARY_DIR}/include/pcl_spinrec/version.h
        DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/pcl_spinrec)

# Each stage adds its own sources to the two targets.
add_subdirectory(src)
# The flat pre-test's loop (src/spin_image/spin_image_accumulator.h, FlatWeight::addRun)
# vectorises only when GCC may if-convert comparisons and call sqrt without errno; neither
# option changes a result (IEEE operations stay exact; nothing there reads errno or traps on
# FP exceptions). Set here, where the target is made: source properties are per directory.
if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  set_source_files_properties(src/spin_image/spin_image.cpp PROPERTIES COMPILE_OPTIONS
                              "-fno-math-errno;-fno-trapping-math")
endif()

if(PCL_SPINREC_BUILD_APPS)
  add_subdirectory(apps)
endif()

if(PCL_SPINREC_BUILD_TESTS)
  enable_testing()
  add_subdirectory(test)
  if(PCL_SPINREC_FULL_SUITE)
    add_subdirectory(examples)
  endif()
endif()

if(PCL_SPINREC_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()

if(PCL_SPINREC_BUILD_FUZZERS)
  add_subdirectory(test/fuzz)
endif()

# ---------------------------------------------------------------------------------------------
# Install and export: find_package(pcl_spinrec 0.1) + pcl_spinrec::pcl_spinrec.
install(TARGETS pcl_spinrec_core pcl_spinrec EXPORT pcl_spinrecTargets
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY include/pcl_spinrec DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
set(PCL_SPINREC_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/pcl_spinrec)
install(EXPORT pcl_spinrecTargets NAMESPACE pcl_spinrec:: DESTINATION ${PCL_SPINREC_CMAKE_DIR})
configure_package_config_file(cmake/pcl_spinrecConfig.cmake.in
                              ${PROJECT_BINARY_DIR}/pcl_spinrecConfig.cmake
                              INSTALL_DESTINATION ${PCL_SPINREC_CMAKE_DIR})
write_basic_package_version_file(${PROJECT_BINARY_DIR}/pcl_spinrecConfigVersion.cmake
                                 COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/pcl_spinrecConfig.cmake
              ${PROJECT_BINARY_DIR}/pcl_spinrecConfigVersion.cmake
        DESTINATION ${PCL_SPINREC_CMAKE_DIR})
install(FILES package.xml DESTINATION ${CMAKE_INSTALL_DATADIR}/pcl_spinrec)
