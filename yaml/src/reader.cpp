#include "mbc/yaml/reader.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <functional>
#include <sstream>

namespace mbc::yaml {
namespace {

constexpr std::size_t kMaxValueText = 80;

std::string Format(const std::string& file, int line, const std::string& key,
                   const std::string& value, const std::string& reason) {
  std::string out = file;
  if (line > 0) out += ":" + std::to_string(line);
  if (!key.empty()) out += ": " + key + ": " + value;
  return out + ": " + reason;
}

// One line, and not too long to read in a message.
std::string OneLine(const std::string& text) {
  std::string out;
  for (char c : text) {
    if (c == '\n') {
      out += "\\n";
    } else if (c == '\r') {
      out += "\\r";
    } else {
      out += c;
    }
  }
  if (out.size() > kMaxValueText) out = out.substr(0, kMaxValueText - 3) + "...";
  return out;
}

// Flow style all the way down: a node keeps the style it was written in,
// and the emitter follows it over its own settings.
void SetFlow(YAML::Node node) {
  if (!node.IsMap() && !node.IsSequence()) return;
  node.SetStyle(YAML::EmitterStyle::Flow);
  for (auto it = node.begin(); it != node.end(); ++it) {
    if (node.IsMap()) {
      SetFlow(it->first);
      SetFlow(it->second);
    } else {
      SetFlow(*it);
    }
  }
}

int LineOf(const YAML::Node& node, int fallback) {
  const int line = node.Mark().line;
  return line >= 0 ? line + 1 : fallback;
}

std::string Join(const std::string& path, const std::string& key) {
  return path.empty() || path == "(document)" ? key : path + "." + key;
}

std::string Number(double x) {
  std::ostringstream os;
  os << x;
  return os.str();
}

}  // namespace

Error::Error(std::string file, int line, std::string key, std::string value, std::string reason)
    : std::runtime_error(Format(file, line, key, value, reason)),
      file_(std::move(file)),
      line_(line),
      key_(std::move(key)),
      value_(std::move(value)),
      reason_(std::move(reason)) {}

bool Range::Contains(double x) const {
  const bool above = lo_open ? x > lo : x >= lo;
  const bool below = hi_open ? x < hi : x <= hi;
  return above && below;
}

std::string Range::Describe() const {
  const bool has_lo = std::isfinite(lo), has_hi = std::isfinite(hi);
  if (has_lo && has_hi) {
    return "must be in " + std::string(lo_open ? "(" : "[") + Number(lo) + ", " + Number(hi) +
           (hi_open ? ")" : "]");
  }
  if (has_lo) return std::string("must be ") + (lo_open ? "> " : ">= ") + Number(lo);
  if (has_hi) return std::string("must be ") + (hi_open ? "< " : "<= ") + Number(hi);
  return "must be a number";
}

Value::Value(std::string file, std::string path, const YAML::Node& node, int line, bool present)
    : file_(std::move(file)), path_(std::move(path)), node_(node), line_(line), present_(present) {}

std::string Value::Text() const {
  if (!present_) return "(missing)";
  if (node_.IsNull()) return "(empty)";
  if (node_.IsScalar()) return node_.Scalar().empty() ? "\"\"" : OneLine(node_.Scalar());
  const YAML::Node flow = YAML::Clone(node_);
  SetFlow(flow);
  YAML::Emitter out;
  out << flow;
  return OneLine(out.good() ? out.c_str() : "(unprintable)");
}

void Value::Fail(const std::string& reason) const {
  throw Error(file_, line_, path_, Text(), present_ ? reason : "missing required key");
}

std::string Value::RequireScalar(const std::string& reason) const {
  if (!present_ || !node_.IsScalar()) Fail(reason);
  return node_.Scalar();
}

double Value::Number(const Range& range) const {
  const std::string text = RequireScalar("must be a number");
  double x = 0.0;
  if (!YAML::convert<double>::decode(node_, x) || text.empty()) Fail("must be a number");
  if (!std::isfinite(x)) Fail("must be finite");
  if (!range.Contains(x)) Fail(range.Describe());
  return x;
}

long long Value::Integer(const Range& range) const {
  const std::string text = RequireScalar("must be an integer");
  long long x = 0;
  if (!YAML::convert<long long>::decode(node_, x) || text.empty()) Fail("must be an integer");
  if (!range.Contains(static_cast<double>(x))) Fail(range.Describe());
  return x;
}

void Value::Numbers(std::size_t n, const Range& range, double* out) const {
  const std::string reason = "must be a list of " + std::to_string(n) + " numbers";
  if (!present_ || !node_.IsSequence() || node_.size() != n) Fail(reason);
  const std::vector<Value> items = List();
  for (std::size_t i = 0; i < n; ++i) out[i] = items[i].Number(range);
}

bool Value::Bool() const {
  const std::string s = RequireScalar("must be true or false");
  if (s == "true") return true;
  if (s == "false") return false;
  Fail("must be true or false");
}

std::string Value::String() const {
  std::string s = RequireScalar("must be a non-empty string");
  if (s.empty()) Fail("must be a non-empty string");
  return s;
}

std::string Value::Scalar() const { return RequireScalar("must be a single value"); }

std::vector<Value> Value::List() const {
  if (!present_ || !node_.IsSequence()) Fail("must be a list");
  std::vector<Value> items;
  std::size_t i = 0;
  for (const YAML::Node& item : node_) {
    items.push_back(
        Value(file_, path_ + "[" + std::to_string(i) + "]", item, LineOf(item, line_), true));
    ++i;
  }
  return items;
}

Map Value::Mapping(std::initializer_list<const char*> keys) const {
  return Mapping(std::vector<std::string>(keys.begin(), keys.end()));
}

Map Value::Mapping(const std::vector<std::string>& keys) const {
  Map map(*this);
  map.allowed_ = keys;
  std::string expected;
  for (const std::string& k : keys) expected += (expected.empty() ? "" : ", ") + k;
  ForEachEntry([&](const std::string& key, Value value, int key_line) {
    if (std::find(keys.begin(), keys.end(), key) == keys.end()) {
      value.line_ = key_line;
      value.Fail("unknown key (expected one of: " + expected + ")");
    }
    for (const auto& seen : map.entries_) {
      if (seen.first == key) {
        value.line_ = key_line;
        value.Fail("repeated key (first on line " + std::to_string(seen.second.line_) + ")");
      }
    }
    map.entries_.emplace_back(key, std::move(value));
  });
  return map;
}

std::vector<std::pair<std::string, Value>> Value::Entries() const {
  std::vector<std::pair<std::string, Value>> entries;
  ForEachEntry([&](const std::string& key, Value value, int key_line) {
    for (const auto& seen : entries) {
      if (seen.first == key) {
        value.line_ = key_line;
        value.Fail("repeated key (first on line " + std::to_string(seen.second.line_) + ")");
      }
    }
    entries.emplace_back(key, std::move(value));
  });
  return entries;
}

void Value::ForEachEntry(const std::function<void(const std::string&, Value, int)>& visit) const {
  if (!present_ || !node_.IsMap()) Fail("must be a mapping");
  for (const auto& kv : node_) {
    const int key_line = LineOf(kv.first, line_);
    if (!kv.first.IsScalar()) {
      // A list or a mapping as a key ("? [a]: 1") has no name to check.
      Value(file_, Join(path_, "(key)"), kv.first, key_line, true)
          .Fail("a key must be a plain name");
    }
    const std::string key = kv.first.Scalar();
    // An empty value (`key:`) is marked where the next token is: name the key's line.
    const int value_line = kv.second.IsNull() ? key_line : LineOf(kv.second, key_line);
    visit(key, Value(file_, Join(path_, key), kv.second, value_line, true), key_line);
  }
}

Value Map::Optional(const std::string& key) const {
  if (std::find(allowed_.begin(), allowed_.end(), key) == allowed_.end()) {
    throw std::logic_error("mbc::yaml::Map: " + key + " is not among the mapping's keys");
  }
  for (const auto& kv : entries_) {
    if (kv.first == key) return kv.second;
  }
  return Value(self_.file_, Join(self_.path_, key), YAML::Node(), self_.line_, false);
}

Value Map::Required(const std::string& key) const {
  Value v = Optional(key);
  if (!v.present()) v.Fail("missing required key");
  return v;
}

Document Document::Parse(const std::string& text, const std::string& file) {
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    const int line = e.mark.line >= 0 ? e.mark.line + 1 : 0;
    std::string at = "(end of file)";
    std::istringstream lines(text);
    std::string l;
    for (int i = 1; line > 0 && std::getline(lines, l); ++i) {
      if (i == line) {
        at = l.empty() ? "(empty line)" : OneLine(l);
        break;
      }
    }
    throw Error(file, line, "(document)", at, "invalid YAML: " + e.msg);
  }
  return Document(Value(file, "(document)", root, LineOf(root, 1), true));
}

Document Document::Load(const std::string& path, const std::string& what) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(path, 0, "", "", "cannot open " + what);
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) throw Error(path, 0, "", "", "cannot read " + what);
  return Parse(text.str(), path);
}

}  // namespace mbc::yaml
