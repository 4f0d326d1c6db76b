#pragma once

#include <string>

namespace pcl_spinrec::test {

/// Names a typed test's instantiations 0, 1, 2, ... as GoogleTest does by default. Passed as
/// TYPED_TEST_SUITE's third argument: without it the macro's variadic part is empty, which
/// clang's -Wpedantic reports (-Wgnu-zero-variadic-macro-arguments) in the sanitizer build.
struct TypeIndexNames {
  template <typename T>
  static std::string GetName(int index) {
    return std::to_string(index);
  }
};

}  // namespace pcl_spinrec::test
