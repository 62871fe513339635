// Term names: unique, and each one is a key of the default config's weight tables (the trace uses the same names).
#include "genzi/lift/terms.h"

#include <gtest/gtest.h>

#include <set>
#include <string>

#include "genzi/core/config.h"

namespace genzi::lift {
namespace {

TEST(Terms, NamesAreUniqueConfigKeys) {
  const Config config = Config::defaults();
  std::set<std::string_view> names;
  for (const Term term : kAllTerms) {
    const std::string_view name = term_name(term);
    EXPECT_TRUE(names.insert(name).second) << name;
    for (const char* stage : {"stage0", "stage1"}) {
      EXPECT_TRUE(config.has("lift.weights." + std::string(stage) + "." + std::string(name))) << name;
    }
  }
  EXPECT_EQ(term_name(Term::view_count), "view_count");
  EXPECT_EQ(term_name(Term::scene_nocontact), "scene_nocontact");
  EXPECT_EQ(term_name(Term::joint3d), "joint3d");
}

}  // namespace
}  // namespace genzi::lift
