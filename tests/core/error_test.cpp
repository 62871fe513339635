#include "genzi/core/error.h"

#include <gtest/gtest.h>

namespace genzi {

TEST(Error, MessageNamesFileFieldValueAndExpectation) {
  const Error e("bad shape", {.file = "a.npz", .field = "v_template", .value = "(3,)", .expected = "(N, 3)"});
  EXPECT_STREQ(e.what(), "a.npz: 'v_template': bad shape (found (3,)) (expected (N, 3))");
}

TEST(Error, WithFileKeepsExistingContext) {
  const Error inner("truncated", {.field = "header"});
  const Error outer = inner.with_file("m.safetensors");
  EXPECT_EQ(outer.context().file, "m.safetensors");
  EXPECT_EQ(outer.context().field, "header");
  EXPECT_EQ(outer.with_file("other").context().file, "m.safetensors");
}

TEST(Error, RequireThrowsOnlyOnFalse) {
  EXPECT_NO_THROW(require(true, "never"));
  EXPECT_THROW(require(false, "always"), Error);
}

}  // namespace genzi
