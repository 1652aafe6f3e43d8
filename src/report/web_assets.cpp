// The web assets, embedded at build time with the assembler's .incbin (CMakeLists.txt passes the
// files' paths and makes this object depend on them): a megabyte of JavaScript as a C++ string
// literal would cost the compiler far more, and a file read at run time would tie every page to
// where the program is installed.
#include <string_view>

#include "report/web_page.hpp"

#define ABSORBER_STR2(x) #x
#define ABSORBER_STR(x) ABSORBER_STR2(x)
#define ABSORBER_EMBED(sym, file)                                                      \
  __asm__(".section .rodata\n.balign 16\n.globl " #sym "\n.hidden " #sym "\n" #sym ":\n" \
          ".incbin \"" file "\"\n.globl " #sym "_end\n.hidden " #sym "_end\n" #sym "_end:\n.byte 0\n.previous\n")

ABSORBER_EMBED(absorber_report_js, ABSORBER_WEB_DIR "/report.js");
ABSORBER_EMBED(absorber_report_css, ABSORBER_WEB_DIR "/report.css");
#ifdef ABSORBER_CHART_JS
ABSORBER_EMBED(absorber_chart_js, ABSORBER_CHART_JS);
#endif

extern "C" {
extern const char absorber_report_js[], absorber_report_js_end[];
extern const char absorber_report_css[], absorber_report_css_end[];
#ifdef ABSORBER_CHART_JS
extern const char absorber_chart_js[], absorber_chart_js_end[];
#endif
}

namespace absorber::detail {

bool chart_library_available() {
#ifdef ABSORBER_CHART_JS
  return true;
#else
  return false;
#endif
}

std::string_view chart_library_js() {
#ifdef ABSORBER_CHART_JS
  return {absorber_chart_js, static_cast<std::size_t>(absorber_chart_js_end - absorber_chart_js)};
#else
  return {};
#endif
}
std::string_view report_js() { return {absorber_report_js, static_cast<std::size_t>(absorber_report_js_end - absorber_report_js)}; }
std::string_view report_css() { return {absorber_report_css, static_cast<std::size_t>(absorber_report_css_end - absorber_report_css)}; }

}  // namespace absorber::detail
