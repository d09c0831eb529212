#pragma once
/// Miquel closure of a combinatorial cube of circles (GEOMETRY.md, "3D cyclidic structures").
#include <Eigen/Core>

namespace dupin {

/// Given seven vertices of a combinatorial cube whose three faces through p000 are circular,
/// returns the eighth vertex p111 that makes the other three faces circular (Miquel's theorem).
/// Closed form: invert in the unit sphere centred at p000, where the three faces through p000
/// become three coplanar lines; p111' is the second intersection of the circles
/// (p100', p110', p101') and (p010', p110', p011'), i.e. the mirror image of p110' in the line
/// through their centres; invert back. Throws std::domain_error for degenerate configurations
/// (coincident points, circles that do not meet in a second point).
Eigen::Vector3d miquelPoint(const Eigen::Vector3d& p000, const Eigen::Vector3d& p100, const Eigen::Vector3d& p010,
                            const Eigen::Vector3d& p001, const Eigen::Vector3d& p110, const Eigen::Vector3d& p101,
                            const Eigen::Vector3d& p011);

} // namespace dupin
