# The README's quick start, built and run by the test suite so that it cannot rot.
add_executable(pcl_spinrec_quick_start quick_start.cpp)
target_link_libraries(pcl_spinrec_quick_start PRIVATE pcl_spinrec)
pcl_spinrec_set_warnings(pcl_spinrec_quick_start)
if(PCL_SPINREC_DATA_DIR AND EXISTS ${PCL_SPINREC_DATA_DIR}/stanford_bunny_scans/reconstruction)
  # The coarse bunny (res3) found in the full-resolution bunny, placed at the identity.
  set(bunny ${PCL_SPINREC_DATA_DIR}/stanford_bunny_scans/reconstruction)
  add_test(NAME QuickStart.FindsTheBunnyInTheBunny
           COMMAND pcl_spinrec_quick_start ${bunny}/bun_zipper_res3.ply ${bunny}/bun_zipper.ply)
  set_tests_properties(QuickStart.FindsTheBunnyInTheBunny PROPERTIES LABELS "integration,slow"
                       PASS_REGULAR_EXPRESSION "found [1-9]")
endif()
