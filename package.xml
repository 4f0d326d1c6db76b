<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>pcl_spinrec</name>
  <version>0.1.0</version>
  <description>
    Spin-image object recognition in terrestrial laser scans for the Point Cloud Library:
    normal averaging, fast-marching uniform resampling, Haar multiresolution spin images,
    planar-region point filtering, geometric-consistency grouping, verification and ICP.
  </description>
  <maintainer email="maintainers@pcl-spinrec.invalid">pcl_spinrec maintainers</maintainer>
  <license>BSD-3-Clause</license>

  <buildtool_depend>cmake</buildtool_depend>

  <depend>libpcl-all-dev</depend>
  <depend>eigen</depend>
  <depend>boost</depend>
  <depend>flann</depend>
  <depend>nlohmann-json-dev</depend>
  <!-- Embree 3 (Debian libembree-dev, ray casting in the scan simulator) has no rosdep key we
       know of: scripts/install_deps.sh installs it. -->

  <test_depend>gtest</test_depend>

  <export>
    <build_type>cmake</build_type>
  </export>
</package>
