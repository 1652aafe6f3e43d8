// SUNDIALS 6.4.1 ERKStep and upstream SUNDIALS issue 311 (fixed in 6.7.0): ERKStep takes every
// Butcher table whose last node is c_s = 1 as first-same-as-last and starts each step from the
// previous step's last stage. Fehlberg 7(8) (c_13 = 1) is not FSAL, so its first stage is wrong.
// Shown here on x'' = -w^2 x (w = 226 rad/s, the link's frequency) with fixed steps against the
// closed form: ARKStep with the same table (every stage evaluated) has order 8; ERKStep has a
// lower observed order, 12 instead of 13 evaluations a step, and loses stability at 8 steps a period.
// This is why the kernel runs its explicit tables in ARKStep.
#include <cstdio>  // arkode_butcher.h uses FILE without including it
#include <arkode/arkode_arkstep.h>
#include <arkode/arkode_erkstep.h>
#include <gtest/gtest.h>
#include <nvector/nvector_serial.h>

#include <cmath>
#include <numbers>

namespace {

constexpr double w = 226.0, T = 1.0, A = 0.01;

int oscillator(double, N_Vector y, N_Vector yd, void*) {
  NV_Ith_S(yd, 0) = NV_Ith_S(y, 1);
  NV_Ith_S(yd, 1) = -w * w * NV_Ith_S(y, 0);
  return 0;
}

struct FixedStepRun {
  double error;  // |state - exact| / amplitude at T
  double rhs_per_step;
};

FixedStepRun fixed_step_run(bool erkstep, int steps_per_period) {
  SUNContext ctx = nullptr;
  SUNContext_Create(nullptr, &ctx);
  N_Vector y = N_VNew_Serial(2, ctx);
  NV_Ith_S(y, 0) = 0.0;
  NV_Ith_S(y, 1) = A * w;
  const double h = 2.0 * std::numbers::pi / w / steps_per_period;
  double t = 0.0;
  long nfe = 0, nfi = 0, nst = 0;
  void* mem = nullptr;
  if (erkstep) {
    mem = ERKStepCreate(oscillator, 0.0, y, ctx);
    ERKStepSetTableNum(mem, ARKODE_FEHLBERG_13_7_8);
    ERKStepSetFixedStep(mem, h);
    ERKStepSetMaxNumSteps(mem, 1000000);
    ERKStepSetStopTime(mem, T);
    ERKStepEvolve(mem, T, y, &t, ARK_NORMAL);
    ERKStepGetNumRhsEvals(mem, &nfe);
    ERKStepGetNumSteps(mem, &nst);
    ERKStepFree(&mem);
  } else {
    mem = ARKStepCreate(oscillator, nullptr, 0.0, y, ctx);
    ARKodeButcherTable B = ARKodeButcherTable_LoadERK(ARKODE_FEHLBERG_13_7_8);
    ARKStepSetTables(mem, B->q, B->p, nullptr, B);
    ARKodeButcherTable_Free(B);
    ARKStepSetFixedStep(mem, h);
    ARKStepSetMaxNumSteps(mem, 1000000);
    ARKStepSetStopTime(mem, T);
    ARKStepEvolve(mem, T, y, &t, ARK_NORMAL);
    ARKStepGetNumRhsEvals(mem, &nfe, &nfi);
    ARKStepGetNumSteps(mem, &nst);
    ARKStepFree(&mem);
  }
  EXPECT_NEAR(t, T, 1e-12);
  const double ex = NV_Ith_S(y, 0) - A * std::sin(w * T), ev = (NV_Ith_S(y, 1) - A * w * std::cos(w * T)) / w;
  const FixedStepRun r{std::hypot(ex, ev) / A, static_cast<double>(nfe) / static_cast<double>(nst)};
  N_VDestroy(y);
  SUNContext_Free(&ctx);
  return r;
}

}  // namespace

TEST(Integrator, ErkStepOfThisSundialsTakesFehlbergAsFirstSameAsLast) {
  const FixedStepRun ark16 = fixed_step_run(false, 16), ark32 = fixed_step_run(false, 32);
  const FixedStepRun erk16 = fixed_step_run(true, 16), erk32 = fixed_step_run(true, 32);
  const double ark_order = std::log2(ark16.error / ark32.error), erk_order = std::log2(erk16.error / erk32.error);
  // Measured 2026-12-14: ARKStep 7.9, ERKStep 6.7.
  EXPECT_GT(ark_order, 7.5);
  EXPECT_LT(erk_order, 7.2);
  EXPECT_GT(erk32.error, 30.0 * ark32.error);  // measured ~95x
  EXPECT_NEAR(ark32.rhs_per_step, 13.0, 0.05);  // every stage
  EXPECT_NEAR(erk32.rhs_per_step, 12.0, 0.05);  // the first stage copied from the last
  // At 8 steps a period the copied stage has destroyed ERKStep's stability; ARKStep is accurate.
  EXPECT_GT(fixed_step_run(true, 8).error, 1.0);
  EXPECT_LT(fixed_step_run(false, 8).error, 1e-4);
}
