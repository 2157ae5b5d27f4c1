#pragma once

#include <string>

namespace mbc::bus {

/// LCM URL used when none is given: $LCM_DEFAULT_URL, else kDefaultLcmUrl.
std::string DefaultLcmUrl();

/// TTL 0 and a 4 MiB receive buffer (smaller buffers lost about 10 % of a
/// 1 kHz stream in lcm-logger).
inline constexpr const char* kDefaultLcmUrl =
    "udpm://239.255.76.67:7667?ttl=0&recv_buf_size=4194304";

/// True when the URL is a udpm URL, i.e. one that opens multicast sockets.
bool IsMulticastUrl(const std::string& url);

}  // namespace mbc::bus
