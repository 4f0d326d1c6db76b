pcl_spinrec_add_test(test_similarity CORE_ONLY SOURCES test_similarity.cpp LABELS core)
pcl_spinrec_add_test(test_stacked_correspondences CORE_ONLY SOURCES test_stacked_correspondences.cpp
                     LABELS core)
pcl_spinrec_add_test(test_grouping_verification CORE_ONLY SOURCES test_grouping_verification.cpp
                     LABELS core)
pcl_spinrec_add_test(test_recognizer_real SOURCES test_recognizer_real.cpp LABELS integration)
pcl_spinrec_add_test(test_recognizer_bad_input SOURCES test_recognizer_bad_input.cpp LABELS integration)
pcl_spinrec_add_test(test_recognizer_sim SOURCES test_recognizer_sim.cpp EVALUATION LABELS integration slow)
pcl_spinrec_add_test(test_consistency_grouping_adapter SOURCES test_consistency_grouping_adapter.cpp LABELS adapter)
pcl_spinrec_add_test(test_spin_image_recognition SOURCES test_spin_image_recognition.cpp LABELS adapter)
pcl_spinrec_add_test(test_recognizer_bunny SOURCES test_recognizer_bunny.cpp EVALUATION LABELS integration slow)
pcl_spinrec_add_test(test_view_direction CORE_ONLY SOURCES test_view_direction.cpp LABELS core)
pcl_spinrec_add_test(test_recognizer_chef SOURCES test_recognizer_chef.cpp LABELS integration slow)
if(TARGET test_recognizer_chef)  # the PCL tutorial peer it compares with, shared with bench/
  target_include_directories(test_recognizer_chef PRIVATE ${PROJECT_SOURCE_DIR}/bench)
endif()
pcl_spinrec_add_test(test_symmetry SOURCES test_symmetry.cpp LABELS core)
pcl_spinrec_add_test(test_enclosed_samples SOURCES test_enclosed_samples.cpp LABELS core)
pcl_spinrec_add_test(test_planar_recognition SOURCES test_planar_recognition.cpp LABELS integration)
pcl_spinrec_add_test(test_planar_case3_recognition SOURCES test_planar_case3_recognition.cpp LABELS integration slow)
pcl_spinrec_add_test(test_sparse_model_cloud SOURCES test_sparse_model_cloud.cpp LABELS integration)
pcl_spinrec_add_test(test_recognizer_ycb SOURCES test_recognizer_ycb.cpp EVALUATION LABELS integration slow)
pcl_spinrec_add_test(test_parts_list SOURCES test_parts_list.cpp LABELS integration)
pcl_spinrec_add_test(test_parts_list_preset SOURCES test_parts_list_preset.cpp EVALUATION LABELS integration slow)
pcl_spinrec_add_test(test_prepared_model SOURCES test_prepared_model.cpp LABELS "integration,slow")
pcl_spinrec_add_test(test_prepared_model_files SOURCES test_prepared_model_files.cpp
                     LABELS integration)
pcl_spinrec_add_test(test_evaluation SOURCES test_evaluation.cpp EVALUATION LABELS core)
pcl_spinrec_add_test(test_resolve_parameters CORE_ONLY SOURCES test_resolve_parameters.cpp LABELS core)
pcl_spinrec_add_test(test_line_of_sight_refine SOURCES test_line_of_sight_refine.cpp EVALUATION LABELS integration slow)
# Three recognitions of simulated case 1 (slow: Release only; the readers themselves run under
# the sanitizers in test_scanner_formats, test_e57 and the fuzz replays).
pcl_spinrec_add_test(test_scanner_scenes SOURCES test_scanner_scenes.cpp LABELS integration slow)
