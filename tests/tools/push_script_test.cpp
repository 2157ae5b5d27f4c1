// Push scripts parsed from text: what is accepted, and errors that name the
// file, line and key whatever the text.
#include "mbc/push/push_script.h"

#include <string>

#include <gtest/gtest.h>

namespace {

std::string Error(const std::string& text) {
  try {
    mbc::push::ParsePushScript(text, "p.yaml");
  } catch (const mbc::push::PushScriptError& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(PushScriptText, ParsesLikeTheFile) {
  const auto pushes = mbc::push::ParsePushScript(
      "pushes:\n  - {start_s: 2.0, duration_s: 0.2, force_n: [0, 50, 0], body: pelvis}\n", "p.yaml");
  ASSERT_EQ(pushes.size(), 1u);
  EXPECT_EQ(pushes[0].start_s, 2.0);
  EXPECT_EQ(pushes[0].duration_s, 0.2);
  EXPECT_EQ(pushes[0].force_n[1], 50.0);
  EXPECT_EQ(pushes[0].body, "pelvis");
  EXPECT_TRUE(mbc::push::CheckPush(pushes[0]).empty());
}

// A list or a mapping used as a key once escaped as yaml-cpp's own "bad
// conversion" exception, which named neither the file nor the key.
TEST(PushScriptText, NonScalarKeysAreErrorsThatNameTheFile) {
  EXPECT_EQ(Error("? [pushes]\n: []\n"), "p.yaml:1: (key): a key must be a plain name");
  EXPECT_EQ(Error("pushes:\n  - {? {a: 1} : 2, force_n: [1, 0, 0]}\n"),
            "p.yaml:2: pushes[0].(key): a key must be a plain name");
}

TEST(PushScriptText, YamlErrorsNameTheLine) {
  EXPECT_EQ(Error("pushes:\n  - {force_n: [1, 0, 0]\n").rfind("p.yaml:", 0), 0u);
}

}  // namespace
