// libFuzzer target: the bounds-file reader: any bytes give a problem or an InputError.
#include <cstdint>
#include <nlohmann/json.hpp>

#include "absorber/core/error.hpp"
#include "absorber/search/optimize.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const nlohmann::json j = nlohmann::json::parse(data, data + size, nullptr, false);
  if (j.is_discarded()) return 0;
  try {
    const absorber::OptimizeProblem p = absorber::parse_bounds(j);
    std::string why;
    (void)p.options.IsValid(&why);
  } catch (const absorber::InputError&) {
  } catch (const nlohmann::json::exception&) {
  }
  return 0;
}
