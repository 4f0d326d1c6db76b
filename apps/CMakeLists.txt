# pcl_spinrec_add_app(NAME SOURCES ...): an installed command-line program.
function(pcl_spinrec_add_app name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE pcl_spinrec Boost::program_options)
  pcl_spinrec_set_warnings(${name})
  install(TARGETS ${name} RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endfunction()
pcl_spinrec_add_app(pcl_spinrec_recognize pcl_spinrec_recognize.cpp)
# Single-source tools owned by the stages; each is built once its source exists.
foreach(tool spin_images simulate_scan geodesic_accuracy)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/pcl_spinrec_${tool}.cpp)
    pcl_spinrec_add_app(pcl_spinrec_${tool} pcl_spinrec_${tool}.cpp)
  endif()
endforeach()
