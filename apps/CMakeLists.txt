# pcl_spinrec_add_app(NAME SOURCES ...): an installed command-line program.
function(pcl_spinrec_add_app name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE pcl_spinrec Boost::program_options)
  pcl_spinrec_set_warnings(${name})
  install(TARGETS ${name} RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endfunction()
find_package(nlohmann_json 3 REQUIRED)
# The app's pieces, compiled once for the app and for the tests that drive them directly
# (--params reader, picture, progress, staged output files); not installed.
add_library(pcl_spinrec_recognize_parts STATIC recognize/params_json.cpp recognize/picture.cpp
                                               recognize/progress.cpp recognize/resources.cpp
                                               recognize/staged_files.cpp)
target_include_directories(pcl_spinrec_recognize_parts PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(pcl_spinrec_recognize_parts PUBLIC pcl_spinrec nlohmann_json::nlohmann_json)
pcl_spinrec_set_warnings(pcl_spinrec_recognize_parts)
# The app's own steps: the command line, one scene's report and files, the model cache, the parts
# list (used by pcl_spinrec_recognize and pcl_spinrec_prepare_models only).
add_library(pcl_spinrec_recognize_steps STATIC recognize/command_line.cpp recognize/exit_codes.cpp
                                               recognize/model_cache.cpp recognize/parts_run.cpp
                                               recognize/report.cpp recognize/result_files.cpp
                                               recognize/scan_points.cpp recognize/scene_run.cpp)
target_link_libraries(pcl_spinrec_recognize_steps PUBLIC pcl_spinrec_recognize_parts
                                                         pcl_spinrec_evaluation
                                                         Boost::program_options)
pcl_spinrec_set_warnings(pcl_spinrec_recognize_steps)
pcl_spinrec_add_app(pcl_spinrec_recognize pcl_spinrec_recognize.cpp)
target_link_libraries(pcl_spinrec_recognize PRIVATE pcl_spinrec_recognize_steps)
pcl_spinrec_add_app(pcl_spinrec_prepare_models pcl_spinrec_prepare_models.cpp)
target_link_libraries(pcl_spinrec_prepare_models PRIVATE pcl_spinrec_recognize_steps)
# pcl_spinrec_campaign: scans x model groups as tasks, journalled; over MPI ranks when built
# with PCL_SPINREC_WITH_MPI (Open MPI, Debian's libopenmpi-dev), else in one process.
set(campaign_sources campaign/campaign.cpp)
if(PCL_SPINREC_WITH_MPI)
  find_package(MPI REQUIRED COMPONENTS C)
  list(APPEND campaign_sources campaign/campaign_mpi.cpp)
endif()
add_library(pcl_spinrec_campaign_steps STATIC ${campaign_sources})
target_include_directories(pcl_spinrec_campaign_steps PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(pcl_spinrec_campaign_steps PUBLIC pcl_spinrec_recognize_steps)
if(PCL_SPINREC_WITH_MPI)
  target_link_libraries(pcl_spinrec_campaign_steps PUBLIC MPI::MPI_C)
  # The C API only: no MPI C++ bindings (removed from the MPI standard, not in libmpi).
  target_compile_definitions(pcl_spinrec_campaign_steps PUBLIC PCL_SPINREC_WITH_MPI=1
                             PRIVATE OMPI_SKIP_MPICXX=1 MPICH_SKIP_MPICXX=1)
endif()
pcl_spinrec_set_warnings(pcl_spinrec_campaign_steps)
pcl_spinrec_add_app(pcl_spinrec_campaign pcl_spinrec_campaign.cpp)
target_link_libraries(pcl_spinrec_campaign PRIVATE pcl_spinrec_campaign_steps)
# Single-source tools owned by the stages; each is built once its source exists.
foreach(tool spin_images simulate_scan geodesic_accuracy)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/pcl_spinrec_${tool}.cpp)
    pcl_spinrec_add_app(pcl_spinrec_${tool} pcl_spinrec_${tool}.cpp)
  endif()
endforeach()
