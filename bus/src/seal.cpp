#include "mbc/bus/seal.h"

#include <array>

namespace mbc::bus {
namespace {

constexpr std::array<std::uint32_t, 256> MakeTable() {
  std::array<std::uint32_t, 256> t{};
  for (std::uint32_t i = 0; i < 256; ++i) {
    std::uint32_t c = i;
    for (int k = 0; k < 8; ++k) c = (c & 1) != 0 ? 0xEDB88320u ^ (c >> 1) : c >> 1;
    t[i] = c;
  }
  return t;
}

constexpr std::array<std::uint32_t, 256> kTable = MakeTable();

}  // namespace

std::uint32_t Crc32(const void* data, std::size_t size) {
  const auto* p = static_cast<const std::uint8_t*>(data);
  std::uint32_t c = 0xFFFFFFFFu;
  for (std::size_t i = 0; i < size; ++i) c = kTable[(c ^ p[i]) & 0xFFu] ^ (c >> 8);
  return c ^ 0xFFFFFFFFu;
}

bool SealIntact(const void* data, std::size_t size) {
  if (size < 4) return false;
  const auto* p = static_cast<const std::uint8_t*>(data);
  const std::uint32_t stored = (static_cast<std::uint32_t>(p[size - 4]) << 24) |
                               (static_cast<std::uint32_t>(p[size - 3]) << 16) |
                               (static_cast<std::uint32_t>(p[size - 2]) << 8) |
                               static_cast<std::uint32_t>(p[size - 1]);
  return Crc32(data, size - 4) == stored;
}

}  // namespace mbc::bus
