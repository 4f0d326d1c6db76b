# Tests of the simulation stage (issue 5). Inputs are small: reduced resolution factors only.
pcl_spinrec_add_test(test_sim_procedural_models SOURCES test_procedural_models.cpp LABELS adapter)
pcl_spinrec_add_test(test_sim_scan_simulator SOURCES test_scan_simulator.cpp LABELS adapter)
pcl_spinrec_add_test(test_sim_simulated_scene SOURCES test_simulated_scene.cpp LABELS integration)
pcl_spinrec_add_test(test_sim_benchmark_scenes SOURCES test_benchmark_scenes.cpp LABELS integration)

# The command-line tool end to end: a small case 2 scan writes the four outputs; bad input fails
# with a message naming the problem.
if(TARGET pcl_spinrec_simulate_scan)
  set(_sim_out ${CMAKE_CURRENT_BINARY_DIR}/simulate_scan_case2)
  add_test(NAME sim_app_writes_outputs
           COMMAND pcl_spinrec_simulate_scan --preset case2 --resolution-factor 0.3 --seed 5 -q
                   --scan-formats ptx,e57,las --out ${_sim_out})
  set_tests_properties(sim_app_writes_outputs PROPERTIES LABELS "integration"
                       PASS_REGULAR_EXPRESSION "instance.*jig.*target" FIXTURES_SETUP sim_app_out)
  add_test(NAME sim_app_output_files
           COMMAND ${CMAKE_COMMAND} -E md5sum ${_sim_out}/ground_truth.json ${_sim_out}/scan_mesh.ply
                   ${_sim_out}/scan.pcd ${_sim_out}/scan.ptx ${_sim_out}/scan.e57 ${_sim_out}/scan.las
                   ${_sim_out}/models/jig.ply)
  set_tests_properties(sim_app_output_files PROPERTIES LABELS "integration"
                       FIXTURES_REQUIRED sim_app_out)
  add_test(NAME sim_app_unknown_scan_format
           COMMAND pcl_spinrec_simulate_scan --preset case2 --scan-formats ptx,laz --out
                   ${CMAKE_CURRENT_BINARY_DIR}/simulate_scan_laz)
  set_tests_properties(sim_app_unknown_scan_format PROPERTIES LABELS "integration"
                       PASS_REGULAR_EXPRESSION "'laz' is not one of ptx, e57, las")
  add_test(NAME sim_app_unknown_preset COMMAND pcl_spinrec_simulate_scan --preset nope --out
                                               ${CMAKE_CURRENT_BINARY_DIR}/simulate_scan_nope)
  set_tests_properties(sim_app_unknown_preset PROPERTIES LABELS "integration"
                       PASS_REGULAR_EXPRESSION "unknown preset 'nope'")
  # A generalization-benchmark scene (data folder from the CMake cache), and its refusals; only
  # with the data (the gtest cases skip without it, these would fail).
  if(EXISTS ${PCL_SPINREC_DATA_DIR}/cgal_meshes/meshes/fandisk.off)
  add_test(NAME sim_app_benchmark_scene
           COMMAND pcl_spinrec_simulate_scan --benchmark-scene 31 --data-dir ${PCL_SPINREC_DATA_DIR}
                   --resolution-factor 0.3 -q --out ${CMAKE_CURRENT_BINARY_DIR}/simulate_scan_bench31)
  set_tests_properties(sim_app_benchmark_scene PROPERTIES LABELS "integration"
                       PASS_REGULAR_EXPRESSION "target")
  add_test(NAME sim_app_benchmark_scene_out_of_range
           COMMAND pcl_spinrec_simulate_scan --benchmark-scene 61 --data-dir ${PCL_SPINREC_DATA_DIR}
                   --out ${CMAKE_CURRENT_BINARY_DIR}/simulate_scan_bench61)
  set_tests_properties(sim_app_benchmark_scene_out_of_range PROPERTIES LABELS "integration"
                       PASS_REGULAR_EXPRESSION "seed 61 is outside 1-60")
  endif()
  # --stream: a station above the held limit is refused without it (naming the way out), a
  # small streamed scan gives the same scan.pcd as the held run of sim_app_writes_outputs.
  add_test(NAME sim_app_large_station_needs_stream
           COMMAND pcl_spinrec_simulate_scan --preset large_station --out
                   ${CMAKE_CURRENT_BINARY_DIR}/simulate_scan_station)
  set_tests_properties(sim_app_large_station_needs_stream PROPERTIES LABELS "integration"
                       PASS_REGULAR_EXPRESSION "114.3M rays would need about 8.0 GB in memory; give --stream")
  add_test(NAME sim_app_stream_without_scan_formats
           COMMAND pcl_spinrec_simulate_scan --preset case2 --stream --scan-formats ptx --out
                   ${CMAKE_CURRENT_BINARY_DIR}/simulate_scan_stream_ptx)
  set_tests_properties(sim_app_stream_without_scan_formats PROPERTIES LABELS "integration"
                       PASS_REGULAR_EXPRESSION "--stream writes scan.pcd only")
  add_test(NAME sim_app_streamed_case2
           COMMAND pcl_spinrec_simulate_scan --preset case2 --resolution-factor 0.3 --seed 5 -q
                   --stream --out ${CMAKE_CURRENT_BINARY_DIR}/simulate_scan_case2_streamed)
  set_tests_properties(sim_app_streamed_case2 PROPERTIES LABELS "integration"
                       PASS_REGULAR_EXPRESSION "scan mesh: none" FIXTURES_SETUP sim_app_streamed)
  add_test(NAME sim_app_streamed_equals_held
           COMMAND ${CMAKE_COMMAND} -E compare_files ${_sim_out}/scan.pcd
                   ${CMAKE_CURRENT_BINARY_DIR}/simulate_scan_case2_streamed/scan.pcd)
  set_tests_properties(sim_app_streamed_equals_held PROPERTIES LABELS "integration"
                       FIXTURES_REQUIRED "sim_app_out;sim_app_streamed")
  add_test(NAME sim_app_missing_model
           COMMAND pcl_spinrec_simulate_scan --preset room --add-model /nonexistent/part.off --out
                   ${CMAKE_CURRENT_BINARY_DIR}/simulate_scan_missing)
  set_tests_properties(sim_app_missing_model PROPERTIES LABELS "integration"
                       PASS_REGULAR_EXPRESSION "/nonexistent/part.off' does not exist")
endif()
pcl_spinrec_add_test(test_sim_cpu_independence SOURCES test_simulator_cpu_independence.cpp LABELS adapter)
