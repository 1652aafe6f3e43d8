#pragma once
// Breaks the rule on purpose: the model layer may not include analysis.
#include "absorber/analysis/slow_flow.hpp"
