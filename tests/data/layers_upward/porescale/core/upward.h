// An upward include: the layer check must refuse it.
#pragma once
#include "engine/simulation.h"
