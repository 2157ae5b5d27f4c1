#pragma once

#include <cstddef>
#include <cstdint>

namespace mbc::bus {

/// CRC-32 of size bytes (IEEE 802.3, reflected, as zlib's crc32).
std::uint32_t Crc32(const void* data, std::size_t size);

/// True when the last four bytes of an encoded message are the big-endian
/// CRC-32 of the bytes before them: the `crc32` field that closes
/// lcmt_robot_state and lcmt_joint_command. LCM itself has no checksum, so
/// a message whose bytes were changed on the way (a faulty relay or sender)
/// would otherwise decode to plausible wrong numbers.
bool SealIntact(const void* data, std::size_t size);

/// Encodes msg into buf (capacity bytes) with its closing `crc32` field set
/// to the CRC-32 of the encoding before it (also stored in msg->crc32).
/// Returns the encoded size, or -1 when buf is too small. Allocates nothing.
template <class Msg>
int EncodeSealed(Msg* msg, void* buf, int capacity) {
  msg->crc32 = 0;
  const int n = msg->encode(buf, 0, capacity);
  if (n < 4) return -1;
  const std::uint32_t crc = Crc32(buf, static_cast<std::size_t>(n) - 4);
  msg->crc32 = static_cast<std::int32_t>(crc);
  auto* tail = static_cast<std::uint8_t*>(buf) + n - 4;
  tail[0] = static_cast<std::uint8_t>(crc >> 24);
  tail[1] = static_cast<std::uint8_t>(crc >> 16);
  tail[2] = static_cast<std::uint8_t>(crc >> 8);
  tail[3] = static_cast<std::uint8_t>(crc);
  return n;
}

}  // namespace mbc::bus
