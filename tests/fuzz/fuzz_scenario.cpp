// libFuzzer target: scenario parsing. Any input must parse or be refused with a
// ScenarioError naming a position; nothing else may escape, crash or hang.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>

#include "lunarsite/scenario.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const lunarsite::Scenario s = lunarsite::parse_scenario(text, "fuzz.yaml");
    if (s.candidates < 1) std::abort();  // the parser promised a valid scenario
    lunarsite::validate_obstacles(s.obstacles);
    s.vehicle.validate();
  } catch (const lunarsite::ScenarioError& e) {
    if (e.line() < 1 || e.column() < 1) std::abort();
  }
  return 0;
}
