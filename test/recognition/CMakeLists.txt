pcl_spinrec_add_test(test_similarity CORE_ONLY SOURCES test_similarity.cpp LABELS core)
pcl_spinrec_add_test(test_grouping_verification CORE_ONLY SOURCES test_grouping_verification.cpp
                     LABELS core)
pcl_spinrec_add_test(test_recognizer_real SOURCES test_recognizer_real.cpp LABELS integration)
pcl_spinrec_add_test(test_recognizer_sim SOURCES test_recognizer_sim.cpp LABELS integration slow)
pcl_spinrec_add_test(test_consistency_grouping_adapter SOURCES test_consistency_grouping_adapter.cpp LABELS adapter)
pcl_spinrec_add_test(test_spin_image_recognition SOURCES test_spin_image_recognition.cpp LABELS adapter)
pcl_spinrec_add_test(test_recognizer_bunny SOURCES test_recognizer_bunny.cpp LABELS integration slow)
pcl_spinrec_add_test(test_view_direction CORE_ONLY SOURCES test_view_direction.cpp LABELS core)
