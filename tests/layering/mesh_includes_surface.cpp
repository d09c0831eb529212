// Must not compile: mesh is below surface (cmake/DupinModules.cmake). tests/layering/check_layering.py.
#include "surface/curvature.h"
