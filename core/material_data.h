#pragma once
// Internal to core/material*.cc and core/material/: the resolved constants
// of a Material. Not installed, not included by other modules.

#include <hybeam/core/material.h>

#ifndef HYBEAM_MATERIAL_FAST
#  define HYBEAM_MATERIAL_FAST 1
#endif

#include <array>
#include <limits>
#include <string>

namespace hybeam
{
  struct Material::Data
  {
    static constexpr double unset = std::numeric_limits<double>::quiet_NaN();

    std::string     preset   = "none";
    EquationOfState eos      = EquationOfState::linear;
    StrengthModel   strength = StrengthModel::elastic;
    DamageModel     damage   = DamageModel::none;
    /// `fast update`: the fast path (core/material/fast/) where the build
    /// has it, else the reference.
    bool fast_update = HYBEAM_MATERIAL_FAST != 0;

    // Elasticity [kg/m^3, Pa, -]; G and K derived.
    double rho0 = 7850., E = 210e9, nu = 0.3;
    double G = 0., K = 0.;

    // Mie-Grueneisen: C0 [m/s], S [-], Gamma [-]; a0 = rho0 C0^2,
    // b0 = a0 (1 + 2(S-1)), c0 = a0 (2(S-1) + 3(S-1)^2) [Pa].
    double mg_C0 = unset, mg_S = unset, mg_gamma = unset;
    double mg_a0 = 0., mg_b0 = 0., mg_c0 = 0.;

    // Static hardening sigma_s = A + B eps_p^n [Pa, Pa, -].
    double A = 300e6, B = 0., n = 1.;
    // Johnson-Cook rate and thermal terms.
    double C = 0., eps_dot0 = 1., m = 1.;
    // Cowper-Symonds D [1/s] and q [-].
    double cs_D = 40.4, cs_q = 5., cs_inv_q = 0.2;
    // Thermal [K, K, K, J/(kg K), -].
    double T_ref = 293.15, T_melt = 1800., T_init = 293.15, c_p = 460., chi = 0.9;

    // Damage constants (NaN: not given; only required by their model).
    double D1 = unset, D2 = unset, D3 = unset, D4 = unset, D5 = unset;
    double eps_f_min   = 0.01;
    double eps_crit    = unset; ///< critical plastic strain [-]
    double W_c         = unset; ///< Cockcroft-Latham critical work [J/m^3]
    double sigma_crit  = unset; ///< critical principal stress [Pa]
    double strain_crit = unset; ///< critical principal strain [-]
    /// Radius l of the nonlocal average of the damage driver [m]; 0: the
    /// local indicator acts (docs/theory_material.md §6).
    double nonlocal_length = 0.;
    /// Cap of the local damage: 1 for the local indicator; with a nonlocal
    /// average the local driver may exceed 1 in a band narrower than l (the
    /// average is capped instead).
    double damage_cap = 1.;

    /// Derived quantities, recomputed after every change of the constants.
    bool   linear_static  = true;  ///< n == 1: no pow() in sigma_s
    bool   thermal_soften = false; ///< strength = JC: (1 - T*^m)
    double inv_dT_melt    = 0.;    ///< 1/(T_m - T_r)
    double inv_rho0       = 0.;    ///< 1/rho0
    double G43            = 0.;    ///< 4G/3
    double kappa0         = 0.; ///< chi/(rho0 c_p): adiabatic heating per unit plastic work density
    /// Binomial coefficients C(a, k), k = 1..9, of (1 + u)^a for a = n and
    /// a = m (the fast path's series, fast/series.h, |u| < 3e-2).
    using Binomial = std::array<double, 9>;
    Binomial binom_n{}, binom_m{};

    static Binomial
    binomial(const double a)
    {
      Binomial c{};
      double   ck = 1.;
      for (unsigned int k = 1; k <= c.size(); ++k)
        {
          ck *= (a - (k - 1.)) / k;
          c[k - 1] = ck;
        }
      return c;
    }

    void
    finalize()
    {
      G = E / (2. * (1. + nu));
      K = E / (3. * (1. - 2. * nu));
      if (damage == DamageModel::none)
        nonlocal_length = 0.;
      damage_cap = nonlocal_length > 0. ? 1e6 : 1.;
      if (eos == EquationOfState::mie_gruneisen)
        {
          const double s1 = mg_S - 1.;
          mg_a0           = rho0 * mg_C0 * mg_C0;
          mg_b0           = mg_a0 * (1. + 2. * s1);
          mg_c0           = mg_a0 * (2. * s1 + 3. * s1 * s1);
        }
      if (strength == StrengthModel::linear_hardening)
        n = 1.;
      linear_static  = (n == 1.);
      thermal_soften = (strength == StrengthModel::johnson_cook);
      inv_dT_melt    = 1. / (T_melt - T_ref);
      cs_inv_q       = 1. / cs_q;
      inv_rho0       = 1. / rho0;
      G43            = 4. * G / 3.;
      kappa0         = chi / (rho0 * c_p);
      binom_n        = binomial(n);
      binom_m        = binomial(m);
    }
  };
} // namespace hybeam
