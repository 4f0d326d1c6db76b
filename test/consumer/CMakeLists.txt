# An outside project that uses the installed package, as a user's would.
cmake_minimum_required(VERSION 3.16)
project(spinrec_consumer LANGUAGES C CXX)
find_package(pcl_spinrec 0.1 REQUIRED)
add_executable(spinrec_consumer main.cpp)
target_link_libraries(spinrec_consumer PRIVATE pcl_spinrec::pcl_spinrec)
