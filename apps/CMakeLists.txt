# pcl_spinrec_add_app(NAME SOURCES ...): an installed command-line program.
function(pcl_spinrec_add_app name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE pcl_spinrec Boost::program_options)
  pcl_spinrec_set_warnings(${name})
  install(TARGETS ${name} RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endfunction()
pcl_spinrec_add_app(pcl_spinrec_recognize pcl_spinrec_recognize.cpp)
