#pragma once
/// Quadratic Bernstein polynomials B_i(t) = C(2,i) (1-t)^(2-i) t^i and their derivatives, the
/// basis of the rational biquadratic patches and triquadratic cells.

namespace dupin {

inline void bernstein2(double t, double b[3]) {
  const double s = 1.0 - t;
  b[0] = s * s;
  b[1] = 2.0 * s * t;
  b[2] = t * t;
}

inline void bernstein2Derivative(double t, double d[3]) {
  d[0] = -2.0 * (1.0 - t);
  d[1] = 2.0 - 4.0 * t;
  d[2] = 2.0 * t;
}

} // namespace dupin
