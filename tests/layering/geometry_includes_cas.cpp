// Must not compile: geometry is below cas (cmake/DupinModules.cmake). tests/layering/check_layering.py.
#include "cas/cyclidic_cas.h"
