#pragma once
// What the single- and multi-objective swarms share: their random numbers, the box check, the
// initial swarm and the velocity rule. One place, so that both follow the same settings exactly.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <random>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "absorber/search/pso.hpp"

namespace absorber::detail {

// Uniform [0, 1) from the top 53 bits of mt19937_64: the same numbers on every platform (the
// standard distributions are not specified bit for bit).
class Uniform {
 public:
  explicit Uniform(std::uint64_t seed) : engine_(seed) {}
  double operator()() { return static_cast<double>(engine_() >> 11) * 0x1.0p-53; }
  // The engine's whole state as text (the standard's stream format), and back: a checkpoint.
  std::string state() const {
    std::ostringstream os;
    os << engine_;
    return os.str();
  }
  void set_state(const std::string& text) {
    std::istringstream is(text);
    is >> engine_;
    if (!is) throw std::invalid_argument("Uniform::set_state: not an mt19937_64 state");
  }
  // An index in [0, n): the floor of a uniform draw.
  std::size_t index(std::size_t n) {
    const auto i = static_cast<std::size_t>((*this)() * static_cast<double>(n));
    return i < n ? i : n - 1;
  }

 private:
  std::mt19937_64 engine_;
};

inline void check_box(const Box& box, const char* who) {
  const std::size_t d = box.dim();
  if (d == 0 || box.upper.size() != d) throw std::invalid_argument(std::string(who) + ": box dimensions differ or are zero");
  for (std::size_t j = 0; j < d; ++j)
    if (!(box.lower[j] < box.upper[j]) || !std::isfinite(box.lower[j]) || !std::isfinite(box.upper[j]))
      throw std::invalid_argument(std::string(who) + ": box dimension " + std::to_string(j) + " must have finite lower < upper");
}

struct Swarm {
  std::vector<std::vector<double>> x, v;
  std::vector<double> vmax;  // |v_d| <= clamp fraction * range_d
};

// Positions uniform in the box, velocities uniform in [-vmax, vmax]; per particle x then v, per
// variable.
inline Swarm initial_swarm(const PsoOptions& o, const Box& box, Uniform& rnd) {
  const std::size_t n = static_cast<std::size_t>(o.swarm_size), d = box.dim();
  Swarm s;
  s.vmax.resize(d);
  for (std::size_t j = 0; j < d; ++j) s.vmax[j] = o.velocity_clamp_fraction * (box.upper[j] - box.lower[j]);
  s.x.assign(n, std::vector<double>(d));
  s.v = s.x;
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t j = 0; j < d; ++j) {
      s.x[i][j] = box.lower[j] + rnd() * (box.upper[j] - box.lower[j]);
      s.v[i][j] = (2.0 * rnd() - 1.0) * s.vmax[j];
    }
  return s;
}

// One particle's move towards its own best and its leader, inertia w; two draws per variable.
// Leaving the box: it stops at the bound it crossed and loses that velocity component.
inline void move_particle(const PsoOptions& o, const Box& box, double w, const std::vector<double>& own_best,
                          const std::vector<double>& leader, const std::vector<double>& vmax, std::vector<double>& x,
                          std::vector<double>& v, Uniform& rnd) {
  for (std::size_t j = 0; j < x.size(); ++j) {
    const double r1 = rnd(), r2 = rnd();
    double vj = w * v[j] + o.cognitive * r1 * (own_best[j] - x[j]) + o.social * r2 * (leader[j] - x[j]);
    vj = std::clamp(vj, -vmax[j], vmax[j]);
    double xj = x[j] + vj;
    if (xj < box.lower[j]) {
      xj = box.lower[j];
      vj = 0.0;
    } else if (xj > box.upper[j]) {
      xj = box.upper[j];
      vj = 0.0;
    }
    x[j] = xj;
    v[j] = vj;
  }
}

}  // namespace absorber::detail
