// Element kinematics and stored energy (method.md §2, §3). See element.hpp for the model.
//
// Implementation notes (performance: this runs for every element every RHS evaluation).
// - The trilinear field is written in its modal form x(xi) = sum_m c_m prod_{i in m} xi_i over
//   the 8 subsets m of {xi, eta, zeta}; the c_m are a 3-stage butterfly (Walsh-Hadamard) of the
//   corner positions, and dx/dxi at any point is a short combination of them. The gradient goes
//   back through the transposed butterflies. Reference data is then one 3x3 matrix per point.
// - The 8 Gauss points are processed struct-of-arrays so the compiler vectorizes across them;
//   the reductions over points are kept in separate scalar loops (no -ffast-math needed).
// - J^(-1/3) by a bit-level guess and 4 Newton steps (relative error ~1e-16): std::cbrt was a
//   quarter of the run time.
#include "kessler/element.hpp"

#include <Eigen/LU>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <sstream>
#include <stdexcept>
#include <string>

namespace kessler {
namespace {

constexpr double g = 0.57735026918962576451;  // 1/sqrt(3), 2-point Gauss abscissa
// Natural coordinates of the Gauss points (point q has the signs of corner q) and the centroid.
constexpr double gauss_xi[8] = {-g, g, -g, g, -g, g, -g, g};
constexpr double gauss_eta[8] = {-g, -g, g, g, -g, -g, g, g};
constexpr double gauss_zeta[8] = {-g, -g, -g, -g, g, g, g, g};
constexpr double centroid_coord[1] = {0.0};

inline double corner_sign(int a, int c) { return ((a >> c) & 1) ? 1.0 : -1.0; }

// c[m] = sum_a H(m, a) v[a], H(m, a) = prod_{bits i of m} s_i(a): the modal coefficients (times
// 8) of the trilinear field with corner values v. In place.
inline void to_modes(double c[8][3]) {
#pragma GCC unroll 3
  for (int bit = 1; bit < 8; bit <<= 1)
#pragma GCC unroll 8
    for (int a = 0; a < 8; ++a)
      if (!(a & bit))
        for (int i = 0; i < 3; ++i) {
          const double lo = c[a][i], hi = c[a | bit][i];
          c[a][i] = lo + hi;
          c[a | bit][i] = hi - lo;
        }
}
// Transpose of to_modes: gradient in the modes -> gradient in the corner values. In place.
inline void from_modes(double c[8][3]) {
#pragma GCC unroll 3
  for (int bit = 1; bit < 8; bit <<= 1)
#pragma GCC unroll 8
    for (int a = 0; a < 8; ++a)
      if (!(a & bit))
        for (int i = 0; i < 3; ++i) {
          const double s = c[a][i], d = c[a | bit][i];
          c[a][i] = s - d;
          c[a | bit][i] = s + d;
        }
}

// First guess of |x|^(-1/3) with the sign of x (relative error < 3.5 % for normal |x|): exponent
// / 3 by integer arithmetic on the bits. x = 0 gives inf, so a collapsed element yields NaN/inf
// rather than a finite wrong energy.
inline double inverse_cbrt_guess(double x) {
  const double ax = std::fabs(x);
  if (ax == 0) return HUGE_VAL;
  std::int64_t i;
  std::memcpy(&i, &ax, sizeof i);
  i = 0x553ef0d844d013aaLL - i / 3;
  double y;
  std::memcpy(&y, &i, sizeof y);
  return x < 0 ? -y : y;
}

// Deviatoric energy and its gradient at N points. Per point q with A_q = (dX/dxi)^(-1)/8:
//   D = 8 dx/dxi from the modes, F = D A, Ee = 1/2 (J^(-2/3) C - I) - Ep,
//   w_q = V0_q Ee:Ee,  dW_q/dF = 2 mu (1 - d) V0_q [J^(-2/3) F Ee - 1/3 (Ee:Cbar) F^(-T)]
// (from dEe = 1/2 dCbar, dC = dF^T F + F^T dF, dJ^(-2/3) = -2/3 J^(-2/3) F^(-T):dF), and
// dW/dD = dW/dF A^T, accumulated into the mode gradient gc.
struct PointSums {
  double w = 0;                // sum_q V0_q Ee:Ee
  double Ee[6] = {};           // sum_q V0_q Ee, (xx, yy, zz, xy, yz, zx)
  double J0 = 0, Ee0[6] = {};  // J and Ee of the first point
};

// Always inlined, so that each build of element_response (below) has its own copy.
// Cubic: A_q is cubic_scale times the identity at every point (ElementReference::cubic_scale),
// so F = D A and B = P A^T are scalings; the products with A's zero entries that the general
// rule adds are exact zeros, so both rules give the same numbers.
template <int N, bool Cubic>
__attribute__((always_inline)) inline void deviatoric_points(const double c[8][3], const double* A, const double* V0, const double* xi,
                       const double* eta, const double* zeta, const double Ep[6], double two_mu_d,
                       bool want_gradient, double gc[8][3], PointSums& sums, double cubic_scale) {
  double F[9][N], cof[9][N], J[N], y[N];
  // Kinematics, vectorized over the points. Matrices row-major: index 3 i + j.
  for (int q = 0; q < N; ++q) {
    const double e = eta[q], z = zeta[q], x = xi[q];
    const double ez = e * z, xz = x * z, xe = x * e;
    double D[9];
    for (int i = 0; i < 3; ++i) {
      D[3 * i + 0] = c[1][i] + e * c[3][i] + z * c[5][i] + ez * c[7][i];
      D[3 * i + 1] = c[2][i] + x * c[3][i] + z * c[6][i] + xz * c[7][i];
      D[3 * i + 2] = c[4][i] + x * c[5][i] + e * c[6][i] + xe * c[7][i];
    }
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j)
        F[3 * i + j][q] = Cubic ? D[3 * i + j] * cubic_scale
                                : D[3 * i] * A[j * N + q] + D[3 * i + 1] * A[(3 + j) * N + q] +
                                      D[3 * i + 2] * A[(6 + j) * N + q];
    // cof(F) = J F^(-T), columns are the cross products of the columns of F.
    for (int k = 0; k < 3; ++k) {
      const int k1 = (k + 1) % 3, k2 = (k + 2) % 3;
      for (int i = 0; i < 3; ++i) {
        const int i1 = (i + 1) % 3, i2 = (i + 2) % 3;
        cof[3 * i + k][q] = F[3 * i1 + k1][q] * F[3 * i2 + k2][q] - F[3 * i2 + k1][q] * F[3 * i1 + k2][q];
      }
    }
    J[q] = F[0][q] * cof[0][q] + F[3][q] * cof[3][q] + F[6][q] * cof[6][q];
  }
  for (int q = 0; q < N; ++q) y[q] = inverse_cbrt_guess(J[q]);  // bit operations: scalar
  double B[9][N], w[N], Ee[6][N];
  for (int q = 0; q < N; ++q) {
    double yq = y[q];
    for (int it = 0; it < 4; ++it) yq += yq * (1.0 - J[q] * yq * yq * yq) * (1.0 / 3.0);
    const double jm23 = yq * yq, inv_J = yq * yq * yq;  // J^(-2/3), 1/J (real cube root)
    double f[9];
    for (int k = 0; k < 9; ++k) f[k] = F[k][q];
    // C = F^T F (symmetric), Ee = 1/2 (J^(-2/3) C - I) - Ep.
    const double Cxx = f[0] * f[0] + f[3] * f[3] + f[6] * f[6];
    const double Cyy = f[1] * f[1] + f[4] * f[4] + f[7] * f[7];
    const double Czz = f[2] * f[2] + f[5] * f[5] + f[8] * f[8];
    const double Cxy = f[0] * f[1] + f[3] * f[4] + f[6] * f[7];
    const double Cyz = f[1] * f[2] + f[4] * f[5] + f[7] * f[8];
    const double Czx = f[2] * f[0] + f[5] * f[3] + f[8] * f[6];
    const double exx = 0.5 * (jm23 * Cxx - 1) - Ep[0], eyy = 0.5 * (jm23 * Cyy - 1) - Ep[1];
    const double ezz = 0.5 * (jm23 * Czz - 1) - Ep[2], exy = 0.5 * jm23 * Cxy - Ep[3];
    const double eyz = 0.5 * jm23 * Cyz - Ep[4], ezx = 0.5 * jm23 * Czx - Ep[5];
    Ee[0][q] = exx, Ee[1][q] = eyy, Ee[2][q] = ezz, Ee[3][q] = exy, Ee[4][q] = eyz, Ee[5][q] = ezx;
    const double EeEe = exx * exx + eyy * eyy + ezz * ezz + 2 * (exy * exy + eyz * eyz + ezx * ezx);
    w[q] = V0[q] * EeEe;
    // Ee:Cbar with Cbar = I + 2 (Ee + Ep).
    const double EeCbar = exx + eyy + ezz + 2 * EeEe +
                          2 * (exx * Ep[0] + eyy * Ep[1] + ezz * Ep[2] + 2 * (exy * Ep[3] + eyz * Ep[4] + ezx * Ep[5]));
    const double k1 = two_mu_d * V0[q] * jm23, k2 = two_mu_d * V0[q] * EeCbar * inv_J * (1.0 / 3.0);
    // P = k1 F Ee - k2 cof, then B = P A^T.
    double P[9];
    for (int i = 0; i < 3; ++i) {
      const double a = f[3 * i], b = f[3 * i + 1], cc = f[3 * i + 2];
      P[3 * i + 0] = k1 * (a * exx + b * exy + cc * ezx) - k2 * cof[3 * i + 0][q];
      P[3 * i + 1] = k1 * (a * exy + b * eyy + cc * eyz) - k2 * cof[3 * i + 1][q];
      P[3 * i + 2] = k1 * (a * ezx + b * eyz + cc * ezz) - k2 * cof[3 * i + 2][q];
    }
    for (int i = 0; i < 3; ++i)
      for (int k = 0; k < 3; ++k)
        B[3 * i + k][q] = Cubic ? P[3 * i + k] * cubic_scale
                                : P[3 * i] * A[(3 * k) * N + q] + P[3 * i + 1] * A[(3 * k + 1) * N + q] +
                                      P[3 * i + 2] * A[(3 * k + 2) * N + q];
  }
  // Reductions over the points.
  for (int q = 0; q < N; ++q) {
    sums.w += w[q];
    for (int k = 0; k < 6; ++k) sums.Ee[k] += V0[q] * Ee[k][q];
  }
  sums.J0 = J[0];
  for (int k = 0; k < 6; ++k) sums.Ee0[k] = Ee[k][0];
  if (!want_gradient) return;
  // dW/dc_m = sum_q sum_{i in m} dW/dD_{:,i} prod_{j in m, j != i} xi_j.
  for (int q = 0; q < N; ++q) {
    const double e = eta[q], z = zeta[q], x = xi[q];
    const double ez = e * z, xz = x * z, xe = x * e;
    for (int i = 0; i < 3; ++i) {
      const double b0 = B[3 * i][q], b1 = B[3 * i + 1][q], b2 = B[3 * i + 2][q];
      gc[1][i] += b0;
      gc[2][i] += b1;
      gc[4][i] += b2;
      gc[3][i] += e * b0 + x * b1;
      gc[5][i] += z * b0 + x * b2;
      gc[6][i] += z * b1 + e * b2;
      gc[7][i] += ez * b0 + xz * b1 + xe * b2;
    }
  }
}

// Sub-element volume V = 1/6 (x_f - x_8) . (d1 x d2) with the face diagonals d1 = x_2 - x_0,
// d2 = x_3 - x_1 (their cross product is twice the vector area of the quadrilateral, which is
// the sum over its edges of the fan of tetrahedra from x_f). v: corner positions relative to x_8.
struct SubVolume {
  Eigen::Vector3d u, d1, d2, n;  // x_f - x_8, diagonals, d1 x d2
  double V;
};
inline Eigen::Vector3d col(const double v[8][3], int a) { return Eigen::Vector3d(v[a][0], v[a][1], v[a][2]); }
inline SubVolume sub_element_volume(const double v[8][3], int j) {
  const int* f = element_face[j];
  SubVolume s;
  const Eigen::Vector3d p0 = col(v, f[0]), p1 = col(v, f[1]), p2 = col(v, f[2]), p3 = col(v, f[3]);
  s.u = 0.25 * (p0 + p1 + p2 + p3);
  s.d1 = p2 - p0;
  s.d2 = p3 - p1;
  s.n = Eigen::Vector3d(s.d1[1] * s.d2[2] - s.d1[2] * s.d2[1], s.d1[2] * s.d2[0] - s.d1[0] * s.d2[2],
                        s.d1[0] * s.d2[1] - s.d1[1] * s.d2[0]);
  s.V = s.u.dot(s.n) / 6.0;
  return s;
}
inline Eigen::Vector3d cross(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return Eigen::Vector3d(a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]);
}
// Adds scale * dV/dv_a to the corner gradient; dV/dx_8 = -sum over the corners (translation
// invariance), applied by the caller.
inline void add_sub_volume_gradient(const SubVolume& s, int j, double scale, double grad[8][3]) {
  const int* f = element_face[j];
  const Eigen::Vector3d gu = (scale / 24.0) * s.n;         // dV/du, shared by the 4 corners
  const Eigen::Vector3d g1 = (scale / 6.0) * cross(s.d2, s.u);  // dV/dd1
  const Eigen::Vector3d g2 = (scale / 6.0) * cross(s.u, s.d1);  // dV/dd2
  for (int i = 0; i < 3; ++i) {
    grad[f[0]][i] += gu[i] - g1[i];
    grad[f[1]][i] += gu[i] - g2[i];
    grad[f[2]][i] += gu[i] + g1[i];
    grad[f[3]][i] += gu[i] + g2[i];
  }
}

inline void relative_corners(const std::array<Eigen::Vector3d, 9>& x, double v[8][3]) {
  for (int a = 0; a < 8; ++a)
    for (int i = 0; i < 3; ++i) v[a][i] = x[a][i] - x[element_body_centre][i];
}

inline Eigen::Matrix3d symmetric(const double s[6]) {
  Eigen::Matrix3d m;
  m << s[0], s[3], s[5], s[3], s[1], s[4], s[5], s[4], s[2];
  return m;
}

// eta = A xi, A the centroid's (dX/dxi)^(-1) / 8: the weights of modes 1, 2, 4 in F xi.
inline std::array<double, 3> centre_tie_eta(const ElementReference& ref, const Eigen::Vector3d& xi) {
  std::array<double, 3> eta;
  for (int r = 0; r < 3; ++r) eta[r] = ref.centroid_A[r][0] * xi[0] + ref.centroid_A[r][1] * xi[1] + ref.centroid_A[r][2] * xi[2];
  return eta;
}

// t = xbar + F xi - x_8 from the modes c of the corners relative to the body centre.
inline void tie_vector(const double c[8][3], const std::array<double, 3>& eta, double t[3]) {
  for (int i = 0; i < 3; ++i) t[i] = 0.125 * c[0][i] + eta[0] * c[1][i] + eta[1] * c[2][i] + eta[2] * c[4][i];
}

}  // namespace

std::array<Eigen::Vector3d, 9> cube_element_positions(const Eigen::Vector3d& centre, double a) {
  std::array<Eigen::Vector3d, 9> X;
  for (int n = 0; n < 8; ++n)
    X[n] = centre + 0.5 * a * Eigen::Vector3d(corner_sign(n, 0), corner_sign(n, 1), corner_sign(n, 2));
  X[element_body_centre] = centre;
  return X;
}

ElementReference make_element_reference(const std::array<Eigen::Vector3d, 9>& X) {
  ElementReference ref;
  double v[8][3], c[8][3];
  relative_corners(X, v);
  std::memcpy(c, v, sizeof c);
  to_modes(c);
  ref.volume = 0;
  for (int q = 0; q < 9; ++q) {
    const bool centroid = q == ElementReference::centroid_point;
    const double x = centroid ? 0 : gauss_xi[q], e = centroid ? 0 : gauss_eta[q], z = centroid ? 0 : gauss_zeta[q];
    Eigen::Matrix3d J0;  // dX/dxi (the modes carry a factor 8)
    for (int i = 0; i < 3; ++i) {
      J0(i, 0) = (c[1][i] + e * c[3][i] + z * c[5][i] + e * z * c[7][i]) / 8;
      J0(i, 1) = (c[2][i] + x * c[3][i] + z * c[6][i] + x * z * c[7][i]) / 8;
      J0(i, 2) = (c[4][i] + x * c[5][i] + e * c[6][i] + x * e * c[7][i]) / 8;
    }
    const double det = J0.determinant();
    if (!(det > 0)) {
      std::ostringstream msg;
      msg << "element reference is degenerate or inverted: det(dX/dxi) = " << det
          << (centroid ? std::string(" at the centroid") : " at Gauss point " + std::to_string(q));
      throw std::invalid_argument(msg.str());
    }
    const Eigen::Matrix3d A = J0.inverse() / 8;
    for (int r = 0; r < 3; ++r)
      for (int k = 0; k < 3; ++k) (centroid ? ref.centroid_A[r][k] : ref.gauss_A[r][k][q]) = A(r, k);
    ref.point_volume[q] = det;  // Gauss weight 1 (2-point rule)
    if (!centroid) ref.volume += det;  // exact: det(dX/dxi) is at most quadratic in each coordinate
  }
  ref.point_volume[ElementReference::centroid_point] = ref.volume;
  // An axis-aligned cube (every element of a lattice) has the same diagonal A everywhere.
  const double scale = ref.centroid_A[0][0];
  bool cubic = scale != 0;
  for (int r = 0; r < 3; ++r)
    for (int k = 0; k < 3; ++k) {
      const double expected = r == k ? scale : 0.0;
      cubic = cubic && ref.centroid_A[r][k] == expected;
      for (int q = 0; q < 8; ++q) cubic = cubic && ref.gauss_A[r][k][q] == expected;
    }
  ref.cubic_scale = cubic ? scale : 0.0;
  for (int j = 0; j < 6; ++j) {
    const SubVolume sv = sub_element_volume(v, j);
    ref.sub_volume[j] = sv.V;
    if (!(ref.sub_volume[j] > 0)) {
      std::ostringstream msg;
      msg << "element reference is degenerate or inverted: sub-element " << j << " volume "
          << ref.sub_volume[j];
      throw std::invalid_argument(msg.str());
    }
    ref.centre_volume_stiffness += sv.n.squaredNorm() / (36.0 * sv.V);  // dV_j/dx_8 = -n_j / 6
  }
  return ref;
}

double volume_stiffening(const ElementReference& ref, const std::array<Eigen::Vector3d, 9>& x) {
  double v[8][3];
  relative_corners(x, v);
  double stiffness = 0;
  for (int j = 0; j < 6; ++j) stiffness += sub_element_volume(v, j).n.squaredNorm() / (36.0 * ref.sub_volume[j]);
  return stiffness / ref.centre_volume_stiffness;
}

SubElementVolumes sub_element_volumes(const std::array<Eigen::Vector3d, 9>& x) {
  SubElementVolumes out;
  double v[8][3];
  relative_corners(x, v);
  for (int j = 0; j < 6; ++j) {
    const SubVolume sv = sub_element_volume(v, j);
    out.V[j] = sv.V;
    // add_sub_volume_gradient's terms, face corner by face corner.
    const Eigen::Vector3d gu = sv.n / 24.0, g1 = cross(sv.d2, sv.u) / 6.0, g2 = cross(sv.u, sv.d1) / 6.0;
    out.gradient[j][0] = gu - g1;
    out.gradient[j][1] = gu - g2;
    out.gradient[j][2] = gu + g1;
    out.gradient[j][3] = gu + g2;
    out.gradient[j][4] = -4.0 * gu;
  }
  return out;
}

std::array<double, 6> sub_element_volume_values(const std::array<Eigen::Vector3d, 9>& x) {
  std::array<double, 6> V;
  double v[8][3];
  relative_corners(x, v);
  for (int j = 0; j < 6; ++j) V[j] = sub_element_volume(v, j).V;
  return V;
}

Eigen::Vector3d centre_tie_vector(const ElementReference& ref, const std::array<Eigen::Vector3d, 9>& x,
                                  const Eigen::Vector3d& tie_offset) {
  double c[8][3], t[3];
  relative_corners(x, c);
  to_modes(c);
  tie_vector(c, centre_tie_eta(ref, tie_offset), t);
  return Eigen::Vector3d(t[0], t[1], t[2]);
}

bool relax_centre_tie(const ElementReference& ref, const std::array<Eigen::Vector3d, 9>& x, double yield_length,
                      Eigen::Vector3d& tie_offset) {
  const Eigen::Vector3d t = centre_tie_vector(ref, x, tie_offset);
  const double length = t.norm();
  if (!(length > yield_length)) return false;
  // F xi_new = F xi - (1 - yield_length / |t|) t, at fixed positions.
  const Eigen::Matrix3d F = element_deformation_gradient(ref, x, ElementReference::centroid_point);
  const Eigen::Vector3d next = tie_offset - F.inverse() * ((1.0 - yield_length / length) * t);
  if (!next.allFinite()) return false;
  tie_offset = next;
  return true;
}

Eigen::Matrix3d element_deformation_gradient(const ElementReference& ref,
                                             const std::array<Eigen::Vector3d, 9>& x, int point) {
  double c[8][3];
  relative_corners(x, c);
  to_modes(c);
  const bool centroid = point == ElementReference::centroid_point;
  const double xi = centroid ? 0 : gauss_xi[point], e = centroid ? 0 : gauss_eta[point],
               z = centroid ? 0 : gauss_zeta[point];
  Eigen::Matrix3d D, A;
  for (int i = 0; i < 3; ++i) {
    D(i, 0) = c[1][i] + e * c[3][i] + z * c[5][i] + e * z * c[7][i];
    D(i, 1) = c[2][i] + xi * c[3][i] + z * c[6][i] + xi * z * c[7][i];
    D(i, 2) = c[4][i] + xi * c[5][i] + e * c[6][i] + xi * e * c[7][i];
  }
  for (int r = 0; r < 3; ++r)
    for (int k = 0; k < 3; ++k) A(r, k) = centroid ? ref.centroid_A[r][k] : ref.gauss_A[r][k][point];
  return D * A;
}

// The hottest kernel of a run with strength: built twice, for x86-64-v3 (AVX2, FMA) and for the
// baseline, and the loader picks the one the processor runs (about 1.5x faster with v3).
namespace {
template <bool Cubic>
__attribute__((always_inline)) inline ElementResult response(const ElementReference& ref, const std::array<Eigen::Vector3d, 9>& x,
                                                             const std::array<double, 9>& stretch,
                                                             const std::array<double, 9>& mass,
                                                             const ElementInternal& internal, double mu, double K,
                                                             Quadrature quadrature, VolumeLaw law,
                                                             double hourglass_fraction, double centre_tie) {
  ElementResult out;
  double v[8][3], c[8][3];
  relative_corners(x, v);
  std::memcpy(c, v, sizeof c);
  to_modes(c);
  const Eigen::Matrix3d& E = internal.plastic_strain;
  const double Ep[6] = {E(0, 0), E(1, 1), E(2, 2), E(0, 1), E(1, 2), E(2, 0)};
  const double two_mu_d = 2.0 * mu * (1.0 - internal.d);
  double gc[8][3] = {};  // dW/dc_m, then (from_modes) dW/dv_a for the corners

  // Deviatoric term.
  PointSums centroid;
  const bool full = quadrature == Quadrature::full;
  const double kappa = quadrature == Quadrature::stabilized ? hourglass_fraction : 0.0;
  deviatoric_points<1, Cubic>(c, &ref.centroid_A[0][0], &ref.point_volume[ElementReference::centroid_point],
                       centroid_coord, centroid_coord, centroid_coord, Ep, two_mu_d * (1.0 - kappa), !full, gc,
                       centroid, ref.cubic_scale);
  out.J = centroid.J0;
  out.deviatoric_stress = two_mu_d * symmetric(centroid.Ee0);
  if (kappa > 0) {
    PointSums gauss;
    deviatoric_points<8, Cubic>(c, &ref.gauss_A[0][0][0], ref.point_volume.data(), gauss_xi, gauss_eta, gauss_zeta, Ep,
                         two_mu_d * kappa, true, gc, gauss, ref.cubic_scale);
    out.deviatoric_energy = 0.5 * two_mu_d * ((1.0 - kappa) * centroid.w + kappa * gauss.w);
    out.mean_deviatoric_stress =
        two_mu_d * ((1.0 - kappa) * symmetric(centroid.Ee0) + (kappa / ref.volume) * symmetric(gauss.Ee));
  } else if (full) {
    PointSums gauss;
    deviatoric_points<8, Cubic>(c, &ref.gauss_A[0][0][0], ref.point_volume.data(), gauss_xi, gauss_eta, gauss_zeta, Ep,
                         two_mu_d, true, gc, gauss, ref.cubic_scale);
    out.deviatoric_energy = 0.5 * two_mu_d * gauss.w;
    out.mean_deviatoric_stress = (two_mu_d / ref.volume) * symmetric(gauss.Ee);
  } else {
    out.deviatoric_energy = 0.5 * two_mu_d * centroid.w;
    out.mean_deviatoric_stress = out.deviatoric_stress;
  }
  // Centre tie, W = 1/2 (1 - d) k |t|^2 with t = xbar + F xi_p - x_8 (xbar the corners' mean,
  // where the trilinear map puts the body centre; F the centroid deformation gradient; xi_p the
  // tie's plastic offset): zero for every linear field, counted with the deviatoric term. In the
  // modes, xbar - x_8 = c_0 / 8 and F xi_p = sum_r (A xi_p)_r c_(1,2,4)_r.
  if (centre_tie > 0) {
    double t[3];
    const std::array<double, 3> eta = centre_tie_eta(ref, internal.tie_offset);
    tie_vector(c, eta, t);
    const double k = centre_tie * (1.0 - internal.d);
    out.deviatoric_energy += 0.5 * k * (t[0] * t[0] + t[1] * t[1] + t[2] * t[2]);
    for (int i = 0; i < 3; ++i) {
      gc[0][i] += 0.125 * k * t[i];
      gc[1][i] += eta[0] * k * t[i];
      gc[2][i] += eta[1] * k * t[i];
      gc[4][i] += eta[2] * k * t[i];
    }
  }
  from_modes(gc);

  // Volumetric term, W_j = 1/2 V0_j K [(1 - D) <r_j>^2 (+ <-r_j>^2 two-sided)],
  // r_j = V_j/V0_j - theta_j, theta_j = sum_k w_k F_k^3 / sum_k w_k with the mass shares
  // w = m/6 (body centre), m/24 (corners).
  double w[9], wJ[9], dwJ[9];  // w_k, w_k F_k^3 and its F-derivative 3 w_k F_k^2
  for (int k = 0; k < 9; ++k) {
    const double F = stretch[k];
    w[k] = mass[k] * (k == element_body_centre ? 1.0 / 6.0 : 1.0 / 24.0);
    wJ[k] = w[k] * F * F * F;
    dwJ[k] = 3.0 * w[k] * F * F;
    out.stretch_force[k] = 0;
  }
  const double K_tension = K * (1.0 - internal.D);
  const double K_compression = law == VolumeLaw::two_sided ? K : 0.0;
  double W_vol = 0;
  for (int j = 0; j < 6 && K > 0; ++j) {
    const int* f = element_face[j];
    const double inv_W = 1.0 / (w[8] + w[f[0]] + w[f[1]] + w[f[2]] + w[f[3]]);
    const double theta = (wJ[8] + wJ[f[0]] + wJ[f[1]] + wJ[f[2]] + wJ[f[3]]) * inv_W;
    const double V0 = ref.sub_volume[j];
    const SubVolume sv = sub_element_volume(v, j);
    const double r = sv.V / V0 - theta;
    out.sub_volume[j] = sv.V;
    out.opening[j] = r;
    const double Kj = r > 0 ? K_tension : K_compression;
    if (r == 0 || Kj == 0) continue;  // closed (or fully damaged): no energy, no force
    W_vol += 0.5 * Kj * V0 * r * r;
    add_sub_volume_gradient(sv, j, Kj * r, gc);  // dW_j/dV_j = K_j r
    // Stretch force -dW_j/dtheta dtheta/dF_k = K_j V0_j r 3 w_k F_k^2 / W_j.
    const double s = Kj * V0 * r * inv_W;
    out.stretch_force[8] += s * dwJ[8];
    for (int a = 0; a < 4; ++a) out.stretch_force[f[a]] += s * dwJ[f[a]];
  }
  out.volumetric_energy = W_vol;

  // Centre forces: corners -dW/dv_a; the body centre enters only through v_a = x_a - x_8.
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  for (int a = 0; a < 8; ++a) {
    out.centre_force[a] = -Eigen::Vector3d(gc[a][0], gc[a][1], gc[a][2]);
    sum -= out.centre_force[a];
  }
  out.centre_force[8] = sum;
  return out;
}
}  // namespace

#if defined(__GNUC__) && defined(__x86_64__) && !defined(__clang__)
__attribute__((target_clones("arch=x86-64-v3", "default")))
#endif
ElementResult element_response(const ElementReference& ref, const std::array<Eigen::Vector3d, 9>& x,
                               const std::array<double, 9>& stretch, const std::array<double, 9>& mass,
                               const ElementInternal& internal, double mu, double K,
                               Quadrature quadrature, VolumeLaw law, double hourglass_fraction, double centre_tie) {
  if (ref.cubic_scale != 0)
    return response<true>(ref, x, stretch, mass, internal, mu, K, quadrature, law, hourglass_fraction, centre_tie);
  return response<false>(ref, x, stretch, mass, internal, mu, K, quadrature, law, hourglass_fraction, centre_tie);
}

}  // namespace kessler
