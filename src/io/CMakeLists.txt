# Mesh and point-cloud I/O (PCL adapter library): our own parsers for PLY, OBJ, STL, OFF,
# legacy VTK and the scanner formats PTX, LAS and E57 (its XML section parsed by pugixml); PCL's
# PCD reader behind a header check; conversions to and from pcl::PolygonMesh.
target_sources(pcl_spinrec PRIVATE
  text_scan.cpp
  read_off_obj.cpp
  read_stl.cpp
  read_ply.cpp
  read_vtk.cpp
  read_ptx.cpp
  read_las.cpp
  read_e57.cpp
  e57_format.cpp
  cloud_fields.cpp
  io_common.cpp
  mesh_conversions.cpp
  mesh_winding.cpp
  organized_mesh.cpp
  mesh_io.cpp
  cloud_io.cpp
  write_ply.cpp
  write_scan.cpp
  write_e57.cpp)
