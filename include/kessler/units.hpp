// Internal unit system and the one place where interface units are converted.
//
// Internally kessler computes in the cm-g-us system of classic hydrocodes:
//   length cm, mass g, time us  ->  velocity cm/us (= 10 km/s), pressure Mbar (= 100 GPa),
//   energy g cm^2/us^2 (= 1e5 J), specific energy cm^2/us^2 (= 1e8 J/kg), temperature K,
//   entropy 1e5 J/K, specific heat cm^2/(us^2 K) (= 1e8 J/(kg K)), momentum g cm/us (= 10 kg m/s).
// At the interface (options, material tables, output) the units are: lengths cm, time us,
// mass g, velocities km/s, density g/cm^3, pressures and moduli GPa, temperature K,
// specific heat J/(kg K); history.csv reports SI energies (J), momenta (kg m/s), entropy (J/K).
// Every conversion goes through the constants below.
#pragma once

namespace kessler::units {

// internal value = interface value * factor
constexpr double velocity_from_km_per_s = 0.1;       // km/s -> cm/us
constexpr double pressure_from_GPa = 0.01;           // GPa -> Mbar
constexpr double specific_heat_from_SI = 1.0e-8;     // J/(kg K) -> cm^2/(us^2 K)
constexpr double specific_energy_from_SI = 1.0e-8;   // J/kg -> cm^2/us^2
constexpr double compliance_from_per_GPa = 100.0;    // 1/GPa -> 1/Mbar (pressure coefficients, e.g. Steinberg-Guinan A)
constexpr double rate_from_per_s = 1.0e-6;           // 1/s -> 1/us (strain rates, e.g. Johnson-Cook epsdot0)

// SI value = internal value * factor
constexpr double energy_to_J = 1.0e5;                // g cm^2/us^2 -> J
constexpr double momentum_to_SI = 10.0;              // g cm/us -> kg m/s
constexpr double entropy_to_J_per_K = 1.0e5;         // g cm^2/(us^2 K) -> J/K
constexpr double pressure_to_GPa = 100.0;            // Mbar -> GPa
constexpr double velocity_to_km_per_s = 10.0;        // cm/us -> km/s
constexpr double specific_energy_to_J_per_kg = 1.0e8;

}  // namespace kessler::units
