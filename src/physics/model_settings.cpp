#include "kessler/model_settings.hpp"

namespace kessler {

MaterialModel::MaterialModel(const Material& m)
    : material(m), eos(make_eos(m)), bulk_modulus(m.reference_bulk_modulus()),
      modulus_exponent(m.bulk_modulus_exponent()), shear_modulus(m.G0) {}

}  // namespace kessler
