#!/usr/bin/env python3
"""Checks report.html through the real programs (the browser test, tests/browser/, draws it).

  check_report.py BUILD_DIR sim            absorber-sim --report: valid HTML, one interactive figure
                                           (a chart container and its data) per figure, nothing
                                           outside the page
  check_report.py BUILD_DIR no-gnuplot     the same run with gnuplot off PATH: the same page (the
                                           browser draws it), and the print export says gnuplot is
                                           missing
  check_report.py BUILD_DIR hostile        a hostile --out path and a crafted optimum.json field with
                                           back-quoted commands: drawn as text, nothing runs
  check_report.py BUILD_DIR opt            absorber-opt (report on by default, with the reproduction
                                           table): the figures of an optimisation, the table's numbers
                                           equal to reproduction.json's, absorber-report DIR
                                           rebuilding the same page without simulating, and
                                           --export-figures svg writing one SVG per print figure

References: the HTML syntax (a parser and a tag stack), the run's own JSON files.
"""
import html.parser
import json
import os
import shutil
import subprocess
import sys
import tempfile
import time

VOID = {"area", "base", "br", "col", "embed", "hr", "img", "input", "link", "meta", "source", "track", "wbr"}
SIM_FIGURES = ["response", "modal", "modal_undamped", "beta0"]
OPT_FIGURES = (["response", "pareto_m3", "pareto_residual", "pso", "swarm"] +
               ["scan_fine_" + v for v in ("m3_kg", "c2_N_m_s_per_rad", "rc3_m", "r_m")] + ["modal", "modal_undamped", "beta0"])
# The print export's figures (gnuplot, absorber-report --export-figures).
PRINT_FIGURES = ["fig5", "fig7", "fig8", "fig9", "beta0", "scans", "pso", "pareto_m3", "pareto_residual", "swarm"]


class Page(html.parser.HTMLParser):
    def __init__(self):
        super().__init__(convert_charrefs=True)
        self.stack, self.errors, self.images, self.external = [], [], [], []
        self.figure, self.figures_with_image = None, set()
        self.figure_ids = []
        self.cells = []  # (data-case, text) of the reproduction table, in order
        self._cell = None
        self.doctype = False
        self.charts = set()  # ids of the figures' chart containers
        self.data = None     # the page's JSON data
        self._data = None

    def handle_decl(self, decl):
        self.doctype = self.doctype or decl.lower() == "doctype html"

    def handle_starttag(self, tag, attrs):
        a = dict(attrs)
        for k in ("src", "href", "action", "data"):
            v = a.get(k)
            if v is not None and not (v.startswith("data:") or v.startswith("#")):
                self.external.append(f"<{tag} {k}={v[:60]}>")
        if tag in ("link", "iframe", "object") or (tag == "script" and "src" in a):
            self.external.append(f"<{tag}>")
        if tag == "script" and a.get("id") == "report-data":
            self._data = ""
        if tag == "div" and "chart" in (a.get("class") or "").split() and self.figure:
            self.charts.add(self.figure)
        if tag == "figure":
            self.figure = a.get("id")
            self.figure_ids.append(self.figure)
        if tag == "img":
            self.images.append(a.get("src", ""))
            if self.figure:
                self.figures_with_image.add(self.figure)
        if tag == "td" and "data-case" in a:
            self._cell = [a["data-case"], ""]
        if tag not in VOID:
            self.stack.append(tag)

    def handle_endtag(self, tag):
        if tag in VOID:
            return
        if not self.stack or self.stack[-1] != tag:
            self.errors.append(f"</{tag}> closes <{self.stack[-1] if self.stack else 'nothing'}>")
            return
        self.stack.pop()
        if tag == "script" and self._data is not None:
            self.data = json.loads(self._data)
            self._data = None
        if tag == "figure":
            self.figure = None
        if tag == "td" and self._cell is not None:
            self.cells.append(tuple(self._cell))
            self._cell = None

    def handle_data(self, data):
        if self._data is not None:
            self._data += data
        if self._cell is not None:
            self._cell[1] += data


def parse(path):
    p = Page()
    with open(path, encoding="utf-8") as f:
        p.feed(f.read())
    p.close()
    return p


def check_page(path, figures, _gnuplot_present=True):
    p = parse(path)
    problems = []
    if not p.doctype:
        problems.append("no <!DOCTYPE html>")
    problems += p.errors
    if p.stack:
        problems.append("unclosed: " + ", ".join(p.stack))
    if p.external:
        problems.append("references outside the page: " + ", ".join(p.external))
    if p.figure_ids != figures:
        problems.append(f"figures {p.figure_ids}, expected {figures}")
    if p.images:
        problems.append(f"{len(p.images)} images in an interactive page")
    if p.data is None:
        problems.append("no report-data JSON")
    else:
        specs = {f["id"]: f for f in p.data["figures"]}
        for fig in figures:
            spec = specs.get(fig)
            if fig not in p.charts:
                problems.append(f"figure {fig} has no chart container")
            if spec is None:
                problems.append(f"figure {fig} has no data")
            elif spec["kind"] == "xy" and not any(len(x["data"]) for x in spec["series"]):
                problems.append(f"figure {fig}: every series is empty")
    return p, problems


def cell(v):
    """reproduction_cell() of src/reproduction.cpp, written again."""
    if isinstance(v, dict) and "failed" in v:
        return "simulation failed"
    if isinstance(v, dict):
        return ("> " if v["censored"] else "") + "%.4g" % v["value"]
    return "%.4g" % v


def check_reproduction(page, repro_path):
    with open(repro_path) as f:
        r = json.load(f)
    ids = [c["id"] for c in r["cases"]]
    expected = [(i, cell(row["values"][i])) for row in r["rows"] for i in ids]
    got = [(c, t.strip()) for c, t in page.cells]
    if got != expected:
        diff = [f"{g} != {e}" for g, e in zip(got, expected) if g != e][:5]
        return [f"reproduction table ({len(got)} cells) differs from reproduction.json ({len(expected)}): " + "; ".join(diff)]
    if len(expected) < 30:
        return [f"only {len(expected)} reproduction cells"]
    return []


def run(cmd, env=None, cwd=None):
    r = subprocess.run(cmd, capture_output=True, text=True, env=env, cwd=cwd)
    return r.returncode, r.stdout + r.stderr


def main():
    build, case = os.path.abspath(sys.argv[1]), sys.argv[2]
    sim, opt, rep = (os.path.join(build, p) for p in ("absorber-sim", "absorber-opt", "absorber-report"))
    work = tempfile.mkdtemp(prefix="absorber-report-test-")
    problems = []
    try:
        scen = os.path.join(work, "s.json")
        with open(scen, "w") as f:  # impact at 10 s, 25 s horizon, impact strong enough to engage
            json.dump({"impact": {"speed_m_s": 60.0}, "simulation": {"t_end_s": 25.0}, "metrics": {"residual_window_s": 2.0}}, f)
        out = os.path.join(work, "o")
        if case in ("sim", "no-gnuplot"):
            env = dict(os.environ)
            if case == "no-gnuplot":
                env["PATH"] = "/nonexistent"
            rc, text = run([sim, "--scenario", scen, "--report", "--out", out, "--quiet"], env)
            if rc != 0:
                problems.append(f"absorber-sim exit {rc}: {text}")
            else:
                page, p = check_page(os.path.join(out, "report.html"), SIM_FIGURES, case == "sim")
                problems += p
                with open(os.path.join(out, "report.html"), encoding="utf-8") as f:
                    body = f.read()
                if case == "no-gnuplot":
                    rc, text = run([os.path.join(build, "absorber-report"), out, "--export-figures", "svg"], env)
                    if rc != 0 or "gnuplot not found" not in text or "apt-get install gnuplot-nox" not in text:
                        problems.append(f"the print export without gnuplot (exit {rc}) did not say so and how to install it: {text}")
                    for csv in ("response.csv", "response_uncontrolled.csv", "modal_amplitudes.csv", "beta0_sensitivity.csv"):
                        if not os.path.exists(os.path.join(out, csv)):
                            problems.append(f"no {csv} without gnuplot")
        elif case == "opt":
            bounds = os.path.join(work, "b.json")
            with open(bounds, "w") as f:
                json.dump({"scenario": {"impact": {"target_peak_m": 0.0881}, "simulation": {"t_end_s": 25.0},
                                        "metrics": {"residual_window_s": 2.0}, "model": "paper"},
                           "variables": {"m3_kg": {"lower": 0.05, "upper": 0.3}, "c2_N_m_s_per_rad": {"lower": 0.0001, "upper": 0.001},
                                         "rc3_m": {"lower": 0.1, "upper": 0.5}, "r_m": {"lower": 0.2, "upper": 0.8}},
                           "pso": {"swarm_size": 6, "iterations": 2}, "polish": {"max_evaluations": 4}}, f)
            rc, text = run([opt, "--bounds", bounds, "--out", out, "--quiet", "--threads", "2"])
            if rc != 0:
                problems.append(f"absorber-opt exit {rc}: {text}")
            else:
                page, p = check_page(os.path.join(out, "report.html"), OPT_FIGURES, True)
                problems += p + check_reproduction(page, os.path.join(out, "reproduction.json"))
                with open(os.path.join(out, "report.html"), "rb") as f:
                    first = f.read()
                # Rebuilt from the files alone: the same page, and no simulation (seconds, not the run's time).
                os.remove(os.path.join(out, "report.html"))
                start = time.perf_counter()
                rc, text = run([rep, out])
                took = time.perf_counter() - start
                with open(os.path.join(out, "report.html"), "rb") as f:
                    again = f.read()
                if rc != 0 or again != first:
                    problems.append(f"absorber-report rebuilt a different page (exit {rc}): {text}")
                rc, text = run([rep, work])
                if rc != 2 or "not the output directory" not in text:
                    problems.append(f"absorber-report on a directory without a run: exit {rc}: {text}")
                print(f"absorber-report rebuilt the page in {took:.1f} s")
                # Print quality for papers: one SVG per figure, by gnuplot; a bad format is refused.
                rc, text = run([rep, out, "--export-figures", "svg"])
                svgs = sorted(f[:-4] for f in os.listdir(os.path.join(out, "figures"))) if rc == 0 else []
                if rc != 0 or svgs != sorted(PRINT_FIGURES):
                    problems.append(f"--export-figures svg (exit {rc}) wrote {svgs}, expected {sorted(PRINT_FIGURES)}: {text}")
                for name in svgs:
                    with open(os.path.join(out, "figures", name + ".svg"), encoding="utf-8") as f:
                        if "<svg" not in f.read(4000):
                            problems.append(f"figures/{name}.svg is not SVG")
                rc, text = run([rep, out, "--export-figures", "bmp"])
                if rc != 2 or "--export-figures" not in text or "bmp" not in text:
                    problems.append(f"--export-figures bmp: exit {rc}, expected 2 naming the flag and the value: {text}")
        elif case == "hostile":
            # gnuplot runs back-quoted text inside double-quoted strings as a shell command.
            # A path and a field of a run's own JSON carrying `touch ...` must draw as text, run nothing.
            out = os.path.join(work, "o`touch PWNED_BY_PATH`'\"q $(touch PWNED_BY_SUBST)")
            rc, text = run([sim, "--scenario", scen, "--report", "--out", out, "--quiet"], cwd=work)
            if rc != 0:
                problems.append(f"absorber-sim with a hostile --out exit {rc}: {text}")
            else:
                problems += check_page(os.path.join(out, "report.html"), SIM_FIGURES, True)[1]
            bounds = os.path.join(work, "b.json")
            with open(bounds, "w") as f:
                json.dump({"scenario": {"impact": {"speed_m_s": 60.0}, "simulation": {"t_end_s": 25.0},
                                        "metrics": {"residual_window_s": 2.0}, "model": "paper"},
                           "variables": {"m3_kg": {"lower": 0.05, "upper": 0.3}, "c2_N_m_s_per_rad": {"lower": 0.0001, "upper": 0.001},
                                         "rc3_m": {"lower": 0.1, "upper": 0.5}, "r_m": {"lower": 0.2, "upper": 0.8}},
                           "pso": {"swarm_size": 4, "iterations": 1}, "polish": {"max_evaluations": 2}}, f)
            run_dir = os.path.join(work, "run")
            rc, text = run([opt, "--bounds", bounds, "--out", run_dir, "--quiet", "--no-reproduction"], cwd=work)
            if rc != 0:
                problems.append(f"absorber-opt exit {rc}: {text}")
            else:
                path = os.path.join(run_dir, "optimum.json")
                with open(path) as f:
                    o = json.load(f)
                o["polish"]["algorithm"] = "`touch PWNED_BY_JSON`\" . system('touch PWNED_BY_SYSTEM') . \""
                with open(path, "w") as f:
                    json.dump(o, f)
                rc, text = run([rep, run_dir], cwd=work)
                if rc != 0:
                    problems.append(f"absorber-report on the crafted optimum.json exit {rc}: {text}")
                else:
                    problems += check_page(os.path.join(run_dir, "report.html"), OPT_FIGURES, True)[1]
            for name in ("PWNED_BY_PATH", "PWNED_BY_SUBST", "PWNED_BY_JSON", "PWNED_BY_SYSTEM"):
                if os.path.exists(os.path.join(work, name)):
                    problems.append(f"a command in the input ran: {name} exists")
        else:
            problems.append("unknown case " + case)
    finally:
        shutil.rmtree(work, ignore_errors=True)
    for p in problems:
        print("FAIL:", p)
    print("ok" if not problems else f"{len(problems)} problem(s)")
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
