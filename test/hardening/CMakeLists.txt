# Issue 10 hardening: resource guards (memory budget, cancellation) and hostile parameters.
pcl_spinrec_add_test(test_resource_guards SOURCES test_resource_guards.cpp LABELS hardening)
# The recognizer's parameters are driven through the --params reader of the app (every key):
# the app's compiled pieces when the apps are built, else the reader's source.
if(TARGET pcl_spinrec_recognize_parts)
  pcl_spinrec_add_test(test_hostile_parameters SOURCES test_hostile_parameters.cpp
                       LABELS hardening)
  target_link_libraries(test_hostile_parameters PRIVATE pcl_spinrec_recognize_parts)
else()
  pcl_spinrec_add_test(test_hostile_parameters
                       SOURCES test_hostile_parameters.cpp
                               ${PROJECT_SOURCE_DIR}/apps/recognize/params_json.cpp
                       LABELS hardening)
  find_package(nlohmann_json 3 REQUIRED)
  target_include_directories(test_hostile_parameters PRIVATE ${PROJECT_SOURCE_DIR}/apps)
  target_link_libraries(test_hostile_parameters PRIVATE nlohmann_json::nlohmann_json)
endif()
