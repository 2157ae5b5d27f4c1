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
      "pushes:\n  - {start_s: 2.0, duration_s: 0.2, force_n: [0, 50, 0], body: pelvis}\n",
      "p.yaml");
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
  EXPECT_EQ(Error("? [pushes]\n: []\n"), "p.yaml:1: (key): [pushes]: a key must be a plain name");
  EXPECT_EQ(Error("pushes:\n  - {? {a: 1} : 2, force_n: [1, 0, 0]}\n"),
            "p.yaml:2: pushes[0].(key): {a: 1}: a key must be a plain name");
}

TEST(PushScriptText, YamlErrorsNameTheLine) {
  const std::string e = Error("pushes:\n  - {force_n: [1, 0, 0]\n");
  EXPECT_EQ(e.rfind("p.yaml:", 0), 0u) << e;
  EXPECT_NE(e.find(": (document): "), std::string::npos) << e;
  EXPECT_NE(e.find(": invalid YAML: "), std::string::npos) << e;
}

// Every refusal, in the one format FILE:LINE: key: value: reason.
TEST(PushScriptText, BadValuesNameFileLineKeyAndValue) {
  EXPECT_EQ(Error("- 1\n"), "p.yaml:1: (document): [1]: must be a mapping");
  EXPECT_EQ(Error(""), "p.yaml:1: (document): (empty): must be a mapping");
  EXPECT_EQ(Error("pushs: []\n"), "p.yaml:1: pushs: []: unknown key (expected one of: pushes)");
  EXPECT_EQ(Error("pushes: 3\n"), "p.yaml:1: pushes: 3: must be a list");
  EXPECT_EQ(Error("pushes:\n  - 3\n"), "p.yaml:2: pushes[0]: 3: must be a mapping");
  EXPECT_EQ(Error("pushes:\n  - {duration_s: 0.1}\n"),
            "p.yaml:2: pushes[0].force_n: (missing): missing required key");
  EXPECT_EQ(Error("pushes:\n  - {force_n: [1, 0, 0], duration_s: 0}\n"),
            "p.yaml:2: pushes[0].duration_s: 0: must be > 0");
  EXPECT_EQ(Error("pushes:\n  - {force_n: [1, 0, 0], duration_s: -1}\n"),
            "p.yaml:2: pushes[0].duration_s: -1: must be > 0");
  EXPECT_EQ(Error("pushes:\n  - {force_n: [1, .inf, 0]}\n"),
            "p.yaml:2: pushes[0].force_n[1]: .inf: must be finite");
  EXPECT_EQ(Error("pushes:\n  - {force_n: [1, 0]}\n"),
            "p.yaml:2: pushes[0].force_n: [1, 0]: must be a list of 3 numbers");
  EXPECT_EQ(Error("pushes:\n  - {force_n: [1, 0, 0], start_s: soon}\n"),
            "p.yaml:2: pushes[0].start_s: soon: must be a number");
  EXPECT_EQ(Error("pushes:\n  - {force_n: [1, 0, 0], body: ''}\n"),
            "p.yaml:2: pushes[0].body: \"\": must be a non-empty string");
  EXPECT_EQ(Error("pushes:\n  - {force_n: [1, 0, 0], pont_m: [0, 0, 0]}\n"),
            "p.yaml:2: pushes[0].pont_m: [0, 0, 0]: unknown key (expected one of: start_s, "
            "duration_s, force_n, point_m, body)");
  EXPECT_EQ(Error("pushes:\n  - {force_n: [1, 0, 0], body: com, point_m: [0, 0, 1]}\n"),
            "p.yaml:2: pushes[0].point_m: [0, 0, 1]: must be omitted with body: com (the push "
            "acts at the robot's centre of mass)");
}

TEST(PushScriptText, BodyComIsTheRobotsCentreOfMass) {
  const auto pushes =
      mbc::push::ParsePushScript("pushes:\n  - {force_n: [0, 80, 0], body: com}\n", "p.yaml");
  ASSERT_EQ(pushes.size(), 1u);
  EXPECT_EQ(pushes[0].body, "com");
  EXPECT_TRUE(mbc::push::CheckPush(pushes[0]).empty());
  // mbc push --body com --point ...: a point is refused before anything is sent.
  mbc::push::PushSpec p = pushes[0];
  p.point_m = {0, 0, 0.1};
  EXPECT_NE(mbc::push::CheckPush(p), "");
}

}  // namespace
