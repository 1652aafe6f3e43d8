#pragma once
// Breaks the rule on purpose: a public header includes an internal one.
#include "model/internal.hpp"
