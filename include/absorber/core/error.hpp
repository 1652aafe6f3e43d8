#pragma once
// Errors the library reports. InputError names where the bad value is (a JSON pointer or a
// command-line flag), the value, and the rule it breaks; the CLIs turn it into exit status 2.
#include <stdexcept>
#include <string>

namespace absorber {

class InputError : public std::runtime_error {
 public:
  InputError(std::string where, std::string value, std::string rule)
      : std::runtime_error(where + " = " + value + ": " + rule),
        where_(std::move(where)), value_(std::move(value)), rule_(std::move(rule)) {}
  // A message that is not about one value (e.g. a file that cannot be parsed).
  explicit InputError(const std::string& message) : std::runtime_error(message) {}
  const std::string& where() const { return where_; }
  const std::string& value() const { return value_; }
  const std::string& rule() const { return rule_; }

 private:
  std::string where_, value_, rule_;
};

// A simulation that could not be completed (integrator failure, singular mass matrix,
// non-finite state). Never turned into NaN in an output.
class SimulationError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace absorber
