// Push script text through ParsePushScript (mbc push --script). Contract:
// it returns pushes that CheckPush accepts, or throws PushScriptError (one
// line naming the file); any other exception, a crash or a sanitizer report
// is a bug.
#include <cstdint>
#include <string>

#include "fuzz_check.h"
#include "mbc/push/push_script.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  std::vector<mbc::push::PushSpec> pushes;
  try {
    pushes = mbc::push::ParsePushScript(text, "fuzz.yaml");
  } catch (const mbc::push::PushScriptError& e) {
    const std::string what = e.what();
    MBC_FUZZ_CHECK(what.rfind("fuzz.yaml", 0) == 0);
    return 0;
  }
  for (const mbc::push::PushSpec& p : pushes) MBC_FUZZ_CHECK(mbc::push::CheckPush(p).empty());
  return 0;
}
