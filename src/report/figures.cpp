#include "report/figures.hpp"

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <cstdio>
#include <cerrno>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include "report/html.hpp"

namespace absorber::detail {

namespace fs = std::filesystem;

std::string base64(const std::string& in) {
  static const char* t = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  std::size_t i = 0;
  for (; i + 2 < in.size(); i += 3) {
    const unsigned n = (static_cast<unsigned char>(in[i]) << 16) | (static_cast<unsigned char>(in[i + 1]) << 8) |
                       static_cast<unsigned char>(in[i + 2]);
    out += {t[(n >> 18) & 63], t[(n >> 12) & 63], t[(n >> 6) & 63], t[n & 63]};
  }
  if (i + 1 == in.size()) {
    const unsigned n = static_cast<unsigned char>(in[i]) << 16;
    out += {t[(n >> 18) & 63], t[(n >> 12) & 63], '=', '='};
  } else if (i + 2 == in.size()) {
    const unsigned n = (static_cast<unsigned char>(in[i]) << 16) | (static_cast<unsigned char>(in[i + 1]) << 8);
    out += {t[(n >> 18) & 63], t[(n >> 12) & 63], t[(n >> 6) & 63], '='};
  }
  return out;
}

// The program as the shell would find it, or "" if it is not there.
std::string find_program(const std::string& name) {
  auto executable = [](const fs::path& p) { return ::access(p.c_str(), X_OK) == 0 && fs::is_regular_file(p); };
  if (name.find('/') != std::string::npos) return executable(name) ? name : "";
  const char* path = std::getenv("PATH");
  std::stringstream ss(path ? path : "");
  std::string dir;
  while (std::getline(ss, dir, ':'))
    if (!dir.empty() && executable(fs::path(dir) / name)) return (fs::path(dir) / name).string();
  return "";
}

// A gnuplot string literal that no text can break out of. gnuplot runs back-quoted text inside
// double quotes as a shell command (and reads escapes there), so text from a path or a run's files
// goes only into single-quoted pieces, where nothing is interpreted ('' is a quote); line breaks
// are joined in as the constant "\n": 'line one'."\n".'line two'.
std::string gp(const std::string& s) {
  std::string o = "'";
  for (char c : s) {
    if (c == '\'') {
      o += "''";
    } else if (c == '\n') {
      o += "'.\"\\n\".'";
    } else if (c == '\r' || c == '\0') {
      o += ' ';
    } else {
      o += c;
    }
  }
  return o + "'";
}
std::string gp_file(const fs::path& p) { return gp(p.string()); }


namespace {

// format: png (the fallback page's images), or svg / pdf (print export).
std::string preamble(const fs::path& out, bool tall, const std::string& format = "png") {
  const std::string term = format == "svg"   ? std::string("svg size 1000,") + (tall ? "680" : "500") + " dynamic"
                           : format == "pdf" ? std::string("pdfcairo size 10in,") + (tall ? "6.8in" : "5in")
                                             : std::string("pngcairo size 1000,") + (tall ? "680" : "500");
  return "set terminal " + term + " font 'DejaVu Sans,11' noenhanced\nset output " + gp_file(out) +
         "\nset datafile separator ','\nset grid lc rgb '#e0e0e0'\nset key outside bottom center horizontal\nset bmargin 5.5\n"
         "set border lc rgb '#555555'\nset title font ',12'\n";
}

// Runs argv[0] with the arguments as they are (posix_spawn: no shell reads them), stdout and stderr
// into `log`, stdin from /dev/null; its exit status, or -1 if it could not be started.
int run_without_shell(const std::vector<std::string>& argv, const fs::path& log) {
  std::vector<char*> args;
  for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, 0, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_addopen(&fa, 1, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_adddup2(&fa, 1, 2);
  pid_t pid = 0;
  const int err = posix_spawn(&pid, args[0], &fa, nullptr, args.data(), environ);
  posix_spawn_file_actions_destroy(&fa);
  if (err != 0) return -1;
  int status = 0;
  while (waitpid(pid, &status, 0) < 0)
    if (errno != EINTR) return -1;
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

// Draws one figure; the PNG's bytes, or "" and why.
std::string draw(const std::string& gnuplot, const Figure& fig, const fs::path& run_dir, const fs::path& tmp,
                 std::string* why, const std::string& format = "png") {
  const fs::path script = tmp / (fig.id + ".gp"), png = tmp / (fig.id + "." + format), log = tmp / (fig.id + ".log");
  std::string body = fig.script;
  if (fig.prepare) fig.prepare(run_dir, tmp, &body);
  {
    std::ofstream s(script);
    s << preamble(png, fig.tall, format) << body;
  }
  const int rc = run_without_shell({gnuplot, script.string()}, log);
  std::ifstream in(png, std::ios::binary);
  std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (rc != 0 || bytes.size() < 8) {
    std::ifstream l(log);
    std::string text((std::istreambuf_iterator<char>(l)), std::istreambuf_iterator<char>());
    *why = "gnuplot failed (status " + std::to_string(rc) + "): " + text.substr(0, 600);
    return "";
  }
  return bytes;
}

}  // namespace

Figure scans_figure(const fs::path& dir, const std::vector<std::pair<std::string, double>>& variables, const std::string& scan,
                    const std::string& id, const std::string& caption, const std::string& title) {
  std::ostringstream os;
  os << "set datafile missing ''\nset multiplot layout 2,2 title " << gp(title) << "\nset key top left font ',9'\n"
     << "set format x '%.4g'\nset xtics font ',8'\nset ytics nomirror\nset y2tics\nset ylabel 'time after the impact [s]'\nset y2label 'decay integral [s]'\n";
  const std::string file = gp_file(dir / "scans.csv");
  for (const auto& [name, center] : variables) {
    char c[64];
    std::snprintf(c, sizeof c, "%.12g", center);
    const std::string pick = "(strcol(1) eq " + gp(name) + " && strcol(2) eq " + gp(scan) + " ? $3 : NaN)";
    os << "set xlabel " << gp(name) << "\nset arrow 1 from " << c << ", graph 0 to " << c
       << ", graph 1 nohead dt 2 lc rgb '#555555'\nplot " << file << " every ::1 using " << pick
       << ":5 with linespoints pt 7 ps 0.5 lc rgb '#d62728' title 't_a', '' every ::1 using " << pick
       << ":7 with linespoints pt 5 ps 0.4 lc rgb '#1f77b4' title 'envelope t_a', '' every ::1 using " << pick
       << ":8 axes x1y2 with lines lw 2 lc rgb '#2ca02c' title 'decay integral'\n";
  }
  os << "unset multiplot\n";
  Figure f;
  f.id = id;
  f.caption = caption;
  f.script = os.str();
  f.needs = {"scans.csv"};
  f.tall = true;
  return f;
}

namespace {
// A scratch directory, removed on every way out (an exception from a malformed file included).
struct Scratch {
  fs::path p;
  Scratch() {
    static std::atomic<int> counter{0};
    p = fs::temp_directory_path() / ("absorber-report-" + std::to_string(::getpid()) + "-" + std::to_string(counter++));
    fs::create_directories(p);
  }
  ~Scratch() {
    std::error_code ec;
    fs::remove_all(p, ec);
  }
};
}  // namespace

std::vector<std::string> export_figures(const std::vector<Figure>& figures, const fs::path& d, const std::string& gnuplot,
                                        const std::string& format, const fs::path& out_dir) {
  std::vector<std::string> notes;
  const std::string gp_path = find_program(gnuplot);
  if (gp_path.empty()) return {"gnuplot not found on PATH: no " + format + " figures (sudo apt-get install gnuplot-nox)"};
  const Scratch scratch;
  fs::create_directories(out_dir);
  for (const Figure& fig : figures) {
    bool ready = true;
    for (const auto& n : fig.needs) ready = ready && fs::exists(d / n);
    if (!ready) {
      notes.push_back(fig.id + ": the run left no " + fig.needs.front());
      continue;
    }
    std::string why;
    const std::string bytes = draw(gp_path, fig, d, scratch.p, &why, format);
    if (bytes.empty()) {
      notes.push_back(fig.id + ": " + why);
      continue;
    }
    std::ofstream(out_dir / (fig.id + "." + format), std::ios::binary) << bytes;
  }
  return notes;
}

DrawnFigures draw_figures(const std::vector<Figure>& figures, const fs::path& d, const std::string& gnuplot,
                          const std::string& caption_suffix) {
  DrawnFigures out;
  const std::string gp_path = find_program(gnuplot);
  out.gnuplot_found = !gp_path.empty();
  const Scratch scratch;
  const fs::path& tmp = scratch.p;
  std::ostringstream figs;
  for (const Figure& fig : figures) {
    std::string missing;
    for (const auto& n : fig.needs)
      if (!fs::exists(d / n)) missing += (missing.empty() ? "" : ", ") + n;
    figs << "<figure id=\"" << fig.id << "\">\n";
    if (!missing.empty()) {
      figs << "<p class=\"warn\">Not drawn: the run left no " << html_escape(missing) << ".</p>\n";
      out.notes.push_back(fig.id + ": missing " + missing);
    } else if (!out.gnuplot_found) {
      figs << "<p class=\"warn\">Not drawn: gnuplot is not installed. The data are in " << html_escape(fig.needs.front()) << ".</p>\n";
    } else {
      std::string why;
      const std::string png = draw(gp_path, fig, d, tmp, &why);
      if (png.empty()) {
        figs << "<p class=\"warn\">Not drawn: " << html_escape(why) << "</p>\n";
        out.notes.push_back(fig.id + ": " + why);
      } else {
        figs << "<img alt=\"" << html_escape(fig.caption) << "\" src=\"data:image/png;base64," << base64(png) << "\">\n";
        ++out.drawn;
      }
    }
    figs << "<figcaption>" << html_escape(fig.caption) << caption_suffix << "</figcaption>\n</figure>\n";
  }
  out.html = figs.str();
  return out;
}

std::string page_html(const std::string& title, const std::string& body) {
  return "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>" + html_escape(title) +
         "</title>\n<style>body{font-family:\"DejaVu Sans\",Helvetica,Arial,sans-serif;max-width:1080px;margin:24px auto;"
         "padding:0 16px;color:#222}table{border-collapse:collapse}th,td{border:1px solid #ddd;padding:4px 8px}"
         ".warn{background:#fff4e5;padding:8px 12px}figure img{max-width:100%}figcaption{color:#444;font-size:0.92em}"
         "</style>\n</head>\n<body>\n<h1>" + html_escape(title) + "</h1>\n" + body + "</body>\n</html>\n";
}

}  // namespace absorber::detail
