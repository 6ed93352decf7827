// Shape "box": edge lengths size along x, y, z, axis-aligned and centred on the body's center.
#include <stdexcept>

#include "kessler/scene_geometry.hpp"

namespace kessler {

namespace {

class Box final : public Shape {
 public:
  const char* name() const override { return "box"; }
  std::vector<std::string> fields() const override { return {"size"}; }
  void validate(const BodyGeometry& body) const override {
    if (!(body.size.allFinite() && (body.size.array() > 0).all()))
      throw std::invalid_argument(shape_checks::option(body, "size") + " must have all three components > 0 (got (" +
                                  shape_checks::format(body.size.x()) + ", " + shape_checks::format(body.size.y()) +
                                  ", " + shape_checks::format(body.size.z()) + "))");
  }
  double smallest_dimension(const BodyGeometry& body) const override { return body.size.minCoeff(); }
  Eigen::Vector3d half_extent(const BodyGeometry& body) const override { return 0.5 * body.size; }
  bool contains(const BodyGeometry& body, const Eigen::Vector3d& r, double tol) const override {
    return ((r.cwiseAbs() - 0.5 * body.size).array() <= tol).all();
  }
  double volume(const BodyGeometry& body) const override { return body.size.prod(); }
  Eigen::Vector3d flat_face_extent(const BodyGeometry& body) const override { return body.size; }
  double wave_extent(const BodyGeometry& body, int d) const override { return body.size[d]; }
};

}  // namespace

const Shape& box_shape() {
  static const Box shape;
  return shape;
}

}  // namespace kessler
