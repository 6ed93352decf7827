// Element kinematics and stored energy of the strength model (method.md §2, §3): the deviatoric
// term (1 - d) V0e mu Ee:Ee and the volumetric term of the six sub-elements, which ties their
// volumes to the particle Jacobians: the report's tension-only form
// sum_j 1/2 (1 - D) V0^(j) K <V^(j)/V0^(j) - theta^(j)>^2, or its two-sided (bonded) form
// sum_j 1/2 V0^(j) K [(1 - D) <r_j>^2 + <-r_j>^2], of one BCC element, with their exact
// gradients in the 9 particle centres and the 9 particle stretches. Pointwise and PETSc-free:
// the element loop calls element_response() for every intact element.
//
// Nodes. 0..7 are the corner particles, node = di + 2 dj + 4 dk: the element of the body centre
// with LatticeSite::cell (i, j, k) has corner (i + di, j + dj, k + dk), (di, dj, dk) in {0,1}^3;
// node 8 is the body-centre particle. The natural coordinates of corner a are
// (xi, eta, zeta)_a = (2 di - 1, 2 dj - 1, 2 dk - 1); the reference must be right-handed in them
// (positive Jacobian), which the lattice order gives.
//
// Deformation gradient. F(q) = sum_a x_a (x) dN_a/dX(q) over the 8 corners, trilinear N_a.
// Positions enter relative to the body centre, so the result is exactly translation invariant
// and does not lose digits to large absolute coordinates. The body centre does not enter F: its
// deviatoric force is zero (to round-off; it is minus the sum of the corner forces).
//
// Deviatoric energy, per quadrature point q with reference volume V0_q:
//   Ebar = 1/2 (J^(-2/3) C - I), C = F^T F, J = det F, Ee = Ebar - Ep,
//   W_dev = (1 - d) mu sum_q V0_q Ee(F_q):Ee(F_q).
// J^(-2/3) is taken with the real cube root, so an inverted element (J < 0) still has a finite,
// smooth energy, but W_dev(-F) = W_dev(F): it does not resist inversion (the sub-element
// volumes go negative, so the tension term is closed; only contact pushes back). Fail elements
// at J <= 0 (or a small positive threshold). J = 0 exactly gives NaN/inf.
// Quadrature::centroid: one point at the centroid, V0_q = the reference element volume.
// Quadrature::full (default): 2x2x2 Gauss, V0_q = det(dX/dxi)(q) (Gauss weights 1).
// Both weights sum to the same reference volume, so linear fields give identical energies.
// Why full is the default: the one-point rule sees F(centroid) only, and the 12 hourglass modes
// (u = eps a h e_c, h = xi eta, eta zeta, zeta xi, xi eta zeta) leave F(centroid) = I, so they
// cost no energy and nothing bounds them (test_element.cpp: HourglassModes..., FullQuadrature...,
// which also counts the zero-energy modes of the Hessian: 19 one-point, 7 full). With 2x2x2
// Gauss every hourglass mode has positive energy (14/9, 4/3 or 20/27 mu V0e eps^2) and the only
// zero-energy modes of W_dev are the 7 linear ones: rigid motions and the uniform dilation,
// which the particles' EOS and the tension term carry. The volumetric part is not in W_dev, so
// full integration cannot lock volumetrically; it is stiffer in bending of coarse meshes (shear
// locking), the price of needing no hourglass-control parameter. Cost: about 2x the one-point rule.
//
// Volumetric energy. Six pyramid sub-elements, j = 0..5 for the faces -x, +x, -y, +y, -z, +z
// (normals in the lattice axes / natural coordinates): apex the body centre, base one face.
//   V^(j) = 1/3 (x_f - x_8) . A_f = sum over the 4 face edges (a, b), oriented outward, of the
//   tetra volume (x_8, x_f, x_a, x_b); x_f = mean of the face's 4 corners, A_f its vector area.
// The six sum to the volume of the face-centroid polyhedron, which equals the volume of the
// trilinear hexahedron exactly (the flux of x through a bilinear face is x_f . A_f), whatever
// x_8 is. theta^(j) is the mean of F_k^3 over the 5 particles of sub-element j weighted by the
// mass each has inside it: the body centre lies wholly in its cube and is shared by the six
// sub-elements (m/6 each), a corner particle has 1/8 of itself in the cube, shared by the three
// sub-elements of its faces there (m/24): weights 1/2 for the body centre and 1/8 per corner in
// a uniform lattice. With these weights a uniform expansion relaxes every particle to the same
// stretch and the composite modulus is that of two springs in series, K c/(1 + c) for a term of
// modulus c K (method.md §10); weighting by the whole particle masses instead loads the corners
// 4x and caps it at 0.735 K.
//   r_j = V^(j)/V0^(j) - theta^(j) (the opening),
//   W_vol = sum_j 1/2 V0^(j) K (1 - D) <r_j>^2              VolumeLaw::tension (method.md eq. 3)
//   W_vol = sum_j 1/2 V0^(j) K [(1 - D) <r_j>^2 + <-r_j>^2]  VolumeLaw::two_sided
// <x> = max(x, 0). Both are C1 at r_j = 0. The two-sided form binds the particle Jacobians to
// the lattice volume in compression too (damage weakens only its tension side), so the particle
// EOS carries the body's volumetric response in any strain state; see hybrid_model.hpp.
//
// Forces are the exact analytic gradients: centre_force[a] = -dW/dx_a (W = W_dev + W_vol),
// stretch_force[k] = -dW/dF_k (only W_vol depends on the stretches). They sum to zero (internal
// forces) and are objective. Energies are in units of mu (or K) times length^3.
//
// Quadrature::stabilized: the one-point energy plus a fraction kappa (hourglass_fraction) of what
// 2x2x2 Gauss adds to it, W_dev = (1 - kappa) W_centroid + kappa W_full. kappa = 1 is full
// quadrature, kappa = 0 the one-point rule; in between every hourglass mode keeps a positive
// energy, kappa times its full-quadrature value, and the plastic flow, judged on the centroid
// stress, relaxes all but that fraction of the non-uniform elastic strain. Why it exists: in
// large plastic flow the full rule stores elastic energy in the element's non-uniform strain
// that the one plastic strain per element cannot relax (4-10 % of the impact energy at the
// foot of a Taylor rod, released later as spring-back).
//
// Centre tie (centre_tie = k > 0; the lattice volume, which has no penalty to hold the body
// centre): W_tie = 1/2 (1 - d) k |xbar + F xi_p - x_8|^2, xbar the mean of the 8 corners, F the
// centroid deformation gradient, xi_p the tie's plastic offset (ElementInternal), added to
// deviatoric_energy. Zero for linear fields, objective; without it the body centre sits in a
// spring of stiffness K a / 36 (the corners' patch volumes) and resonates with shear waves.
// It yields (relax_centre_tie) so that plastic flow does not store energy in it, at a stretch
// set by the element's yield stress plus a friction on its pressure (HybridModel).
//
// Cost (one call, 2-core EPYC, -O3 -march=x86-64-v2): ~270 ns centroid, ~540 ns full (~360 ns
// full with -march=x86-64-v3, which element.cpp builds as a second version the loader picks on
// processors that have it); no allocation.
#pragma once
#include <Eigen/Core>
#include <array>

namespace kessler {

enum class Quadrature { centroid, full, stabilized };
enum class VolumeLaw { tension, two_sided };

constexpr int element_nodes = 9;       // 8 corners + body centre
constexpr int element_body_centre = 8; // node index of the body-centre particle
constexpr int element_sub_elements = 6;

// Corners of the face of sub-element j, ordered counter-clockwise seen from outside.
constexpr int element_face[6][4] = {
    {0, 4, 6, 2},  // -x
    {1, 3, 7, 5},  // +x
    {0, 1, 5, 4},  // -y
    {2, 6, 7, 3},  // +y
    {0, 2, 3, 1},  // -z
    {4, 5, 7, 6},  // +z
};

// Reference geometry of one element, computed once (at set-up) and reused every RHS. It depends
// on the reference positions only through X_a - X_8, so all elements of one lattice (same cube
// edge a, same orientation) can share a single ElementReference.
// Quadrature points: 0..7 the Gauss points (xi, eta, zeta) = (+-1, +-1, +-1)/sqrt(3), point q with
// the signs of corner q; centroid_point the centroid.
struct ElementReference {
  static constexpr int centroid_point = 8;
  double volume = 0;                  // V0e, reference volume of the trilinear hexahedron
  std::array<double, 6> sub_volume{}; // V0^(j)
  // Quadrature data, laid out struct-of-arrays over the Gauss points so that the point loop
  // vectorizes: A = (dX/dxi)^(-1) / 8 (the 1/8 of the shape functions folded in), and
  // V0_q = det(dX/dxi) (Gauss weights 1). point_volume[centroid_point] = volume.
  double gauss_A[3][3][8] = {};
  double centroid_A[3][3] = {};
  std::array<double, 9> point_volume{};
  // Nonzero when A is this multiple of the identity at every point (an axis-aligned cube): the
  // kernel then scales instead of multiplying by A, with the same result.
  double cubic_scale = 0;
  // sum_j |dV_j/dx_8|^2 / V0_j: the stiffness of the sub-element volumes on the body centre
  // (4 a for a cube of edge a), the one the stable step counts.
  double centre_volume_stiffness = 0;
};

// Throws std::invalid_argument when the reference is degenerate or inverted: a non-positive
// Jacobian det(dX/dxi) at the centroid or at a Gauss point, or a non-positive sub-element volume.
ElementReference make_element_reference(const std::array<Eigen::Vector3d, 9>& X);

// The element's internal variables (they travel with the body-centre particle, method.md §2).
struct ElementInternal {
  Eigen::Matrix3d plastic_strain = Eigen::Matrix3d::Zero();  // Ep, symmetric
  double d = 0;  // deviatoric damage, in [0, 1]
  double D = 0;  // normal (tension) damage, in [0, 1]
  // Centre tie's plastic offset xi_p (reference frame): the tie rests at x_8 = xbar + F xi_p.
  Eigen::Vector3d tie_offset = Eigen::Vector3d::Zero();
};

// What the right-hand side and the energy balance take from an element.
struct ElementForces {
  double deviatoric_energy = 0;                 // W_dev
  double volumetric_energy = 0;                 // W_vol
  std::array<Eigen::Vector3d, 9> centre_force;  // -dW/dx_a
  std::array<double, 9> stretch_force{};        // -dW/dF_k
};

struct ElementResult : ElementForces {
  double J = 1;  // det F at the centroid
  // S = 2 mu (1 - d) Ee at the centroid, whatever the quadrature (method.md §4 yield and flow).
  // A material-frame tensor (like Ee, Ep): unchanged by rigid rotations.
  Eigen::Matrix3d deviatoric_stress = Eigen::Matrix3d::Zero();
  // Volume mean over the quadrature points, sum_q V0_q S_q / V0e = -(1/V0e) dW_dev/dEp: with it
  // the plastic work V0e S:dEp is the exact first-order drop of W_dev. Equals deviatoric_stress
  // for Quadrature::centroid and for homogeneous deformations.
  Eigen::Matrix3d mean_deviatoric_stress = Eigen::Matrix3d::Zero();
  // With a volumetric term (K > 0; zero without):
  std::array<double, 6> sub_volume{};           // V^(j), current
  std::array<double, 6> opening{};              // r_j = V^(j)/V0^(j) - theta^(j) (> 0: in tension)
};

// x: current centres (node order as the reference positions); stretch: particle stretches F_k;
// mass: particle masses (> 0; only their ratios within a sub-element matter). mu: shear modulus,
// K: modulus of the volumetric term. The damages scale the terms as given ((1 - d), (1 - D));
// a fully failed element (d = D = 1) returns zero energy and forces, but the caller should skip
// eroded elements altogether.
ElementResult element_response(const ElementReference& ref, const std::array<Eigen::Vector3d, 9>& x,
                               const std::array<double, 9>& stretch, const std::array<double, 9>& mass,
                               const ElementInternal& internal, double mu, double K,
                               Quadrature quadrature = Quadrature::full, VolumeLaw law = VolumeLaw::tension,
                               double hourglass_fraction = 0.1, double centre_tie = 0);

// The centre tie's stretch t = xbar + F xi_p - x_8 (F at the centroid): W_tie = 1/2 (1 - d) k |t|^2.
Eigen::Vector3d centre_tie_vector(const ElementReference& ref, const std::array<Eigen::Vector3d, 9>& x,
                                  const Eigen::Vector3d& tie_offset);
// The stretch at which the centre tie of an element of edge a yields (docs/method.md §2a): the
// von Mises elastic strain at yield times a, where the stress is the element's yield stress Y plus
// a friction f on its pressure P beyond onset (all in one pressure unit):
// a (Y + f <P - onset>) / (3 mu).
inline double centre_tie_yield_length(double edge, double yield_stress, double pressure, double friction, double onset,
                                      double mu) {
  const double excess = pressure > onset ? pressure - onset : 0.0;
  return edge * (yield_stress + friction * excess) / (3.0 * mu);
}

// The tie's plastic flow, a radial return at fixed positions: when |t| exceeds yield_length,
// tie_offset moves so that t keeps its direction and |t| = yield_length, and the function returns
// true (the tie's energy can only fall). Unchanged, false, otherwise.
bool relax_centre_tie(const ElementReference& ref, const std::array<Eigen::Vector3d, 9>& x, double yield_length,
                      Eigen::Vector3d& tie_offset);

// F at one point of ElementReference (0..7 Gauss, ElementReference::centroid_point).
Eigen::Matrix3d element_deformation_gradient(const ElementReference& ref,
                                             const std::array<Eigen::Vector3d, 9>& x, int point);

// The stiffness of the sub-element volumes on the body centre at the current corners, over the
// reference's (ElementReference::centre_volume_stiffness): 1 for a rigid motion, s^4 for a
// uniform scaling by s. |dV_j/dx_8| is a third of the face's vector area, so faces stretched by
// distortion stiffen the volumetric term beyond the stable step's reference estimate.
double volume_stiffening(const ElementReference& ref, const std::array<Eigen::Vector3d, 9>& x);

// The six sub-element volumes V^(j) at the current centres and their exact gradients in the
// five centres of each: gradient[j][c] = dV^(j)/dx for c = 0..3 the face's corners
// element_face[j][c] and c = 4 the body centre (the five sum to zero).
struct SubElementVolumes {
  std::array<double, 6> V{};
  std::array<std::array<Eigen::Vector3d, 5>, 6> gradient;
  // dV^(j)/dx_a for any node a = 0..8 (zero for the corners off face j).
  Eigen::Vector3d of(int j, int a) const {
    if (a == element_body_centre) return gradient[j][4];
    for (int c = 0; c < 4; ++c)
      if (element_face[j][c] == a) return gradient[j][c];
    return Eigen::Vector3d::Zero();
  }
};
SubElementVolumes sub_element_volumes(const std::array<Eigen::Vector3d, 9>& x);
// The volumes alone.
std::array<double, 6> sub_element_volume_values(const std::array<Eigen::Vector3d, 9>& x);

// Reference positions of the element on lattice cell with body centre `centre` and edge a:
// corner a at centre + a (di - 1/2, dj - 1/2, dk - 1/2), body centre at `centre`.
std::array<Eigen::Vector3d, 9> cube_element_positions(const Eigen::Vector3d& centre, double a);

}  // namespace kessler
