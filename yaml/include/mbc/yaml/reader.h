#pragma once
// The one strict reader of mbc's YAML configuration files (controller
// parameters, scenarios, push scripts, fault files). Every problem is an
// Error whose what() reads
//     FILE:LINE: key.path: value: reason
// e.g. "scenario.yaml:7: plates.left.friction: -0.2: must be >= 0". Unknown,
// duplicate and non-scalar keys are errors; no yaml-cpp exception escapes.
// Start-up code only: this allocates and throws.

#include <array>
#include <cstddef>
#include <functional>
#include <initializer_list>
#include <limits>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include <yaml-cpp/yaml.h>

namespace mbc::yaml {

/// A bad configuration file. what() is "FILE:LINE: KEY: VALUE: REASON"; a file
/// that cannot be read has no line, key or value ("FILE: REASON").
class Error : public std::runtime_error {
 public:
  Error(std::string file, int line, std::string key, std::string value, std::string reason);
  const std::string& file() const { return file_; }
  int line() const { return line_; }  ///< 1-based; 0 = none
  const std::string& key() const { return key_; }
  const std::string& value() const { return value_; }
  const std::string& reason() const { return reason_; }

 private:
  std::string file_;
  int line_;
  std::string key_;
  std::string value_;
  std::string reason_;
};

/// An interval of allowed numbers, for Value::Number and Value::Vector.
struct Range {
  double lo = -std::numeric_limits<double>::infinity();
  double hi = std::numeric_limits<double>::infinity();
  bool lo_open = false;  ///< lo itself excluded
  bool hi_open = false;  ///< hi itself excluded

  static Range Any() { return {}; }
  static Range Closed(double lo, double hi) { return {lo, hi, false, false}; }    ///< [lo, hi]
  static Range AtLeast(double lo) { return {lo, Any().hi, false, false}; }        ///< >= lo
  static Range Above(double lo) { return {lo, Any().hi, true, false}; }           ///< > lo
  static Range AboveUpTo(double lo, double hi) { return {lo, hi, true, false}; }  ///< (lo, hi]
  bool Contains(double x) const;
  /// The reason of a number outside: "must be >= 0", "must be in (0, 0.1]".
  std::string Describe() const;
};

class Map;

/// One node of a document, with where it is (file, line, dotted key path).
/// May be absent (an optional key not given): present() is false, and every
/// typed read of it is a "missing required key" error.
class Value {
 public:
  bool present() const { return present_; }
  /// Present and null (`key:` or `key: null`).
  bool null() const { return present_ && node_.IsNull(); }
  /// Present and a list.
  bool is_list() const { return present_ && node_.IsSequence(); }
  const std::string& path() const { return path_; }
  int line() const { return line_; }
  /// The value as written, on one line: a scalar's text, a list or mapping in
  /// flow style, "(empty)" for null, "(missing)" when absent.
  std::string Text() const;

  /// Throws Error naming this value with `reason`.
  [[noreturn]] void Fail(const std::string& reason) const;

  /// A finite number within `range`.
  double Number(const Range& range = Range::Any()) const;
  /// An integer within `range`.
  long long Integer(const Range& range = Range::Any()) const;
  /// A list of exactly N numbers, each finite and within `range`.
  template <std::size_t N>
  std::array<double, N> Vector(const Range& range = Range::Any()) const {
    std::array<double, N> v{};
    Numbers(N, range, v.data());
    return v;
  }
  /// `true` or `false` (nothing else: not yes, on, 1).
  bool Bool() const;
  /// A non-empty scalar's text.
  std::string String() const;
  /// Any scalar's text (may be empty).
  std::string Scalar() const;
  /// The value of the name this scalar spells; otherwise "must be A, B or C".
  template <class E>
  E Choice(const std::vector<std::pair<std::string, E>>& names) const {
    const std::string s = RequireScalar("must be " + ChoiceList(names));
    for (const auto& n : names) {
      if (s == n.first) return n.second;
    }
    Fail("must be " + ChoiceList(names));
  }
  /// The elements of a list; element i has the path "PATH[i]".
  std::vector<Value> List() const;
  /// This value as a mapping whose keys are all among `keys`. Throws for a
  /// value that is not a mapping, and for an unknown, repeated or non-scalar key.
  Map Mapping(std::initializer_list<const char*> keys) const;
  /// As Mapping, with the keys given at run time.
  Map Mapping(const std::vector<std::string>& keys) const;
  /// A mapping whose keys are names the file chooses (joint names, package
  /// names): its (key, value) pairs in file order, each value with the path
  /// "PATH.KEY". Throws for a value that is not a mapping, and for a repeated
  /// or non-scalar key.
  std::vector<std::pair<std::string, Value>> Entries() const;

 private:
  friend class Map;
  friend class Document;
  Value(std::string file, std::string path, const YAML::Node& node, int line, bool present);
  std::string RequireScalar(const std::string& reason) const;
  /// Calls visit(key, value, key's line) for each entry of a mapping.
  void ForEachEntry(const std::function<void(const std::string&, Value, int)>& visit) const;
  void Numbers(std::size_t n, const Range& range, double* out) const;
  template <class E>
  static std::string ChoiceList(const std::vector<std::pair<std::string, E>>& names) {
    std::string list;
    for (std::size_t i = 0; i < names.size(); ++i) {
      if (i > 0) list += i + 1 == names.size() ? " or " : ", ";
      list += names[i].first;
    }
    return list;
  }

  std::string file_;
  std::string path_;
  YAML::Node node_;
  int line_ = 0;
  bool present_ = false;
};

/// A mapping whose keys were checked against its allowed keys.
class Map {
 public:
  /// The value of `key`; a "missing required key" error when absent.
  Value Required(const std::string& key) const;
  /// The value of `key`, absent (present() false) when not given.
  Value Optional(const std::string& key) const;
  bool Has(const std::string& key) const { return Optional(key).present(); }
  /// The mapping itself (its path, line and text).
  const Value& self() const { return self_; }

 private:
  friend class Value;
  explicit Map(Value self) : self_(std::move(self)) {}
  Value self_;
  std::vector<std::string> allowed_;
  std::vector<std::pair<std::string, Value>> entries_;
};

/// A parsed YAML document.
class Document {
 public:
  /// Parses `text`; `file` names it in messages. A syntax error is an Error
  /// at its line, key "(document)", value the offending line.
  static Document Parse(const std::string& text, const std::string& file);
  /// Reads and parses a file; an unreadable file is "FILE: cannot open WHAT".
  static Document Load(const std::string& path, const std::string& what);
  /// The whole document (key path "(document)" in messages; empty text is null).
  const Value& root() const { return root_; }

 private:
  explicit Document(Value root) : root_(std::move(root)) {}
  Value root_;
};

/// Calls read() and turns any yaml-cpp exception it lets out into an Error
/// at the exception's line of `file`: the guard behind each reader's entry
/// point, so that nothing of yaml-cpp's reaches the caller.
template <class F>
auto Guard(const std::string& file, F&& read) -> decltype(read()) {
  try {
    return read();
  } catch (const YAML::Exception& e) {
    throw Error(file, e.mark.line >= 0 ? e.mark.line + 1 : 0, "(document)", "(unreadable)",
                std::string("YAML error: ") + e.msg);
  }
}

}  // namespace mbc::yaml
