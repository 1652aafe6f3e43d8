#pragma once
// An absorber family as a type: everything the toolkit knows about one kind of absorber (its
// variables, its scenario keys, its rules, its tunings, its build sheet, the constants its
// dynamics read) behind one interface, and a registry that finds a family by name or id and lists
// them in a stable order. The rest of the toolkit asks the family instead of switching on its id.
//
// Why an abstract class and not a table of functions: a family is a few dozen operations, most of
// them shared by the point absorbers (PointFamily below); virtual functions with defaults let a
// new family override only what differs, and the compiler says which ones it must write.
//
// Internal (src/): the interface reads scenario JSON with the library's private ObjectReader.
// The public face of the registry is to_string(AbsorberFamily) and absorber_family_names().
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "absorber/model/absorber_family.hpp"
#include "absorber/model/scenario.hpp"

namespace absorber {

class Model;
struct Coefficients;
namespace families {
class Registry;
}

namespace detail {
class ObjectReader;
}

namespace families {

// One design variable: its name (with its unit in it), its unit alone, the default search range,
// whether a bounds file may put a bound at 0 (a damping may be 0, a mass may not), and its symbol
// in tables ("m3"; empty: the name).
struct Variable {
  std::string name;
  std::string unit;
  double lower = 0.0, upper = 0.0;
  bool may_be_zero = false;
  std::string symbol;
  const std::string& short_name() const { return symbol.empty() ? name : symbol; }
};

struct Range {
  double lower = 0.0, upper = 0.0;
};

// Which of the kernel's right-hand sides simulates the family's designs (src/dynamics/): the
// rod of eqs (25)-(26) (and its exact-model counterpart), or a point mass on a spring and damper
// at x2 = r, whose forces come from PointAbsorberConstants. The kernel stays where it is (moving
// it would change its floating-point operations); a family picks one of the two.
enum class Kernel { Rod, PointMass };

// What the build sheet (the report's "build it" table) lists for a design, with the mechanical
// demands worth a warning.
struct BuildSheet {
  nlohmann::json values;  // ordered as printed
  std::vector<std::string> warnings;
};

class Family {
 public:
  virtual ~Family() = default;

  // The id the registry gave it (the built-in three are the enum's values).
  AbsorberFamily id() const { return id_; }
  virtual std::string name() const = 0;                           // as in a scenario's "family"
  virtual std::vector<std::string> aliases() const { return {}; }  // other names find() accepts
  // What a sentence calls one variable of it ("a rod variable").
  virtual std::string noun() const { return name(); }
  virtual Kernel kernel() const = 0;
  // The project's bounds file of the family's search (absorber-compare's default, flag --noun()).
  virtual std::string bounds_file() const = 0;
  // Whether the reports give each variable its own column (tables) or entry (the summary's text)
  // under its symbol and unit (the rod's layout, older than the other families) rather than one
  // "name = value" column.
  virtual bool own_columns() const { return false; }
  // Whether a search's optimum.json names the family and its variables (the rod's files, older
  // than the other families, do not: their readers take a file without "family" for the rod's).
  virtual bool files_name_family() const { return true; }

  // The design vector: variables() in order; the first is always the added mass.
  virtual const std::vector<Variable>& variables() const = 0;
  std::vector<Range> default_box() const;
  // The family's variables at x set on `base` (whose other settings it keeps); to_vector() is the
  // way back (a point design's unset r_m or tuning reads 0: resolve() sets them).
  virtual AbsorberDesign to_design(const std::vector<double>& x, const AbsorberDesign& base) const = 0;
  virtual std::vector<double> to_vector(const AbsorberDesign& d) const = 0;
  virtual double added_mass_kg(const AbsorberDesign& d) const = 0;
  // The design with its defaults made explicit on this model (its tuning resolved).
  virtual AbsorberDesign resolve(const Model& model, const AbsorberDesign& d) const { (void)model; return d; }

  // The scenario's "absorber" block: read (over the defaults in `a`; every key checked) and
  // written (what read() reads back); validate() holds the rules that do not depend on how the
  // scenario was written (also run after --set).
  virtual void read(detail::ObjectReader& r, AbsorberSettings& a) const = 0;
  virtual nlohmann::json to_json(const AbsorberSettings& a) const = 0;
  virtual void validate(const Scenario& s, const std::string& prefix) const = 0;
  // The report's design object: the family's variables by name (and "family" where not the
  // default); read back by design_from_json().
  virtual nlohmann::json design_json(const AbsorberDesign& d) const;
  AbsorberDesign design_from_json(const nlohmann::json& j, const AbsorberDesign& base) const;
  // A bounds file's "variables" block: a range per variable, every key checked; then the
  // family's rule on the box against the arm (check_box).
  std::vector<Range> read_box(const nlohmann::json& variables, const Scenario& s) const;
  virtual void check_box(const std::vector<Range>& box, const Scenario& s) const = 0;

  // --set name=value on a scenario of this family: true if the name is one of its own (and set).
  virtual bool apply_override(Scenario& s, const std::string& name, double x, const std::string& value) const = 0;
  virtual std::vector<std::string> override_names() const = 0;
  // After the override's validation: e.g. the TMD's tuning pair made explicit.
  virtual void after_override(Scenario& s) const { (void)s; }

  // Why a candidate design cannot be simulated (nullopt: it can); the rod's mass-matrix check
  // needs the dynamics layer and stays with the objective (objective.cpp).
  virtual std::optional<std::string> rejection(const Model& model, const AbsorberDesign& d) const = 0;

  // How far the absorber sticks out of the link, over l2 (a bounds file's rod_fits_on_link): 0 if it fits.
  virtual double fit_violation(const ArmParameters& arm, const AbsorberDesign& d) const { (void)arm, (void)d; return 0.0; }

  // The tunings a point family knows, by name ("warburton", ...; empty for the rod).
  virtual std::vector<std::string> tunings() const { return {}; }
  // The classical designs a search's optimum is set beside in the reports, by name, at the
  // optimum's own mass and position (the TMD's Warburton and Den Hartog tunings); none by default.
  virtual std::vector<std::pair<std::string, AbsorberDesign>> reference_tunings(const Model& model, const AbsorberDesign& d) const {
    (void)model, (void)d;
    return {};
  }
  // The constants the point-mass kernel reads (nullopt for a family of another kernel).
  virtual std::optional<PointAbsorberConstants> point_constants(const Model& model, const AbsorberDesign& d,
                                                                const Coefficients& arm) const {
    (void)model, (void)d, (void)arm;
    return std::nullopt;
  }

  // The objectives: the added mass's name, the absorber's largest coordinate's name and unit text
  // (the rod swings, beta in rad; a point mass strokes, in m), and the extra names a
  // multi-objective search may use beside the attenuation objectives.
  std::string mass_objective() const { return variables().front().name; }
  virtual std::string coordinate_objective() const = 0;
  virtual std::string coordinate_unit_text() const = 0;
  virtual std::string coordinate_label() const = 0;  // a table's column header
  virtual std::string coordinate_symbol() const = 0;  // in a sentence's "max |beta|"
  virtual std::string coordinate_unit() const = 0;    // "rad", "m"
  virtual std::vector<std::string> objective_names() const = 0;

  // The build sheet of a design as run: its largest coordinate, its spring k22 (the rod) and a
  // torque limit if the search had one.
  virtual BuildSheet build_sheet(const Model& model, const AbsorberDesign& d, double largest_coordinate, double k22,
                                 const std::optional<double>& torque_limit) const = 0;
  // A point design's spring in absorber-sim's summary: the constants' JSON (added to `a`) and the
  // text's design line (ending in a newline); nothing for a family without point constants.
  virtual void constants_json(const PointAbsorberConstants& k, nlohmann::json& a) const { (void)k, (void)a; }
  virtual std::string design_line(const PointAbsorberConstants& k) const { (void)k; return ""; }
  // The design with its spring as built (the constants it ran with made explicit), for sweeps
  // that change the arm under it: the TMD's k and c replace its ratios.
  virtual AbsorberDesign as_built(const AbsorberDesign& d, const PointAbsorberConstants& k) const { (void)k; return d; }
  // One line of the comparison's "as built" column.
  virtual std::string built_text(double k22, const std::optional<PointAbsorberConstants>& k) const = 0;

 private:
  friend class Registry;
  AbsorberFamily id_ = AbsorberFamily::Rod2to1;
};

// The registry. Built-in families first (rod-2to1, tmd, nes: the enum's order; then tmd-end-stops,
// id 3, which has no enum value), then any added.
// add() is for start-up (a test, a program's main), before any simulation runs: the registry is
// not locked. It throws std::invalid_argument if the name or an alias is taken.
AbsorberFamily add(std::unique_ptr<Family> family);
const std::vector<const Family*>& all();
const Family* find(const std::string& name_or_alias);  // nullptr if none
const Family& get(AbsorberFamily id);                  // std::out_of_range if not registered
inline const Family& of(const AbsorberDesign& d) { return get(d.family); }

// The built-in families (one file each).
std::unique_ptr<Family> make_rod_2to1();
std::unique_ptr<Family> make_tmd();
std::unique_ptr<Family> make_nes();
// Added through the registry after the three (no enum value): the TMD in a housing with end stops.
std::unique_ptr<Family> make_tmd_end_stops();
// The end stops' contact law (src/dynamics/dynamics.hpp's end_stop_force), in units of the
// contact's frequency omega_c: the restitution at damping ratio zeta and dashpot rate limit
// r omega_c, and the damping ratio that gives restitution e in (0, 1] (tmd_end_stops.cpp).
double stop_contact_restitution(double zeta, double rate_limit_ratio);
double stop_damping_ratio_for_restitution(double e, double rate_limit_ratio);

// Shared by the point absorbers (a mass m at r on the link, the point-mass kernel): m_kg and r_m,
// their rules, the constants common to every tuning. tmd.cpp and nes.cpp add the spring.
class PointFamily : public Family {
 public:
  Kernel kernel() const override { return Kernel::PointMass; }
  double added_mass_kg(const AbsorberDesign& d) const override { return d.point.m_kg; }
  void validate(const Scenario& s, const std::string& prefix) const override;
  void check_box(const std::vector<Range>& box, const Scenario& s) const override;
  std::optional<std::string> rejection(const Model& model, const AbsorberDesign& d) const override;
  std::string coordinate_objective() const override { return "max_abs_stroke_m"; }
  std::string coordinate_unit_text() const override { return " m stroke"; }
  std::string coordinate_label() const override { return "max abs(stroke) [m]"; }
  std::string coordinate_symbol() const override { return "stroke"; }
  std::string coordinate_unit() const override { return "m"; }
  std::vector<std::string> objective_names() const override { return {"m_kg", "residual_deflection_m", "max_abs_stroke_m"}; }
  BuildSheet build_sheet(const Model& model, const AbsorberDesign& d, double largest_coordinate, double k22,
                         const std::optional<double>& torque_limit) const override;

 protected:
  // m_kg and r_m of the block (the family's own keys follow in read()).
  void read_mass(detail::ObjectReader& r, PointAbsorberDesign& p) const;
  nlohmann::json mass_json(const AbsorberSettings& a) const;
  // The spring's own range rules (beyond m and r, which validate() checks).
  virtual void validate_spring(const PointAbsorberDesign& p, const std::string& at) const = 0;
  virtual std::optional<std::string> reject_spring(const PointAbsorberDesign& p) const { (void)p; return std::nullopt; }
  // The build sheet's spring rows.
  virtual void spring_sheet(const PointAbsorberConstants& k, nlohmann::json& j) const = 0;
  // m, r, u1(r), mu and the classical tunings at this mu: what every tuning starts from.
  PointAbsorberConstants common_constants(const Model& model, const AbsorberDesign& d, const Coefficients& arm) const;
};

// The scenario-level helpers the families share with scenario.cpp.
std::string shortest(double v);  // the shortest text that reads back as v (error messages)

}  // namespace families
}  // namespace absorber
