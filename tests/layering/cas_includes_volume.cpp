// Must not compile: cas is below volume (cmake/DupinModules.cmake). tests/layering/check_layering.py.
#include "volume/miquel.h"
