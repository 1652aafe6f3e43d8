// libFuzzer target: the scenario reader. Any bytes: either an InputError / JSON error or
// a scenario that round-trips through to_json (a property checked here; a mismatch aborts).
#include <cstdint>
#include <cstdlib>
#include <nlohmann/json.hpp>
#include <string>

#include "absorber/core/error.hpp"
#include "absorber/model/scenario.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const nlohmann::json j = nlohmann::json::parse(data, data + size, nullptr, false);
  if (j.is_discarded()) return 0;
  try {
    const absorber::Scenario s = absorber::parse_scenario(j);
    const nlohmann::json once = absorber::to_json(s);
    if (absorber::to_json(absorber::parse_scenario(once)) != once) std::abort();
  } catch (const absorber::InputError&) {
  } catch (const nlohmann::json::exception&) {
  }
  return 0;
}
