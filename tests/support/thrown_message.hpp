// The message of the exception a test's callable throws: what the tests of error messages compare.
#pragma once

#include <string>

namespace lans_test {

/// @brief The what() of the `Exception` that `f` throws, or "" when it throws none (another type
/// escapes, failing the test case).
template <class Exception, class F>
std::string thrown_message(F&& f) {
  try {
    f();
  } catch (const Exception& e) {
    return e.what();
  }
  return "";
}

}  // namespace lans_test
