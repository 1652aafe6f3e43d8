// The reference designs' runs shared by a study's searches (reference_runs.hpp).
#include "search/reference_runs.hpp"

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <optional>

#include "absorber/model/model.hpp"
#include "absorber/model/scenario.hpp"

namespace absorber::detail {

namespace {

// Each value by its bytes, field by field (never a struct's bytes: its padding is not a value),
// with a separator so that no two sequences of fields read alike.
class Identity {
 public:
  Identity& add(double v) {
    std::uint64_t bits;
    std::memcpy(&bits, &v, sizeof bits);
    return text(std::to_string(bits));
  }
  Identity& add(const std::optional<double>& v) { return v ? text("some").add(*v) : text("none"); }
  Identity& add(long v) { return text(std::to_string(v)); }
  Identity& text(const std::string& s) {
    s_ += std::to_string(s.size());
    s_ += ':';
    s_ += s;
    s_ += ';';
    return *this;
  }
  std::string str() && { return std::move(s_); }

 private:
  std::string s_;
};

void add_design(Identity& id, const AbsorberDesign& d) {
  id.add(d.m3_kg).add(d.c2_N_m_s_per_rad).add(d.rc3_m).add(d.r_m).add(static_cast<long>(d.family));
  const PointAbsorberDesign& p = d.point;
  id.add(p.m_kg).add(p.r_m).add(p.frequency_ratio).add(p.damping_ratio).add(p.k_N_per_m).add(p.c_N_s_per_m).add(p.k3_N_per_m3);
  id.add(static_cast<long>(p.own.count));
  for (std::size_t i = 0; i < p.own.count && i < p.own.entries.size(); ++i) id.text(p.own.entries[i].name.data()).add(p.own.entries[i].value);
}

}  // namespace

std::string reference_identity(const Model& model, const std::vector<AbsorberDesign>& designs, const EvaluationOptions& options) {
  Identity id;
  // The address alone names the model while it lives; its scenario and what building it resolved
  // guard against another model at a freed one's address.
  id.add(static_cast<long>(reinterpret_cast<std::uintptr_t>(&model)));
  id.text(to_json(model.scenario()).dump());
  const UncontrolledReference& u = model.uncontrolled();
  id.add(model.impact_speed_m_s()).add(static_cast<long>(model.calibration_iterations()));
  id.add(u.peak_endpoint_deflection_m).add(u.attenuation_time_s).add(static_cast<long>(u.censored)).add(u.residual_deflection_m);
  id.add(static_cast<long>(designs.size()));
  for (const AbsorberDesign& d : designs) add_design(id, d);
  const DesignConstraints& c = options.constraints;
  id.add(static_cast<long>(options.early_stopping)).add(static_cast<long>(options.objective));
  id.add(c.max_abs_beta_rad).add(c.max_spring_torque_N_m).add(c.max_added_mass_kg).add(static_cast<long>(c.rod_fits_on_link));
  return std::move(id).str();
}

std::vector<DesignEvaluation> ReferenceRuns::evaluate(const Model& model, const std::vector<AbsorberDesign>& designs,
                                                      const EvaluationOptions& options, int threads, bool& ran) {
  const std::string key = reference_identity(model, designs, options);
  std::promise<std::vector<DesignEvaluation>> mine;
  std::shared_future<std::vector<DesignEvaluation>> runs;
  {
    const std::lock_guard<std::mutex> lock(m_);
    ++asks_;
    const auto it = runs_.find(key);
    ran = it == runs_.end();
    if (ran) {
      runs = mine.get_future().share();
      runs_.emplace(key, runs);
    } else {
      ++repeats_;
      runs = it->second;
    }
  }
  if (!ran) return runs.get();  // a copy: the same bits
  try {
    BatchDesignEvaluator full(model, std::min<int>(threads, static_cast<int>(designs.size())), options);
    mine.set_value(full.evaluate(designs, {}));
  } catch (...) {
    mine.set_exception(std::current_exception());
  }
  return runs.get();
}

long ReferenceRuns::asks() const {
  const std::lock_guard<std::mutex> lock(m_);
  return asks_;
}

long ReferenceRuns::repeats() const {
  const std::lock_guard<std::mutex> lock(m_);
  return repeats_;
}

}  // namespace absorber::detail
