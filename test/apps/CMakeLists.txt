# Command-line behaviour of pcl_spinrec_recognize (issue 8): exit codes and messages.
set(recognize $<TARGET_FILE:pcl_spinrec_recognize>)
add_test(NAME recognize_help COMMAND ${recognize} --help)
set_tests_properties(recognize_help PROPERTIES PASS_REGULAR_EXPRESSION "--model.*--scene.*--demo")
add_test(NAME recognize_no_arguments COMMAND ${recognize})
set_tests_properties(recognize_no_arguments PROPERTIES WILL_FAIL TRUE)
add_test(NAME recognize_missing_file COMMAND ${recognize} --model /nonexistent/model.ply
                                              --scene /nonexistent/scene.ply)
set_tests_properties(recognize_missing_file PROPERTIES WILL_FAIL TRUE)
add_test(NAME recognize_conflicting_options COMMAND ${recognize} --demo --model x.ply)
set_tests_properties(recognize_conflicting_options PROPERTIES WILL_FAIL TRUE)
if(EXISTS "${PCL_SPINREC_DATA_DIR}/pcl/milk.pcd")
  add_test(NAME recognize_milk
           COMMAND ${recognize} --quiet --model ${PCL_SPINREC_DATA_DIR}/pcl/milk.pcd
                   --scene ${PCL_SPINREC_DATA_DIR}/pcl/milk_cartoon_all_small_clorox.pcd
                   --out ${CMAKE_CURRENT_BINARY_DIR}/milk_out)
  set_tests_properties(recognize_milk PROPERTIES PASS_REGULAR_EXPRESSION "1 instance\\(s\\) found"
                                                 LABELS "integration;slow")
endif()
