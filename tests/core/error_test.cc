// InputError's one-line promise: the command line prints the message as the one line of an exit
// code 2, so no message may break it (the fuzz targets found yaml-cpp's and MuJoCo's that did).
#include "quadstep/core/error.h"

#include <gtest/gtest.h>

namespace quadstep {
namespace {

TEST(InputError, EveryMessageIsOneLine) {
  // MuJoCo's XML errors: two lines and a trailing break.
  EXPECT_EQ(InputError("hyq.xml: MuJoCo: XML Error: problem reading attribute 'rgba'\n"
                       "Element 'geom', line 5\n")
                .what(),
            std::string("hyq.xml: MuJoCo: XML Error: problem reading attribute 'rgba'; "
                        "Element 'geom', line 5"));
  // yaml-cpp quotes the offending character back, here a line break.
  EXPECT_EQ(
      std::string(InputError("t.yaml:4: malformed YAML: unknown escape character: \n").what()),
      "t.yaml:4: malformed YAML: unknown escape character:");
  // A value with a tab, a carriage return and a bell in it.
  EXPECT_EQ(std::string(InputError("x: 'a\tb\rc\x07'").what()), "x: 'a\\tb\\rc\\x07'");
  const std::string plain = "file.yaml:3: boxes[0].size: must be positive";
  EXPECT_EQ(InputError(plain).what(), plain);
  EXPECT_EQ(std::string(InputError("").what()), "");
}

TEST(InputError, ThrowInputErrorKeepsTheFormatOnOneLine) {
  try {
    throw_input_error("t.yaml", 2, "name", "'a\nb' is used twice");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()), "t.yaml:2: name: 'a; b' is used twice");
  }
}

}  // namespace
}  // namespace quadstep
