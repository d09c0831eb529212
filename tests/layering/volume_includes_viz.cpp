// Must not compile: volume is below viz (cmake/DupinModules.cmake). tests/layering/check_layering.py.
#include "viz/render.h"
