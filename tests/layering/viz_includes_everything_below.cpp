// Must compile: viz sees every module below it (the control of tests/layering/check_layering.py).
#include "cas/cyclidic_cas.h"
#include "common/error.h"
#include "geometry/circle.h"
#include "mesh/polygon_mesh.h"
#include "surface/curvature.h"
#include "viz/render.h"
#include "volume/miquel.h"

int dupinLayeringControl() {
  return 0;
}
