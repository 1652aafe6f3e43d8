#pragma once
// Text into HTML (report.cpp, reproduction.cpp).
#include <cstdio>
#include <string>

namespace absorber::detail {

inline std::string html_escape(const std::string& s) {
  std::string o;
  o.reserve(s.size());
  for (char c : s) {
    if (c == '<') o += "&lt;";
    else if (c == '>') o += "&gt;";
    else if (c == '&') o += "&amp;";
    else if (c == '"') o += "&quot;";
    else o += c;
  }
  return o;
}

// A number as printf's format gives it (the pages' and their files' one formatting).
inline std::string format_number(double v, const char* fmt) {
  char b[64];
  std::snprintf(b, sizeof b, fmt, v);
  return b;
}

// A number rounded to 6 significant digits, as the pages' figure data carry it.
inline double r6(double v) { return std::stod(format_number(v, "%.6g")); }

}  // namespace absorber::detail
