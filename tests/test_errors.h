#pragma once
// Asserting on what a genzi::Error names.
#include <gtest/gtest.h>

#include <functional>
#include <initializer_list>
#include <string>

#include "genzi/core/error.h"

namespace genzi::test {

// The message of the genzi::Error that `call` throws, or "" when it throws none.
inline std::string error_of(const std::function<void()>& call) {
  try {
    call();
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

// Expects `run` to throw a genzi::Error whose message contains every one of `parts`.
inline void expect_error(const std::function<void()>& run, std::initializer_list<std::string> parts) {
  try {
    run();
    ADD_FAILURE() << "no genzi::Error thrown; expected one mentioning " << *parts.begin();
  } catch (const Error& e) {
    const std::string what = e.what();
    for (const std::string& part : parts) EXPECT_NE(what.find(part), std::string::npos) << "'" << what << "' lacks '" << part << "'";
  }
}

}  // namespace genzi::test
