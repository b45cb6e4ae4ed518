// The reservoir reaching into porescale: the layer check must refuse it.
#include "core/particles.h"
