# Tests of the simulation stage (issue 5). Inputs are small: reduced resolution factors only.
pcl_spinrec_add_test(test_sim_procedural_models SOURCES test_procedural_models.cpp LABELS adapter)
pcl_spinrec_add_test(test_sim_scan_simulator SOURCES test_scan_simulator.cpp LABELS adapter)
pcl_spinrec_add_test(test_sim_simulated_scene SOURCES test_simulated_scene.cpp LABELS integration)
