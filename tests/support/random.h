#pragma once
/// Seeded random inputs for property tests: every test that draws random data uses a fixed seed
/// so that a failure can be reproduced.
#include <Eigen/Core>
#include <Eigen/Geometry>

#include <random>

namespace dupin::test {

class Rng {
public:
  explicit Rng(unsigned seed) : gen_(seed) {}
  double uniform(double a = 0.0, double b = 1.0) { return std::uniform_real_distribution<double>(a, b)(gen_); }
  double normal(double sigma = 1.0) { return std::normal_distribution<double>(0.0, sigma)(gen_); }
  int integer(int a, int b) { return std::uniform_int_distribution<int>(a, b)(gen_); }
  Eigen::Vector3d point(double r = 1.0) { return {uniform(-r, r), uniform(-r, r), uniform(-r, r)}; }
  Eigen::Vector3d unitVector() {
    Eigen::Vector3d v(normal(), normal(), normal());
    return v.normalized();
  }
  /// A uniformly random rotation (unit quaternion from four normals).
  Eigen::Matrix3d rotation() {
    Eigen::Quaterniond q(normal(), normal(), normal(), normal());
    return q.normalized().toRotationMatrix();
  }

private:
  std::mt19937_64 gen_;
};

} // namespace dupin::test
