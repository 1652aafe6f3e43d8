#pragma once
// Figures of the HTML pages (report.html of a run, of a comparison): gnuplot (Debian gnuplot-nox)
// called as a program without a shell, PNGs embedded as base64 data. Where gnuplot is missing or
// fails, the page says so and the data stay in the CSV files.
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

namespace absorber::detail {

struct Figure {
  std::string id, caption, script;  // script: gnuplot commands after the terminal set-up
  std::vector<std::string> needs;   // files of the run it reads
  bool tall = false;                // two panels
  // Rewrites the script before it runs (e.g. writes a derived data file into tmp and names it).
  std::function<void(const std::filesystem::path& run_dir, const std::filesystem::path& tmp, std::string* script)> prepare{};
};

// A gnuplot string literal that no text can break out of (see figures.cpp).
std::string gp(const std::string& s);
std::string gp_file(const std::filesystem::path& p);
std::string base64(const std::string& in);
// The program as the shell would find it, or "" if it is not there.
std::string find_program(const std::string& name);

// The 1-D scans of scans.csv (opt_report.hpp: write_scans_csv) as a 2 x 2 panel: for each
// variable t_a, the envelope's time and the decay integral (right axis) against it, the design
// marked. `scan` is "fine" (around the design) or "coarse" (the whole box).
Figure scans_figure(const std::filesystem::path& dir, const std::vector<std::pair<std::string, double>>& variables,
                    const std::string& scan, const std::string& id, const std::string& caption, const std::string& title);

struct DrawnFigures {
  std::string html;                // one <figure> per figure, a warning in place of a figure not drawn
  int drawn = 0;
  bool gnuplot_found = false;
  std::vector<std::string> notes;  // what could not be drawn and why
};
// Draws each figure from the files in run_dir; caption_suffix (HTML) ends every caption.
DrawnFigures draw_figures(const std::vector<Figure>& figures, const std::filesystem::path& run_dir,
                          const std::string& gnuplot, const std::string& caption_suffix);

// Print export: each figure as DIR/ID.FORMAT (svg, pdf or png) for papers; what failed, and why.
std::vector<std::string> export_figures(const std::vector<Figure>& figures, const std::filesystem::path& run_dir,
                                        const std::string& gnuplot, const std::string& format,
                                        const std::filesystem::path& out_dir);

// A self-contained page: the shared style, a title and the body's HTML.
std::string page_html(const std::string& title, const std::string& body);

}  // namespace absorber::detail
