// libFuzzer target for the XML world loader. Any input must either load or raise WorldFormatError;
// what loads must round-trip exactly through world_to_xml and build a World or be refused with a
// std::exception. Anything else (a crash, a sanitizer report, an abort) is a finding: copy the
// input into tests/fuzz/regressions/, where world_xml_test replays it.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>

#include "afford/error.hpp"
#include "afford/world.hpp"
#include "afford/world_xml.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  // Inside worlds/ so that the seed corpus's includes of library/*.xml resolve.
  const std::string path = std::string(AFFORD_WORLDS_DIR) + "/fuzz-input.xml";
  afford::XmlLimits limits;
  limits.max_objects = 64;  // keep each run short; the limit itself is part of what is tested
  afford::WorldSpec spec;
  try {
    spec = afford::parse_world_xml(text, path, limits);
  } catch (const afford::WorldFormatError&) {
    return 0;
  }
  const std::string xml = afford::world_to_xml(spec);
  const afford::WorldSpec back = afford::parse_world_xml(xml, path);
  if (!(back == spec)) std::abort();  // the writer lost something
  try {
    afford::World world(spec);
  } catch (const std::exception&) {
  }
  return 0;
}
