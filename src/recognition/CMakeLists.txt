# Recognition stage (paper §3.2, Fig. 3): PCL-free core and the PCL-facing Recognizer.
target_sources(pcl_spinrec_core PRIVATE similarity.cpp correspondences.cpp grouping.cpp
                                        verification.cpp point_grid.cpp recognition.cpp pipeline.cpp
                                        symmetry.cpp resource_guard.cpp enclosed_samples.cpp
                                        stages/resolve_parameters.cpp stages/prepare_model.cpp
                                        stages/prepare_scene.cpp stages/match_model.cpp
                                        stages/refine_instances.cpp stages/model_cache.cpp
                                        stages/select_instances.cpp)
target_sources(pcl_spinrec PRIVATE recognizer.cpp parts_list.cpp)
