#include "mbc/spy/spy.h"

#include <cstdlib>

namespace mbc::spy {

std::vector<std::string> SpyClassPath() { return {MBC_LCM_JAR, MBC_JCHART2D_JAR, MBC_TYPES_JAR}; }

std::vector<std::string> SpyCommandLine(const std::string& url) {
  std::string cp;
  for (const std::string& jar : SpyClassPath()) cp += (cp.empty() ? "" : ":") + jar;
  return {MBC_JAVA,          "-Djava.net.preferIPv4Stack=true", "-cp", cp, "lcm.spy.Spy",
          "--lcm-url=" + url};
}

bool HaveDisplay() {
  for (const char* var : {"DISPLAY", "WAYLAND_DISPLAY"}) {
    const char* v = std::getenv(var);
    if (v != nullptr && v[0] != '\0') return true;
  }
  return false;
}

}  // namespace mbc::spy
