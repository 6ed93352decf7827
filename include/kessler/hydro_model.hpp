// The hydrodynamic particle model (method.md §1, §3 contact, §6, §7): right-hand side of
// Hamilton's equations, stable step and energy balance, on plain arrays. PETSc-free.
#pragma once
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <memory>
#include <string>
#include <unordered_set>
#include <vector>

#include "kessler/element.hpp"
#include "kessler/eos.hpp"
#include "kessler/material.hpp"
#include "kessler/neighbour_search.hpp"
#include "kessler/pair_forces.hpp"
#include "kessler/plasticity.hpp"
#include "kessler/particle_state.hpp"
#include "kessler/symmetry.hpp"

namespace kessler {

// A material as the model uses it: parameters, EOS and the contact modulus law.
struct MaterialModel {
  Material material;
  std::shared_ptr<const Eos> eos;
  double bulk_modulus = 0;   // K0, Mbar
  double modulus_exponent = 0;
  double shear_modulus = 0;  // mu of the element deviatoric term (G0), Mbar
  // Strength beyond elasticity (set for materials of bodies with elements).
  std::shared_ptr<const YieldModel> yield;
  FailureParameters failure;
  explicit MaterialModel(const Material& m);
};

// Totals of the mirrored system (symmetry.hpp), internal units.
struct EnergyBalance {
  double kinetic = 0;        // sum p^2/2m + H^2/2M
  double internal = 0;       // sum m u(rho, s)
  double contact = 0;        // penalty energy
  double elastic = 0;        // element energy: deviatoric + tension
  double entropy = 0;
  double mass = 0;
  double momentum[3] = {0, 0, 0};
  std::size_t particles = 0;
  double total() const { return kinetic + internal + contact + elastic; }
  std::size_t elements = 0;  // intact elements
};

// What sets the stable step (method.md §7): the acoustic crossing h/(c_l + |v_rel|), the
// contact penalty on the centres, the stretch's breathing mode, the element volumetric term,
// the approach of particles that are not neighbours yet, min h / (spread of the velocities)
// over the whole model (the application reduces it over the ranks: ApproachBounds).
enum class StepMode { acoustic, contact, breathing, element, approach };
constexpr int step_mode_count = 5;
const char* step_mode_name(StepMode mode);
// Per mode, the smallest characteristic time over the particles (infinity: no particle has it).
struct StepTimes {
  std::array<double, step_mode_count> time;
  StepTimes() { time.fill(std::numeric_limits<double>::infinity()); }
  double operator[](StepMode m) const { return time[static_cast<int>(m)]; }
  // The mode of the smallest time.
  StepMode limiting() const {
    int k = 0;
    for (int q = 1; q < step_mode_count; ++q)
      if (time[q] < time[k]) k = q;
    return static_cast<StepMode>(k);
  }
  void merge(const StepTimes& o) {
    for (int q = 0; q < step_mode_count; ++q) time[q] = std::min(time[q], o.time[q]);
  }
};

// The owned particles' smallest radius and the box of their velocities: no two particles
// approach faster than the box's diagonal, so a step of C h_min / diagonal lets no pair close by
// more than C h_min, neighbours or not (a projectile still a gap away from its target).
struct ApproachBounds {
  double h_min = std::numeric_limits<double>::infinity();
  std::array<double, 3> v_lo{{std::numeric_limits<double>::infinity(), std::numeric_limits<double>::infinity(),
                              std::numeric_limits<double>::infinity()}};
  std::array<double, 3> v_hi{{-std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity(),
                              -std::numeric_limits<double>::infinity()}};
  void merge(const ApproachBounds& o) {
    h_min = std::min(h_min, o.h_min);
    for (int d = 0; d < 3; ++d) v_lo[d] = std::min(v_lo[d], o.v_lo[d]), v_hi[d] = std::max(v_hi[d], o.v_hi[d]);
  }
  // h_min over the spread (infinity when all move alike).
  double time() const {
    double s2 = 0;
    for (int d = 0; d < 3; ++d) s2 += (v_hi[d] - v_lo[d]) * (v_hi[d] - v_lo[d]);
    return s2 > 0 ? h_min / std::sqrt(s2) : std::numeric_limits<double>::infinity();
  }
};

// First numerical trouble met in an evaluation.
struct Trouble {
  bool found = false;
  std::size_t index = 0;     // local particle index
  std::string criterion;
  double value = 0;
};

struct ModelSettings {
  PairCoefficients pair;
  double skin = 0.3;         // Verlet skin as a fraction of the largest reference radius
  // Elements (method.md §3, §10). The sub-element volumetric term has the modulus
  // element_bulk_coefficient * K0. Bonded (default): the term is two-sided, and while an element
  // binds its particles the contact penalty between its corners and its body centre is off (the
  // element, not the contact lattice, carries them): the particle Jacobians then follow the
  // lattice volume in every strain state, so the particle EOS gives the body's bulk response and
  // Hugoniot (c K/(1 + c) for small strains), and the shear stiffness is the elements' mu. The
  // contact lattice alone is anisotropic: under uniaxial strain its particle stretch follows the
  // nearest-neighbour distance, not the volume, and in shear it has C44 = (c3 xi^2 / 4) K.
  // Not bonded (the report's construction, eq. 3): tension-only term of modulus c K0 (c = 1),
  // contact everywhere.
  bool bonded = true;
  // Lattice volume (bonded, docs/method.md §2a): a particle that only intact elements hold takes
  // its volume from them, F^3 = J_i, the mean of V^(j)/V0^(j) over the sub-elements around it,
  // and the EOS pressure acts on the centres through J_i; no penalty term, no breathing mode.
  // A particle leaves the lattice (own F, contact with its neighbours) when an element of it
  // begins to fail; an eroded element releases at once.
  bool lattice = false;
  // ... and its shock viscosity on each sub-element, a pressure
  // q = -rho l (linear cs + quadratic l <-dJ/dt>) dJ/dt with l = 2h (about the cell edge).
  double lattice_linear_viscosity = 0.1;
  double lattice_quadratic_viscosity = 1.0;
  // ... and the tie of each body centre to its corners' mean, this times (K + 4/3 mu) a: the
  // volumetric penalty that held it is gone (element.hpp, centre tie).
  double lattice_centre_stiffness = 1.0;
  // ... which yields when its stretch |t| exceeds this times a Y / (3 mu) (the von Mises elastic
  // strain at yield over the cell edge): plastic flow does not store energy in it (inf: elastic).
  double lattice_tie_yield = 1.0;
  // ... plus this friction coefficient times the element's pressure (compression only): the tie
  // then holds the body centre in its cube in a strong shock, where Y is small against P or zero
  // in a melt. With Y alone the tie yielded in the front, the centres lagged a quarter cell behind
  // their corners and stayed there, and the shocked column lost 20 % of its stress at 8 km/s.
  double lattice_tie_friction = 0.3;
  // ... on the pressure above this fraction of the material's bulk modulus K0: below it (a Taylor
  // rod, 1-7 GPa against K0 = 137 GPa for copper) the tie flows at Y as it must, or it stores
  // the energy of large plastic flow (the 210 m/s rod 5.7 % too long with the friction from P = 0).
  double lattice_tie_friction_onset = 0.1;
  // Failure criteria on the stress after the step's plastic flow (true), or on the elastic trial
  // stress before it (the report's order: the trial overshoot grows with the step, and in a shock
  // front it exceeds the failure shear stress of material that is only flowing).
  bool failure_after_flow = false;
  double element_bulk_coefficient = 100.0;
  // Selective mass scaling of the particles of bodies with strength: their stretch inertia
  // M = scale (3/5) m h0^2. The breathing mode is sub-grid motion that carries no momentum; more
  // inertia slows it without touching p. (Hydrodynamic bodies keep the sphere's M.)
  double stretch_inertia_scale = 1.0;
  double tangential_viscosity = 0.01;  // coefficient of the corner-centre tangential viscosity (as c0)
  Quadrature quadrature = Quadrature::full;
  double hourglass_fraction = 0.1;  // Quadrature::stabilized: share of the full rule
  // Yield when sqrt(3) tau > Y (von Mises, the convention of the tabulated yield data), or the
  // report's tau > Y.
  bool von_mises_yield = true;
  // Judge yield on the Cauchy stress (spatial_shear_stress) instead of the material-frame S of
  // method.md §4: the flow rule is the same, its target Y is scaled by tau(S) / tau(sigma').
  bool spatial_yield = false;
};

// What one pass of the once-per-step element updates did.
struct ElementUpdate {
  double plastic_work = 0;   // energy moved from elastic to entropy by plastic flow
  double damage_energy = 0;  // released by damage growth
  std::size_t yielded = 0, damaging = 0, eroded = 0;
  std::size_t released = 0;  // fully damaged elements that let their particles go this step
  std::size_t graced = 0;    // opened pairs that could not be paid for: out of contact until they separate
  // Elements whose failure began this step, by body (view.body) and criterion (FailureMode bit
  // k): an element that meets several criteria at once counts under each.
  std::vector<std::array<std::size_t, failure_mode_count>> failed;
  // Counts are of the elements whose body centre is owned here; ghosts_changed: an element of a
  // ghost body centre changed (its energy may have reached owned particles).
  bool ghosts_changed = false;
  // The largest centre-corner distance of the acting elements of owned body centres before the
  // update (the halo's depth follows it); -1: not measured (no element was updated).
  double largest_extent = -1;
  bool changed() const { return yielded + damaging + released > 0 || ghosts_changed; }
};

// Phases of the model's work, reported to an observer (the application maps them to PETSc log
// events, so that -log_view shows where an evaluation spends its time).
enum class Phase { thermo, neighbours, pair_forces, element_forces, element_update };
struct PhaseObserver {
  virtual void begin(Phase phase) = 0;
  virtual void end(Phase phase) = 0;
  virtual ~PhaseObserver() = default;
};

// Reductions over the ranks that share a run (the application provides them on many ranks):
// the decisions every rank must take alike (when to rebuild the neighbour list, its skin and
// image range, the planes that cut a body).
struct Collective {
  virtual void max(double* values, int n) = 0;
  virtual void bit_or(int* values, int n) = 0;
  virtual ~Collective() = default;
};

// Changes of the pairs in grace (lower id, higher id, crossed planes) that a rank decided: the
// pairs opened by the elements whose body centre it owns, and the graces ended of pairs whose
// lower-id particle it owns. Every rank applies everyone's, so all hold the same set.
struct GraceChanges {
  std::vector<std::array<int, 3>> ended, opened;
};

class HydroModel {
 public:
  HydroModel(std::vector<MaterialModel> materials, ModelSettings settings, MirrorImages mirrors);

  // Receives begin/end of each phase (nullptr: none). Not owned.
  void set_phase_observer(PhaseObserver* observer) { observer_ = observer; }
  // Reductions over ranks (nullptr: one rank). Not owned.
  void set_collective(Collective* collective) { collective_ = collective; }

  // Xdot = f(X) for the particles of view (state blocks of state::block doubles).
  // Returns false on numerical trouble (see trouble()); Xdot is then finite but meaningless.
  bool rhs(const ParticleView& view, const double* X, double* Xdot);
  // Characteristic time of the last rhs() evaluation: min over particles of h/(cs + relative
  // speed), sqrt(m / contact stiffness), sqrt(M / stretch stiffness). dt = cfl * this.
  double characteristic_time() const { return characteristic_time_; }
  std::size_t characteristic_particle() const { return characteristic_particle_; }
  // The same minimum taken mode by mode over the owned particles (StepMode order): which
  // oscillation limits the step, and how far below the acoustic crossing it is.
  const StepTimes& step_times() const { return step_times_; }
  const ApproachBounds& approach_bounds() const { return approach_; }

  EnergyBalance balance(const ParticleView& view, const double* X);

  // The once-per-step updates of the element variables (method.md §4, §5): plastic flow, failure
  // and damage growth, at fixed positions; the stored element energy they release goes into the
  // entropy of the element's particles (by mass), so the total energy is unchanged to round-off.
  // dt: the step just taken (for rate-dependent yield).
  ElementUpdate update_elements(const ParticleView& view, double* X, double dt);

  // Lattice volume: puts the stretches of the particles the intact lattice holds on its volume,
  // F = J_i^(1/3) (update_elements does it first). For a state made by moving positions by hand.
  void follow_lattice(const ParticleView& view, double* X) {
    prepare(view, X);
    if (settings_.lattice) reset_lattice_stretches(view, X);
  }
  // How many particles the intact lattice holds (lattice volume; after an evaluation).
  std::size_t lattice_particles() const {
    std::size_t n = 0;
    for (char s : slaved_) n += s != 0;
    return n;
  }

  // Per-particle view of the elements for output: for a body centre its element's values, for
  // a corner the mean over its intact elements. equivalent_stress is the von Mises sqrt(3) tau.
  struct ElementFields {
    std::vector<double> plastic_strain, damage, equivalent_stress, intact;
  };
  ElementFields element_fields(const ParticleView& view, const double* X);
  // Per-particle thermodynamic output of the last evaluation (local particles).
  struct Thermo {
    std::vector<double> density, pressure, temperature, specific_energy, sound_speed;
  };
  const Thermo& thermo() const { return thermo_; }
  // Recompute thermo() for a state (no forces).
  bool evaluate_thermo(const ParticleView& view, const double* X);

  // Max over listed pairs of particles of different bodies (or of one body and the mirror
  // image of another) of the contact overlap delta/(h_i + h_j), with the pair: the overlap
  // check at start.
  struct Overlap {
    double relative = 0;
    std::size_t i = 0, j = 0;
  };
  Overlap max_body_overlap(const ParticleView& view, const double* X);

  // The neighbour list refers to particle indices: drop it after particles move in memory.
  void invalidate_neighbours() {
    list_valid_ = false;
    response_cache_.clear();
    thermo_inputs_.clear();
  }
  // Element evaluations taken from the end-of-step update instead of being recomputed.
  std::size_t element_cache_hits() const { return cache_hits_; }
  const Trouble& trouble() const { return trouble_; }
  const std::vector<MaterialModel>& materials() const { return materials_; }
  const ModelSettings& settings() const { return settings_; }
  const MirrorImages& mirrors() const { return mirrors_; }
  std::size_t grace_count() const { return grace_.size(); }
  // What the neighbour list was built from (positions, 3 per particle, and radii; empty when
  // there is no list), for a checkpoint; and the same list rebuilt from them at a restart, so
  // that the restarted run pairs and sums exactly as the saved one would have.
  void list_reference(std::vector<double>* xyz, std::vector<double>* h) const;
  void restore_list(const ParticleView& view, const double* X, const std::vector<double>& xyz,
                    const std::vector<double>& h);
  // The pairs in grace as (lower id, higher id, crossed planes), sorted, and back (restart).
  std::vector<std::array<int, 3>> grace_pairs() const;
  void restore_grace(const std::vector<std::array<int, 3>>& pairs);
  // Many ranks: this rank's grace decisions since the last call, and the set made the same on
  // every rank from everyone's (in rank order). Pairs that only ghosts here decided are
  // replaced by their owners' decisions.
  GraceChanges take_grace_changes();
  void apply_grace_changes(const GraceChanges& all);

 private:
  bool prepare(const ParticleView& view, const double* X);  // thermo, images, neighbour list
  void update_list(const ParticleView& view, const double* X);
  void flag_trouble(std::size_t i, const char* criterion, double value);
  template <class Visit>
  void for_each_pair(const ParticleView& view, Visit&& visit) const;
  // Marks the listed pairs the intact lattice binds (bonded model): no contact between them.
  void mark_bound_pairs(const ParticleView& view, const double* X);
  // Does element e act (bonded, all its particles here)? If so and nodes is given, it receives
  // the local indices of its particles: corners 0..7, body centre 8. Do i and j (or j's image
  // through the planes `crossed`) belong to one intact lattice?
  bool element_acts(const ParticleView& view, const double* X, std::size_t e, std::array<int, 9>* nodes = nullptr) const;
  bool lattice_pair(const ParticleView& view, int i, int j, int crossed) const;
  // Lattice volume: which particles the intact lattice holds (slaved_), and their weights
  // Omega_i (sub-elements around them, images counted); the sub-element volumes of intact
  // elements on the forces (pressure through J_i, the sub-element bulk viscosity) and rates.
  void mark_lattice(const ParticleView& view, const double* X);
  bool intact_element(const double* X, std::size_t e) const {
    const double* s = X + e * state::block;
    return s[state::deviatoric_damage] == 0 && s[state::normal_damage] == 0;
  }
  // Sets, for the particles the lattice holds, F = J_i^(1/3) and H = 0 (once per step: the
  // integrated F then never drifts from the lattice's volume).
  void reset_lattice_stretches(const ParticleView& view, double* X);
  // Is one of i, j the body centre of an eroded element still waiting to release, the other its corner?
  bool limbo_pair(const ParticleView& view, int i, int j) const;
  // A pair opened by an erosion that could not pay for its contact energy stays out
  // of contact until the two particles have separated (grace). Keyed by global ids and the
  // planes an image crosses, so it survives re-indexing.
  struct PairKey {
    int lo, hi, crossed;
    bool operator==(const PairKey& o) const { return lo == o.lo && hi == o.hi && crossed == o.crossed; }
  };
  struct PairKeyHash {
    std::size_t operator()(const PairKey& k) const {
      return std::hash<long long>()((static_cast<long long>(k.lo) * 1000003LL + k.hi) * 64 + k.crossed);
    }
  };
  PairKey pair_key(const ParticleView& view, int i, int j, int crossed) const {
    const int a = view.id[i], b = view.id[j];
    return PairKey{a < b ? a : b, a < b ? b : a, crossed};
  }
  bool grace_pair(const ParticleView& view, int i, int j, int crossed) const {
    return !grace_.empty() && grace_.count(pair_key(view, i, j, crossed)) > 0;
  }
  // Ends the grace of pairs no longer in contact (once per step, at fixed positions).
  void end_grace(const ParticleView& view);
  // Listed pair p (the real pairs, then the ghost pairs at real_pairs().size() + q): the real
  // particle i, the point j it meets (a real index, or a ghost index >= n_real_), the real
  // particle behind j (j itself, or the image's source) and the planes the image crosses.
  struct ListedPair {
    int i, j, partner, crossed;
    bool real;
  };
  ListedPair listed_pair(std::size_t p) const;
  // Contact energy of the listed pair (i, point j) with the weights of the energy balance.
  double weighted_contact_energy(const ParticleView& view, int i, int j, bool real_j) const;
  double weighted_contact_energy(const ParticleView& view, const ListedPair& q) const {
    return weighted_contact_energy(view, q.i, q.j, q.real);
  }
  // Weighted contact energy of the pairs that stop being bound when the particles with
  // freed[k] leave the lattice (as it is counted in the energy balance).
  // keep_element_pairs: the element's own corner-centre pairs stay bound (it erodes, it does not release).
  // opened: if given, receives the pairs counted (those with contact energy).
  double unbound_contact_energy(const ParticleView& view, const std::array<int, 9>& nodes, const std::vector<char>& freed,
                                bool keep_element_pairs, std::vector<PairKey>* opened = nullptr) const;
  // Weighted contact energy of the listed pairs between body centre nodes[8] and its corners
  // (images through the planes included) that neither the lattice nor grace binds: what appears
  // when an eroded element releases its particles. opened as above.
  double released_contact_energy(const ParticleView& view, const std::array<int, 9>& nodes,
                                 std::vector<PairKey>* opened) const;
  // The inputs of one element's response, gathered from the state.
  struct ElementInputs {
    std::array<int, 9> nodes;
    std::array<Eigen::Vector3d, 9> x;
    std::array<double, 9> stretch, mass;
    ElementInternal internal;
  };
  bool gather_element(const ParticleView& view, const double* X, std::size_t e, ElementInputs& in) const;
  ElementResult respond(const ParticleView& view, std::size_t e, const ElementInputs& in);
  double centre_tie_stiffness(const MaterialModel& mm, double h0) const;
  double inertia_scale(int flags) const { return flags & flag::strength ? settings_.stretch_inertia_scale : 1.0; }
  template <class Visit>
  void for_each_element(const ParticleView& view, const double* X, Visit&& visit);
  // Does a pair or an element act on a particle owned here? (Else only ghosts would get its forces.)
  bool acts_on_owned(const ParticleView& view, int i, int j, bool real_j) const {
    return !view.owned || view.owned[i] || (real_j && view.owned[j]);
  }
  static bool acts_on_owned(const ParticleView& view, const std::array<int, 9>& nodes) {
    if (!view.owned) return true;
    for (int k : nodes)
      if (view.owned[k]) return true;
    return false;
  }
  // The once-per-step update evaluates every element at the end of the step; an element it
  // leaves unchanged (or whose change it evaluated) is evaluated at the same inputs by the first
  // stage of the next step. The response is kept with its inputs and reused when they match
  // bit for bit.
  struct CachedResponse {
    std::array<double, 47> inputs;  // centres, stretches, Ep (upper triangle), d, D, tie offset
    ElementForces result;           // only what the visitors of for_each_element read
  };
  static void response_inputs(const ElementInputs& in, std::array<double, 47>& key);
  void remember_response(std::size_t e, const ElementInputs& in, const ElementResult& r);
  const ElementReference& element_reference(double h0);

  std::vector<MaterialModel> materials_;
  ModelSettings settings_;
  MirrorImages mirrors_;
  NeighbourList list_;
  bool list_valid_ = false;
  std::vector<double> list_xyz_, list_h_;  // positions and radii when the list was built
  std::vector<char> bound_real_, bound_ghost_;  // per listed pair: bound by the intact lattice
  std::vector<int> held_;                       // per particle: acting, uneroded elements that hold it
  std::vector<char> slaved_;                    // lattice volume: per particle, held by the intact lattice
  std::vector<double> lattice_weight_;          // ... and its Omega_i
  std::vector<double> lattice_load_;            // ... and Q_i / Omega_i in this right-hand side
  std::vector<char> lattice_needed_;            // many ranks: particles whose pairs the lattice forces read
  std::vector<char> limbo_;                     // per body centre: eroded, acting (not yet released)
  std::vector<int> body_planes_;                // per body: the planes that cut it (bit k)
  std::vector<int> pairs_start_, pairs_of_;     // per particle: its listed pairs
  std::unordered_set<PairKey, PairKeyHash> grace_;  // opened pairs kept out of contact until they separate
  std::vector<std::size_t> grace_listed_;          // listed pairs (real q, ghost real.size() + q) in grace
  bool bonds_changed_ = true;
  double skin_ = 0;

  // Points: n real particles followed by the images.
  std::size_t n_real_ = 0, n_points_ = 0;
  std::vector<double> xyz_, vel_;
  std::vector<PairSide> side_;
  std::vector<double> reach_;
  // What the pairs and elements add up for each real particle in the right-hand side, one
  // record per particle: a pair or an element then touches one or two cache lines of each of
  // its particles instead of one per sum (the sums and their order are unchanged).
  struct ParticleSums {
    double force[3];
    double stretch_force, dissipation, heat;
    double stiffness;          // sum of the pair penalty stiffnesses (stable step)
    double contact_tensor[6];  // sum of k e e^T over the pairs (xx, yy, zz, xy, yz, zx; stable step)
    double pair_stretch_stiffness;  // the overlaps' further terms on the stretch (PairResult)
    double relative_speed2;    // largest squared speed relative to a neighbour (stable step)
    double element_stiffness;  // of the volumetric term, on the centre and on the stretch
    double stretch_stiffness;
    double in_element;         // 1 if an acting element holds the particle
    double lattice_ratio;      // lattice volume: sum of V^(j)/V0^(j) over the sub-elements around it
    double lattice_rate;       // ... and of their rates
  };
  std::vector<ParticleSums> sums_;
  std::vector<double> released_energy_;
  std::vector<double> contact_energy_;
  Thermo thermo_;
  std::vector<double> thermo_inputs_;  // per particle: F and S of its thermo_ values (NaN: none)
  std::vector<int> local_of_id_;  // global id -> local index (-1: not here)
  std::vector<std::pair<double, ElementReference>> element_refs_;  // by reference radius
  std::vector<CachedResponse> response_cache_;                     // by body-centre index
  std::vector<char> response_cached_;                              // ... and whether it holds one
  std::size_t cache_hits_ = 0;
  double characteristic_time_ = 0;
  std::size_t characteristic_particle_ = 0;
  StepTimes step_times_;
  ApproachBounds approach_;
  Trouble trouble_;
  PhaseObserver* observer_ = nullptr;
  Collective* collective_ = nullptr;
  // Many ranks: the grace set as last agreed, and this rank's decisions since.
  std::unordered_set<PairKey, PairKeyHash> grace_agreed_;
  GraceChanges grace_changes_;
  bool owns_lower(const ParticleView& view, const PairKey& key) const {
    return key.lo < static_cast<int>(local_of_id_.size()) && local_of_id_[key.lo] >= 0 &&
           view.is_owned(static_cast<std::size_t>(local_of_id_[key.lo]));
  }
  void end_grace_of(const ParticleView& view, const PairKey& key);
  struct PhaseScope {
    PhaseObserver* observer;
    Phase phase;
    PhaseScope(PhaseObserver* o, Phase p) : observer(o), phase(p) {
      if (observer) observer->begin(phase);
    }
    ~PhaseScope() {
      if (observer) observer->end(phase);
    }
    PhaseScope(const PhaseScope&) = delete;
    PhaseScope& operator=(const PhaseScope&) = delete;
  };
};

}  // namespace kessler
