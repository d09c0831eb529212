// Must not compile: geometry depends on Eigen alone, not on common (cmake/DupinModules.cmake).
#include "common/error.h"
