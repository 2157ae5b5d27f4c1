#include "mbc/bus/seal.h"

#include <zlib.h>

namespace mbc::bus {

std::uint32_t Crc32(const void* data, std::size_t size) {
  const auto* p = static_cast<const Bytef*>(data);
  return static_cast<std::uint32_t>(crc32_z(crc32_z(0L, Z_NULL, 0), p, size));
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
