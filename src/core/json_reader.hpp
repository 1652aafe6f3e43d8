#pragma once
// Strict reading of one JSON object (private to the library): known keys only, typed values,
// and an InputError naming the JSON pointer, the value and the rule for anything else.
#include <charconv>
#include <cmath>
#include <functional>
#include <nlohmann/json.hpp>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "absorber/core/error.hpp"

namespace absorber::detail {

using nlohmann::json;

inline std::string show(const json& v) { return v.dump(); }

// Shortest text that reads back as the same double (what the user most likely typed).
inline std::string show(double v) {
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

// Walks one JSON object, reading known keys and rejecting the rest, so that a typo in a key
// is an error rather than a silently ignored setting.
class ObjectReader {
 public:
  ObjectReader(const json& j, std::string pointer) : j_(j), ptr_(std::move(pointer)) {
    if (!j_.is_object()) throw InputError(where(), show(j_), "must be a JSON object");
  }
  std::string where() const { return ptr_.empty() ? "/" : ptr_; }
  std::string at(const std::string& key) const { return ptr_ + "/" + key; }
  bool has(const std::string& key) const { return j_.contains(key); }

  const json* get(const std::string& key) {
    allowed_.insert(key);
    auto it = j_.find(key);
    if (it == j_.end()) return nullptr;
    if (it->is_null()) throw InputError(at(key), "null", "a value is required");
    return &*it;
  }

  // Reads a finite number; `rule` describes the accepted range, `ok` tests it.
  void number(const std::string& key, double& out, const std::function<bool(double)>& ok, const std::string& rule) {
    const json* v = get(key);
    if (!v) return;
    if (!v->is_number()) throw InputError(at(key), show(*v), "must be a number");
    const double x = v->get<double>();
    if (!std::isfinite(x)) throw InputError(at(key), show(x), "must be a finite number");
    if (!ok(x)) throw InputError(at(key), show(x), rule);
    out = x;
  }
  void number(const std::string& key, std::optional<double>& out, const std::function<bool(double)>& ok,
              const std::string& rule) {
    if (!has(key)) {
      allowed_.insert(key);
      return;
    }
    double x = 0.0;
    number(key, x, ok, rule);
    out = x;
  }
  // `why`, when given, follows the range in the message (what the limit protects).
  void integer(const std::string& key, int& out, int lo, int hi, const std::string& why = "") {
    const json* v = get(key);
    if (!v) return;
    if (!v->is_number_integer()) throw InputError(at(key), show(*v), "must be an integer");
    const auto x = v->get<long long>();
    if (x < lo || x > hi)
      throw InputError(at(key), show(*v),
                       "must be in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]" + (why.empty() ? "" : " (" + why + ")"));
    out = static_cast<int>(x);
  }
  void boolean(const std::string& key, bool& out) {
    const json* v = get(key);
    if (!v) return;
    if (!v->is_boolean()) throw InputError(at(key), show(*v), "must be true or false");
    out = v->get<bool>();
  }
  void text(const std::string& key, std::string& out) {
    const json* v = get(key);
    if (!v) return;
    if (!v->is_string()) throw InputError(at(key), show(*v), "must be a string");
    out = v->get<std::string>();
  }
  // A string that must be one of `names`; returns its index, or -1 when absent.
  int choice(const std::string& key, const std::vector<std::string>& names) {
    const json* v = get(key);
    if (!v) return -1;
    std::string list;
    for (const auto& n : names) list += (list.empty() ? "" : ", ") + ("\"" + n + "\"");
    if (!v->is_string()) throw InputError(at(key), show(*v), "must be one of " + list);
    for (std::size_t i = 0; i < names.size(); ++i)
      if (v->get<std::string>() == names[i]) return static_cast<int>(i);
    throw InputError(at(key), show(*v), "must be one of " + list);
  }
  void finish() const {
    for (auto it = j_.begin(); it != j_.end(); ++it) {
      if (allowed_.count(it.key())) continue;
      std::string list;
      for (const auto& k : allowed_) list += (list.empty() ? "" : ", ") + k;
      throw InputError(at(it.key()), show(it.value()), "unknown key (known here: " + list + ")");
    }
  }

 private:
  const json& j_;
  std::string ptr_;
  std::set<std::string> allowed_;
};


}  // namespace absorber::detail
