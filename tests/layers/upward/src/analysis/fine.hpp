#pragma once
// Allowed: analysis includes a lower layer.
#include "model/good.hpp"
