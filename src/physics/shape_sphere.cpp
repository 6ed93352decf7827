// Shapes "sphere" (diameter) and "hollow_sphere" (diameter, inner_diameter), centred on the
// body's center.
#include <cmath>

#include "kessler/scene_geometry.hpp"

namespace kessler {

namespace {

constexpr double pi = 3.14159265358979323846;

class Sphere : public Shape {
 public:
  const char* name() const override { return "sphere"; }
  std::vector<std::string> fields() const override { return {"diameter"}; }
  void validate(const BodyGeometry& body) const override { shape_checks::positive(body, "diameter", body.diameter); }
  double smallest_dimension(const BodyGeometry& body) const override { return body.diameter; }
  Eigen::Vector3d half_extent(const BodyGeometry& body) const override {
    return Eigen::Vector3d::Constant(0.5 * body.diameter);
  }
  bool contains(const BodyGeometry& body, const Eigen::Vector3d& r, double tol) const override {
    return !(r.norm() > 0.5 * body.diameter + tol);
  }
  double volume(const BodyGeometry& body) const override {
    const double D = body.diameter;
    return pi / 6.0 * D * D * D;
  }
  double wave_extent(const BodyGeometry& body, int) const override { return body.diameter; }
};

class HollowSphere final : public Sphere {
 public:
  const char* name() const override { return "hollow_sphere"; }
  std::vector<std::string> fields() const override { return {"diameter", "inner_diameter"}; }
  void validate(const BodyGeometry& body) const override {
    Sphere::validate(body);
    shape_checks::inner_smaller(body);
  }
  double smallest_dimension(const BodyGeometry& body) const override {
    return 0.5 * (body.diameter - body.inner_diameter);  // the wall
  }
  bool contains(const BodyGeometry& body, const Eigen::Vector3d& r, double tol) const override {
    const double d = r.norm();
    if (d > 0.5 * body.diameter + tol) return false;
    return d >= 0.5 * body.inner_diameter - tol;
  }
  double volume(const BodyGeometry& body) const override {
    const double D = body.diameter, Di = body.inner_diameter;
    return pi / 6.0 * (D * D * D - Di * Di * Di);
  }
};

}  // namespace

const Shape& sphere_shape() {
  static const Sphere shape;
  return shape;
}

const Shape& hollow_sphere_shape() {
  static const HollowSphere shape;
  return shape;
}

}  // namespace kessler
