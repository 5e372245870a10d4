// DSRSIC_CHECK / detail::throw_invalid (dsrsic/detail/check.hpp): the message is the concatenation of its
// parts followed by "[<file base name>:<line>]" -- never the absolute path of the build tree.
#include <gtest/gtest.h>

#include <stdexcept>
#include <string>

#include "dsrsic/detail/check.hpp"
#include "dsrsic/geometry.hpp"

namespace {

using dsrsic::detail::base_name;

template <class F>
std::string message_of(F f) {
  try {
    f();
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  ADD_FAILURE() << "no std::invalid_argument thrown";
  return {};
}

static_assert(base_name("/abs/build dir/cpp/src/options.cpp")[0] == 'o', "base_name is constexpr");

TEST(Check, BaseNameStripsEveryDirectory) {
  EXPECT_STREQ(base_name("/home/ci/build/cpp/src/options.cpp"), "options.cpp");
  EXPECT_STREQ(base_name("C:\\build\\cpp\\src\\grid.cpp"), "grid.cpp");
  EXPECT_STREQ(base_name("relative/geometry.cpp"), "geometry.cpp");
  EXPECT_STREQ(base_name("plain.cpp"), "plain.cpp");
  EXPECT_STREQ(base_name(""), "");
}

TEST(Check, ThrowInvalidConcatenatesPartsAndLocation) {
  const std::string msg =
      message_of([] { dsrsic::detail::throw_invalid("f.cpp", 7, "n_sensors: expected >= ", 1, ", got ", -2.5); });
  EXPECT_EQ(msg, "n_sensors: expected >= 1, got -2.5 [f.cpp:7]");
}

TEST(Check, MacroThrowsOnlyWhenConditionFailsWithBaseName) {
  EXPECT_NO_THROW(DSRSIC_CHECK(1 + 1 == 2, "never"));
  const int line = __LINE__ + 1;
  const std::string msg = message_of([] { DSRSIC_CHECK(2 < 1, "arg: expected 2 < 1, got ", 2); });
  EXPECT_EQ(msg, "arg: expected 2 < 1, got 2 [test_check.cpp:" + std::to_string(line) + "]");
}

TEST(Check, LibraryMessagesCarryNoPath) {
  // a check inside the compiled library (geometry.cpp, built from an absolute path by CMake)
  const std::string msg = message_of([] { dsrsic::Ula bad(0, 0.1, 0.2); (void)bad; });
  EXPECT_EQ(msg.rfind("n_sensors:", 0), 0u) << msg;
  EXPECT_NE(msg.find(" [geometry.cpp:"), std::string::npos) << msg;
  EXPECT_EQ(msg.find('/'), std::string::npos) << msg;
  EXPECT_EQ(msg.find('\\'), std::string::npos) << msg;
}

}  // namespace
