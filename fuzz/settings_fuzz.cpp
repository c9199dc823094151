// libFuzzer target: assistance settings (src/assist/settings.cpp), the YAML of --settings and of the
// phone page. parse_assist_settings must end in settings or a t4t::Error; settings must write out
// (assist_settings_to_yaml) as YAML that reads back to the same text.
#include "fuzz_util.h"
#include "t4t/assist/settings.h"
#include "t4t/core/error.h"

using namespace t4t;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  AssistSettings s;
  try {
    s = parse_assist_settings(text, "fuzz.yaml");
  } catch (const Error&) {
    return 0;
  }
  const std::string yaml = assist_settings_to_yaml(s);
  AssistSettings back;
  try {
    back = parse_assist_settings(yaml, "written");
  } catch (const Error& e) {
    fuzz::bug(std::string("assist_settings_to_yaml wrote what cannot be read back: ") + e.what() + "\n" + yaml);
  }
  if (assist_settings_to_yaml(back) != yaml) fuzz::bug("assist_settings_to_yaml does not read back the same:\n" + yaml);
  return 0;
}
