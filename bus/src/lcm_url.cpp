#include "mbc/bus/lcm_url.h"

#include <cstdlib>

namespace mbc::bus {

std::string DefaultLcmUrl() {
  const char* env = std::getenv("LCM_DEFAULT_URL");
  return (env != nullptr && *env != '\0') ? std::string(env) : std::string(kDefaultLcmUrl);
}

bool IsMulticastUrl(const std::string& url) { return url.rfind("udpm://", 0) == 0; }

}  // namespace mbc::bus
