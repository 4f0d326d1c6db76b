// The one source of pcl_spinrec_test_pch, the target that compiles test/support/test_pch.h for
// the tests to reuse (test/CMakeLists.txt). It has no tests of its own; it is never run.
