// The strict YAML reader: each typed read against the text it is given, and
// the one error format FILE:LINE: key.path: value: reason for every refusal.
#include "mbc/yaml/reader.h"

#include <cmath>
#include <fstream>
#include <functional>
#include <string>

#include <gtest/gtest.h>

namespace mbc::yaml {
namespace {

// The message of the Error that read(root of text) throws, "(no error)" if none.
std::string ErrorOf(const std::string& text, const std::function<void(const Value&)>& read) {
  try {
    Guard("f.yaml", [&] { read(Document::Parse(text, "f.yaml").root()); });
  } catch (const Error& e) {
    return e.what();
  }
  return "(no error)";
}

Value Root(const std::string& text) { return Document::Parse(text, "f.yaml").root(); }

TEST(YamlReader, ErrorPartsAndFormat) {
  const Error e("a.yaml", 7, "plates.left.friction", "-0.2", "must be >= 0");
  EXPECT_STREQ(e.what(), "a.yaml:7: plates.left.friction: -0.2: must be >= 0");
  EXPECT_EQ(e.line(), 7);
  EXPECT_EQ(e.key(), "plates.left.friction");
  EXPECT_EQ(e.value(), "-0.2");
  EXPECT_EQ(e.reason(), "must be >= 0");
  EXPECT_STREQ(Error("a.yaml", 0, "", "", "cannot open x").what(), "a.yaml: cannot open x");
}

TEST(YamlReader, NumbersWithRanges) {
  const Map m = Root("a: 0.5\nb: -3\nc: 1e-3\n").Mapping({"a", "b", "c"});
  EXPECT_EQ(m.Required("a").Number(Range::Closed(0, 1)), 0.5);
  EXPECT_EQ(m.Required("b").Number(), -3.0);
  EXPECT_EQ(m.Required("c").Number(Range::AboveUpTo(0, 0.1)), 1e-3);
  auto number = [](const std::string& text, const Range& r) {
    return ErrorOf(text, [&](const Value& v) { v.Mapping({"x"}).Required("x").Number(r); });
  };
  EXPECT_EQ(number("x: 1.5\n", Range::Closed(0, 1)), "f.yaml:1: x: 1.5: must be in [0, 1]");
  EXPECT_EQ(number("\nx: 0\n", Range::Above(0)), "f.yaml:2: x: 0: must be > 0");
  EXPECT_EQ(number("x: -1\n", Range::AtLeast(0)), "f.yaml:1: x: -1: must be >= 0");
  EXPECT_EQ(number("x: 0\n", Range::AboveUpTo(0, 0.1)), "f.yaml:1: x: 0: must be in (0, 0.1]");
  EXPECT_EQ(number("x: 0.2\n", Range::AboveUpTo(0, 0.1)), "f.yaml:1: x: 0.2: must be in (0, 0.1]");
  // Range ends are included or not exactly as said.
  EXPECT_EQ(number("x: 1\n", Range::Closed(0, 1)), "(no error)");
  EXPECT_EQ(number("x: 0.1\n", Range::AboveUpTo(0, 0.1)), "(no error)");
  EXPECT_EQ(number("x: .nan\n", Range::Any()), "f.yaml:1: x: .nan: must be finite");
  EXPECT_EQ(number("x: -.inf\n", Range::Any()), "f.yaml:1: x: -.inf: must be finite");
  EXPECT_EQ(number("x: small\n", Range::Any()), "f.yaml:1: x: small: must be a number");
  EXPECT_EQ(number("x: 1.0abc\n", Range::Any()), "f.yaml:1: x: 1.0abc: must be a number");
  EXPECT_EQ(number("x: [1]\n", Range::Any()), "f.yaml:1: x: [1]: must be a number");
  EXPECT_EQ(number("x: {a: 1}\n", Range::Any()), "f.yaml:1: x: {a: 1}: must be a number");
  EXPECT_EQ(number("x:\n", Range::Any()), "f.yaml:1: x: (empty): must be a number");
  EXPECT_EQ(number("x: ''\n", Range::Any()), "f.yaml:1: x: \"\": must be a number");
}

TEST(YamlReader, Integers) {
  const Map m = Root("n: 42\n").Mapping({"n", "m"});
  EXPECT_EQ(m.Required("n").Integer(Range::Closed(1, 100)), 42);
  auto integer = [](const std::string& text) {
    return ErrorOf(
        text, [](const Value& v) { v.Mapping({"n"}).Required("n").Integer(Range::AtLeast(1)); });
  };
  EXPECT_EQ(integer("n: 1.5\n"), "f.yaml:1: n: 1.5: must be an integer");
  EXPECT_EQ(integer("n: 0\n"), "f.yaml:1: n: 0: must be >= 1");
  EXPECT_EQ(integer("n: 99999999999999999999999\n"),
            "f.yaml:1: n: 99999999999999999999999: must be an integer");
}

TEST(YamlReader, VectorsOfNNumbers) {
  const Map m = Root("v: [1, 2.5, -3]\n").Mapping({"v"});
  const std::array<double, 3> v = m.Required("v").Vector<3>();
  EXPECT_EQ(v[0], 1.0);
  EXPECT_EQ(v[1], 2.5);
  EXPECT_EQ(v[2], -3.0);
  auto vec = [](const std::string& text) {
    return ErrorOf(
        text, [](const Value& r) { r.Mapping({"v"}).Required("v").Vector<3>(Range::AtLeast(0)); });
  };
  EXPECT_EQ(vec("v: [1, 2]\n"), "f.yaml:1: v: [1, 2]: must be a list of 3 numbers");
  EXPECT_EQ(vec("v: 3\n"), "f.yaml:1: v: 3: must be a list of 3 numbers");
  EXPECT_EQ(vec("v: [1, .nan, 2]\n"), "f.yaml:1: v[1]: .nan: must be finite");
  EXPECT_EQ(vec("v:\n  - 1\n  - 2\n  - -4\n"), "f.yaml:4: v[2]: -4: must be >= 0");
  EXPECT_EQ(vec("v: [1, [2], 3]\n"), "f.yaml:1: v[1]: [2]: must be a number");
}

TEST(YamlReader, BoolsStringsAndChoices) {
  enum class Color { kRed, kGreen, kBlue };
  const Map m = Root("t: true\nf: false\ns: hello\nc: green\n").Mapping({"t", "f", "s", "c"});
  EXPECT_TRUE(m.Required("t").Bool());
  EXPECT_FALSE(m.Required("f").Bool());
  EXPECT_EQ(m.Required("s").String(), "hello");
  const std::vector<std::pair<std::string, Color>> colors = {
      {"red", Color::kRed}, {"green", Color::kGreen}, {"blue", Color::kBlue}};
  EXPECT_EQ(m.Required("c").Choice(colors), Color::kGreen);
  auto read = [](const std::string& text, const std::function<void(const Value&)>& f) {
    return ErrorOf(text, [&](const Value& r) { f(r.Mapping({"x"}).Required("x")); });
  };
  EXPECT_EQ(read("x: yes\n", [](const Value& v) { v.Bool(); }),
            "f.yaml:1: x: yes: must be true or false");
  EXPECT_EQ(read("x: 1\n", [](const Value& v) { v.Bool(); }),
            "f.yaml:1: x: 1: must be true or false");
  EXPECT_EQ(read("x: ''\n", [](const Value& v) { v.String(); }),
            "f.yaml:1: x: \"\": must be a non-empty string");
  EXPECT_EQ(read("x: [a]\n", [](const Value& v) { v.String(); }),
            "f.yaml:1: x: [a]: must be a non-empty string");
  EXPECT_EQ(read("x: pink\n", [&](const Value& v) { v.Choice(colors); }),
            "f.yaml:1: x: pink: must be red, green or blue");
  const std::vector<std::pair<std::string, Color>> two = {{"red", Color::kRed},
                                                          {"blue", Color::kBlue}};
  EXPECT_EQ(read("x: {a: b}\n", [&](const Value& v) { v.Choice(two); }),
            "f.yaml:1: x: {a: b}: must be red or blue");
}

TEST(YamlReader, RequiredOptionalAndUnknownKeys) {
  const Map m = Root("a: 1\nb: null\n").Mapping({"a", "b", "c"});
  EXPECT_TRUE(m.Has("a"));
  EXPECT_TRUE(m.Optional("b").present());
  EXPECT_TRUE(m.Optional("b").null());
  EXPECT_FALSE(m.Optional("c").present());
  EXPECT_FALSE(m.Optional("c").null());
  EXPECT_THROW(m.Optional("d"), std::logic_error);  // not a key the mapping was read with
  EXPECT_EQ(ErrorOf("a: 1\n\nb: 2\n",
                    [](const Value& v) {
                      v.Mapping({"a", "b", "c"}).Required("c");
                    }),
            "f.yaml:1: c: (missing): missing required key");
  // A nested mapping's missing key is named by its path at the mapping's line.
  EXPECT_EQ(ErrorOf("top:\n  inner:\n    a: 1\n",
                    [](const Value& v) {
                      v.Mapping({"top"})
                          .Required("top")
                          .Mapping({"inner"})
                          .Required("inner")
                          .Mapping({"a", "b"})
                          .Required("b");
                    }),
            "f.yaml:3: top.inner.b: (missing): missing required key");
  EXPECT_EQ(ErrorOf("a: 1\nforces:\n  w: 0.1\n  wieght: 3\n",
                    [](const Value& v) {
                      v.Mapping({"a", "forces"}).Required("forces").Mapping({"w", "epsilon"});
                    }),
            "f.yaml:4: forces.wieght: 3: unknown key (expected one of: w, epsilon)");
  EXPECT_EQ(ErrorOf("a: 1\nb: 2\na: 3\n",
                    [](const Value& v) {
                      v.Mapping({"a", "b"});
                    }),
            "f.yaml:3: a: 3: repeated key (first on line 1)");
}

TEST(YamlReader, NonScalarKeysAndWrongShapes) {
  EXPECT_EQ(ErrorOf("? [x]\n: 1\n", [](const Value& v) { v.Mapping({"x"}); }),
            "f.yaml:1: (key): [x]: a key must be a plain name");
  EXPECT_EQ(ErrorOf("p: {? {a: 1} : 2}\n",
                    [](const Value& v) { v.Mapping({"p"}).Required("p").Mapping({"a"}); }),
            "f.yaml:1: p.(key): {a: 1}: a key must be a plain name");
  EXPECT_EQ(ErrorOf("- 1\n- 2\n", [](const Value& v) { v.Mapping({"x"}); }),
            "f.yaml:1: (document): [1, 2]: must be a mapping");
  EXPECT_EQ(ErrorOf("", [](const Value& v) { v.Mapping({"x"}); }),
            "f.yaml:1: (document): (empty): must be a mapping");
  EXPECT_TRUE(Root("").null());
  EXPECT_EQ(ErrorOf("l: 3\n", [](const Value& v) { v.Mapping({"l"}).Required("l").List(); }),
            "f.yaml:1: l: 3: must be a list");
  const std::vector<Value> items = Root("l:\n  - a\n  - b\n").Mapping({"l"}).Required("l").List();
  ASSERT_EQ(items.size(), 2u);
  EXPECT_EQ(items[1].path(), "l[1]");
  EXPECT_EQ(items[1].line(), 3);
  EXPECT_EQ(items[1].String(), "b");
}

TEST(YamlReader, SyntaxErrorsNameTheLine) {
  try {
    Document::Parse("a: 1\nb: {c: 2\n", "f.yaml");
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(e.file(), "f.yaml");
    EXPECT_GE(e.line(), 2);
    EXPECT_EQ(e.key(), "(document)");
    EXPECT_EQ(std::string(e.what()).rfind("f.yaml:", 0), 0u) << e.what();
    EXPECT_EQ(e.reason().rfind("invalid YAML: ", 0), 0u) << e.what();
  }
  try {
    Document::Parse("a: [1\n", "f.yaml");
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(std::string(e.what()).rfind("f.yaml:", 0), 0u) << e.what();
  }
}

TEST(YamlReader, ValuesPrintOnOneLine) {
  EXPECT_EQ(
      ErrorOf("x: \"a\\nb\"\n", [](const Value& v) { v.Mapping({"x"}).Required("x").Number(); }),
      "f.yaml:1: x: a\\nb: must be a number");
  const std::string longer(200, 'z');
  const std::string e = ErrorOf("x: " + longer + "\n",
                                [](const Value& v) { v.Mapping({"x"}).Required("x").Number(); });
  EXPECT_LT(e.size(), 120u) << e;
  EXPECT_NE(e.find("zzz...: must be a number"), std::string::npos) << e;
}

TEST(YamlReader, FilesAndTheGuard) {
  const std::string path = ::testing::TempDir() + "yaml_reader_test.yaml";
  std::ofstream(path) << "a: 2\n";
  EXPECT_EQ(Document::Load(path, "test file").root().Mapping({"a"}).Required("a").Number(), 2.0);
  try {
    Document::Load("/nonexistent/x.yaml", "test file");
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_STREQ(e.what(), "/nonexistent/x.yaml: cannot open test file");
  }
  // A yaml-cpp exception let out by a reader becomes an Error naming the file.
  const std::string e = ErrorOf("a: 1\n", [](const Value&) {
    YAML::Node n = YAML::Load("k: v");
    (void)n["k"].as<double>();
  });
  EXPECT_EQ(e.rfind("f.yaml:", 0), 0u) << e;
  EXPECT_NE(e.find("YAML error"), std::string::npos) << e;
}

}  // namespace
}  // namespace mbc::yaml
