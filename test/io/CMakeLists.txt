# Tests of mesh/cloud I/O: formats on real data and written files, bad input, conversions.
pcl_spinrec_add_test(test_mesh_io_formats SOURCES test_mesh_formats.cpp LABELS adapter)
pcl_spinrec_add_test(test_mesh_io_bad_input SOURCES test_mesh_bad_input.cpp LABELS adapter)
pcl_spinrec_add_test(test_mesh_io_conversions SOURCES test_mesh_conversions.cpp LABELS adapter)
pcl_spinrec_add_test(test_ascii_clouds SOURCES test_ascii_clouds.cpp LABELS adapter)
pcl_spinrec_add_test(test_scanner_formats SOURCES test_scanner_formats.cpp LABELS adapter)
pcl_spinrec_add_test(test_e57 SOURCES test_e57.cpp LABELS adapter)
pcl_spinrec_add_test(test_grid_window SOURCES test_grid_window.cpp LABELS adapter)
