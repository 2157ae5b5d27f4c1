#pragma once

#include <string>
#include <vector>

namespace mbc::spy {

/// The Java class path of lcm-spy with the mbc types: LCM's jar, jchart2d
/// (its plots) and build/mbc_lcmtypes.jar, as found at build time.
std::vector<std::string> SpyClassPath();

/// The command that starts lcm-spy on url: java with IPv4 sockets (LCM's
/// multicast needs them), the class path above, lcm.spy.Spy --lcm-url=URL.
/// (Debian's lcm-spy script passes -Xincgc, which Java 17 refuses.)
std::vector<std::string> SpyCommandLine(const std::string& url);

/// True when a graphical display is available (DISPLAY or WAYLAND_DISPLAY set).
bool HaveDisplay();

}  // namespace mbc::spy
