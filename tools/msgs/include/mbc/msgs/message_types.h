#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace mbc::msgs {

/// One scalar of a flattened message: arrays become one field per element,
/// named `q_0`, `foot_force_1_2` (row-major, zero-based).
struct Field {
  enum class Kind : std::uint8_t { kInteger, kReal, kText };
  std::string name;
  Kind kind = Kind::kInteger;
  std::int64_t integer = 0;  ///< kInteger (LCM booleans and integers)
  double real = 0;           ///< kReal (float and double)
  std::string text;          ///< kText (strings)

  bool is_numeric() const { return kind != Kind::kText; }
  /// The value as a double (integers converted, text NaN).
  double AsDouble() const;
};

/// One message type of lcmtypes/ (package mbc).
struct MessageType {
  std::string name;          ///< "mbc.lcmt_robot_state"
  std::int64_t fingerprint;  ///< the generated class's getHash(), the first 8 bytes of a message
  /// Decodes exactly (DecodeExact: right fingerprint, no missing or trailing
  /// bytes) and flattens into *fields in the schema's order. False when the
  /// bytes are not a message of this type (*fields is then cleared).
  bool (*flatten)(const void* data, std::size_t size, std::vector<Field>* fields);
  /// Decodes exactly without flattening (cheap enough for every message).
  bool (*decodes)(const void* data, std::size_t size);
  /// Decodes exactly and reads seq (and run_id); false when the type has no
  /// seq field or the bytes do not decode.
  bool (*sequence)(const void* data, std::size_t size, std::int64_t* run_id, std::int64_t* seq);
};

/// Every type in lcmtypes/, in a fixed order.
const std::vector<MessageType>& KnownTypes();

/// The first 8 bytes of an LCM message (big-endian), or nothing when shorter.
std::optional<std::int64_t> Fingerprint(const void* data, std::size_t size);

/// The known type whose fingerprint the message starts with, or nullptr.
const MessageType* FindType(const void* data, std::size_t size);

/// Formats a field's value for CSV and screens: integers exactly, reals with
/// 17 significant digits (they read back bit for bit), text as is.
std::string FormatValue(const Field& f);

}  // namespace mbc::msgs
