#pragma once
// The message of the genzi::Error that `call` throws, or "" when it throws none, so a test can assert on
// what an error names.
#include <functional>
#include <string>

#include "genzi/core/error.h"

namespace genzi::test {

inline std::string error_of(const std::function<void()>& call) {
  try {
    call();
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

}  // namespace genzi::test
