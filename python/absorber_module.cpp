// The Python module `absorber`: thin over the C++ API, the same names and the same
// validation (an InputError becomes ValueError with the C++ message: JSON pointer and rule).
// Dicts cross as JSON (Python's json module on this side, nlohmann on the other): the numbers are
// the C++ ones to the last digit. The GIL is released while simulating and searching.
#include <pybind11/functional.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <atomic>
#include <memory>
#include <optional>
#include <sstream>

#include "absorber/analysis/calibration.hpp"
#include "absorber/analysis/slow_flow.hpp"
#include "absorber/core/error.hpp"
#include "absorber/dynamics/impact.hpp"
#include "absorber/dynamics/simulate.hpp"
#include "absorber/report/summary.hpp"
#include "absorber/search/optimize.hpp"
#include "report/hardware_report.hpp"
#include "report/opt_report.hpp"

namespace py = pybind11;
using nlohmann::json;
using namespace absorber;

namespace {

json to_json_value(const py::handle& obj) {
  const py::object dumps = py::module_::import("json").attr("dumps");
  return json::parse(dumps(obj, py::arg("allow_nan") = false).cast<std::string>());
}
py::object to_python(const json& j) { return py::module_::import("json").attr("loads")(j.dump()); }

// The design of a dict: its keys overlay the model's scenario's "/absorber" and the scenario
// parser validates them (so a bad value names /absorber/<key>, as in a scenario file).
AbsorberDesign design_of(const Model& model, const py::object& design) {
  if (design.is_none()) return model.scenario().absorber.design;
  if (!py::isinstance<py::dict>(design)) throw InputError("design", py::str(design).cast<std::string>(), "must be a dict or None");
  json j = to_json(model.scenario());
  const json d = to_json_value(design);
  if (d.contains("family") && d.at("family") != j["absorber"]["family"]) {  // another family: start from its defaults
    j["absorber"] = {{"enabled", true}};  // (beta0 stays the model's: the simulation reads it there)
  }
  // "c2", the paper's name for the rod's damper, as the programs' --set c2 takes it.
  if (d.contains("c2") && d.contains("c2_N_m_s_per_rad"))
    throw InputError("/absorber/c2", d.at("c2").dump(), "give either c2 or c2_N_m_s_per_rad (the same damper), not both");
  for (auto it = d.begin(); it != d.end(); ++it) {
    if (it.key() == "beta0_rad" || it.key() == "enabled" || it.key() == "tuning")
      throw InputError("/absorber/" + it.key(), it.value().dump(), "belongs to the scenario (Model), not to a design");
    j["absorber"][it.key() == "c2" ? "c2_N_m_s_per_rad" : it.key()] = it.value();
  }
  return parse_scenario(j).absorber.design;
}

py::array_t<double> array(const std::vector<double>& v) { return py::array_t<double>(static_cast<py::ssize_t>(v.size()), v.data()); }

struct PySimulation {
  std::shared_ptr<const Model> model;
  std::optional<AbsorberDesign> design;
  SimulationResult result;
  std::optional<ActivationEstimate> activation;
  json summary() const {  // absorber-sim's summary.json (which adds the impact equivalents to summary_json)
    json j = summary_json(*model, design, result, activation);
    j["impact"] = impact_equivalents_json(impact_equivalents(*model));
    return j;
  }
};

struct PyModel {
  std::shared_ptr<const Model> model;
};

}  // namespace

PYBIND11_MODULE(absorber, m) {
  m.doc() = "absorber-opt from Python: the flexible two-link arm with a vibration absorber (simulate, slow flow, optimise).";
  // InputError -> ValueError with the C++ message; SimulationError -> RuntimeError.
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const InputError& e) {
      PyErr_SetString(PyExc_ValueError, e.what());
    } catch (const SimulationError& e) {
      PyErr_SetString(PyExc_RuntimeError, e.what());
    }
  });

  m.def("default_scenario", [] { return to_python(default_scenario_json()); },
        "The default scenario as a dict: the main job's (Table 1, Sec 8's motion and absorber, exact model, impact calibrated to an uncontrolled peak of 0.0881 m).");

  py::class_<PyModel>(m, "Model", "An immutable, calibrated model of a scenario (build_model).")
      .def(py::init([](const py::object& scenario) {
             const json j = scenario.is_none() ? json::object() : to_json_value(scenario);
             Scenario s = parse_scenario(j);
             py::gil_scoped_release release;  // a calibration simulates
             return PyModel{std::make_shared<const Model>(build_model(s))};
           }),
           py::arg("scenario") = py::none(), "Validates the scenario dict (as absorber-sim --scenario would) and builds the model.")
      .def_property_readonly("scenario", [](const PyModel& p) { return to_python(to_json(p.model->scenario())); })
      .def_property_readonly("impact_speed_m_s", [](const PyModel& p) { return p.model->impact_speed_m_s(); })
      .def_property_readonly("impact", [](const PyModel& p) { return to_python(impact_equivalents_json(impact_equivalents(*p.model))); },
                             "the impact as an impulse [N s], the impactor's and a 2 kg tool's speed, the bare arm's tip jump and amplitude")
      .def_property_readonly("threshold_m", [](const PyModel& p) { return p.model->threshold_m(); })
      .def_property_readonly("calibrated", [](const PyModel& p) { return p.model->calibrated(); })
      .def_property_readonly("uncontrolled_peak_m", [](const PyModel& p) { return p.model->uncontrolled().peak_endpoint_deflection_m; })
      .def_property_readonly("bare_arm", [](const PyModel& p) { return to_python(bare_arm_json(*p.model)); },
                             "the arm without absorber in this scenario: summary.json's bare_arm")
      .def("__repr__", [](const PyModel& p) {
        std::ostringstream os;
        os.precision(6);
        os << "Model(model='" << p.model->scenario().model << "', calibrated=" << (p.model->calibrated() ? "True" : "False")
           << ", impact_speed_m_s=" << p.model->impact_speed_m_s() << ", threshold_m=" << p.model->threshold_m()
           << ", uncontrolled_peak_m=" << p.model->uncontrolled().peak_endpoint_deflection_m << ")";
        return os.str();
      });

  py::class_<PySimulation>(m, "Simulation", "One simulation's metrics (attributes), summary (to_dict) and, when recorded, arrays.")
      .def_property_readonly("ok", [](const PySimulation& s) { return s.result.ok; })
      .def_property_readonly("attenuation_time_s", [](const PySimulation& s) { return s.result.metrics.attenuation.time_s; })
      .def_property_readonly("censored", [](const PySimulation& s) { return s.result.metrics.attenuation.censored; })
      .def_property_readonly("peak_endpoint_deflection_m", [](const PySimulation& s) { return s.result.metrics.peak_endpoint_deflection_m; })
      .def_property_readonly("residual_deflection_m", [](const PySimulation& s) { return s.result.metrics.residual_deflection_m; })
      .def_property_readonly("max_abs_beta_rad", [](const PySimulation& s) { return s.result.metrics.max_abs_beta_rad; })
      .def_property_readonly("envelope_attenuation_time_s", [](const PySimulation& s) { return s.result.metrics.envelope_attenuation.time_s; })
      .def_property_readonly("decay_integral_m2_s", [](const PySimulation& s) { return s.result.metrics.decay_integral_m2_s; })
      .def_property_readonly("t", [](const PySimulation& s) { return array(s.result.response.t_s); }, "time [s]")
      .def_property_readonly("delta", [](const PySimulation& s) { return array(s.result.response.endpoint_deflection_m); },
                             "endpoint deflection [m]")
      .def_property_readonly("phi1", [](const PySimulation& s) { return array(s.result.response.phi1_m); }, "modal coordinate [m]")
      .def_property_readonly("beta", [](const PySimulation& s) { return array(s.result.response.beta_rad); },
                             "absorber angle [rad] (a point absorber's stroke [m])")
      .def_property_readonly("phi1_rate", [](const PySimulation& s) { return array(s.result.response.phi1_rate_m_s); }, "[m/s]")
      .def_property_readonly("beta_rate", [](const PySimulation& s) { return array(s.result.response.beta_rate_rad_s); }, "[rad/s]")
      .def_property_readonly("benefit", [](const PySimulation& s) -> py::object {
        if (!s.design) return py::none();
        return to_python(benefit_json(benefit_over_bare_arm(*s.model, s.result.metrics)));
      }, "the run against the bare arm (summary.json's benefit); None without an absorber")
      .def("modal_check", [](const PySimulation& s, int extra_modes) {
        if (!s.design) throw InputError("modal_check", "no absorber", "checks a design");
        if (extra_modes < 1 || extra_modes > kMaxModesAccepted - 1)
          throw InputError("extra_modes", std::to_string(extra_modes), "must be in [1, " + std::to_string(kMaxModesAccepted - 1) + "]");
        ModalConvergence c;
        {
          py::gil_scoped_release release;
          c = modal_convergence(*s.model, *s.design, extra_modes, 2);
        }
        return to_python(modal_convergence_json(c));
      }, py::arg("extra_modes") = 2, "the design with more beam modes, each calibrated like this run (absorber-sim --modal-check)")
      .def("to_dict", [](const PySimulation& s) { return to_python(s.summary()); }, "summary.json's keys and numbers")
      .def("__repr__", [](const PySimulation& s) {
        std::ostringstream os;
        os.precision(6);
        const Metrics& x = s.result.metrics;
        os << "Simulation(attenuation_time_s=" << x.attenuation.time_s << (x.attenuation.censored ? " (censored)" : "")
           << ", peak_endpoint_deflection_m=" << x.peak_endpoint_deflection_m << ", residual_deflection_m=" << x.residual_deflection_m
           << ", samples=" << s.result.response.t_s.size() << ")";
        return os.str();
      });

  m.def(
      "simulate",
      [](const PyModel& pm, const py::object& design, bool record, bool absorber) {
        PySimulation out;
        out.model = pm.model;
        if (absorber) out.design = design_of(*pm.model, design);
        {
          py::gil_scoped_release release;
          Workspace ws(*pm.model);
          SimulateOptions o;
          o.record = record;
          out.result = simulate(*pm.model, ws, out.design, o);
          if (!out.result.ok) throw SimulationError(out.result.failure);
          if (out.design && has_rod_kernel(*out.design)) out.activation = activation_at_impact(*pm.model, out.design);
        }
        return out;
      },
      py::arg("model"), py::arg("design") = py::none(), py::arg("record") = true, py::arg("absorber") = true,
      "Simulates the model with a design dict (keys as in a scenario's \"absorber\"; None: the scenario's design). "
      "absorber=False: the arm alone. Raises ValueError for a bad design, RuntimeError for a failed simulation.");

  m.def(
      "slow_flow",
      [](const PyModel& pm, const py::object& design) {
        const AbsorberDesign d = design_of(*pm.model, design);
        if (!has_rod_kernel(d)) throw InputError("design", "family " + to_string(d.family), "the slow flow is the 2:1 rod's (rod-2to1)");
        SlowFlowResult sf;
        {
          py::gil_scoped_release release;
          sf = run_slow_flow(*pm.model, d, {});
        }
        if (!sf.ok) throw SimulationError(sf.failure);
        return to_python(slow_flow_summary_json(*pm.model, d, sf));
      },
      py::arg("model"), py::arg("design") = py::none(), "The slow flow (eqs 56-61) of a rod design: absorber-sim --model slowflow's summary.");

  m.def(
      "activation",
      [](const PyModel& pm, const py::object& design) {
        const AbsorberDesign d = design_of(*pm.model, design);
        if (!has_rod_kernel(d)) throw InputError("design", "family " + to_string(d.family), "the activation estimate is the 2:1 rod's");
        ActivationEstimate a;
        {
          py::gil_scoped_release release;
          a = activation_at_impact(*pm.model, d);
        }
        json j = json::object();
        add_activation_json(j, a);
        return to_python(j);
      },
      py::arg("model"), py::arg("design") = py::none(), "The slow flow's activation estimate at the impact (threshold, engages, ...).");

  m.def(
      "optimize",
      [](const py::object& bounds, std::optional<int> threads, const py::object& callback) {
        OptimizeProblem p = py::isinstance<py::str>(bounds) ? read_bounds_file(bounds.cast<std::string>())
                                                            : parse_bounds(to_json_value(bounds));
        if (threads) p.options.threads = *threads;
        std::string why;
        if (!p.options.IsValid(&why)) throw InputError(why);
        std::atomic<bool> stop{false};
        bool keyboard_interrupt = false;
        std::optional<py::error_already_set> callback_error;
        const auto progress = [&](const OptimizeProgress& pr) {
          py::gil_scoped_acquire acquire;
          if (PyErr_CheckSignals() != 0) {  // Ctrl-C: stop like the CLI (the best so far is returned), then raise
            PyErr_Clear();
            keyboard_interrupt = true;
            stop = true;
          }
          if (callback.is_none() || stop) return;
          try {
            py::dict d;
            d["phase"] = pr.phase;
            d["iteration"] = pr.iteration;
            d["iterations"] = pr.iterations;
            d["best_objective_s"] = pr.best_objective_s;
            d["evaluations"] = pr.evaluations;
            const py::object r = callback(d);
            if (!r.is_none() && !r.cast<bool>()) stop = true;  // False stops the search
          } catch (py::error_already_set& e) {
            callback_error = std::move(e);
            stop = true;
          }
        };
        OptimizeSummary s;
        std::shared_ptr<const Model> model;
        {
          py::gil_scoped_release release;
          model = std::make_shared<const Model>(build_model(p.scenario));
          s = optimize(*model, p.options, progress, &stop);
        }
        if (callback_error) throw *callback_error;
        if (keyboard_interrupt) {
          PyErr_SetNone(PyExc_KeyboardInterrupt);
          throw py::error_already_set();
        }
        json out = optimum_json(*model, s);
        out["history"] = json::array();
        for (const PsoIteration& h : s.pso.history)
          out["history"].push_back({{"iteration", h.iteration}, {"best_objective_s", h.best}, {"mean_objective_s", h.mean}, {"inertia", h.inertia}});
        out["all_evaluations"] = json::array();
        for (const DesignEvaluation& e : s.evaluations) out["all_evaluations"].push_back(evaluation_json(e));
        if (s.multi) out["multi_objective"] = multi_objective_json(s, /*with_archive=*/true);  // the whole front
        out["pareto_mass"] = json::array();
        for (const ParetoPoint& pt : s.pareto_mass) out["pareto_mass"].push_back({{"evaluation", pt.evaluation}, {"objective_s", pt.objective_s}, {"m_kg", pt.other}, {"knee", pt.knee}});
        return to_python(out);
      },
      py::arg("bounds"), py::arg("threads") = py::none(), py::arg("callback") = py::none(),
      "Runs absorber-opt's search on a bounds dict or file: returns optimum.json's dict plus history, "
      "all_evaluations and pareto_mass (a multi-objective search: multi_objective with the whole archive). callback(progress: dict) after each iteration; returning False stops "
      "the search (the best so far is returned, 'interrupted': True). Ctrl-C stops it too, then raises KeyboardInterrupt.");
}
