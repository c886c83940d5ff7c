#pragma once
// Damage criteria (docs/theory_material.md §6): the indicator D in [0, 1]
// after a step. Internal to core/material/.

#include "kinematics.h"
#include "strength.h"

#include <algorithm>
#include <cmath>

namespace hybeam
{
  namespace material
  {
    namespace // internal to core/material/: local to each file that includes it
    {
      /// The two transcendental terms of the Johnson-Cook failure strain.
      struct JohnsonCookTerms
      {
        double log_rate;     ///< ln eps_dot* (0 below the reference rate)
        double exp_D3_triax; ///< exp(D3 sigma*)
      };

      /// The terms with libm, for a triaxiality and a plastic rate [1/s].
      inline JohnsonCookTerms
      johnson_cook_terms(const Data &d, const double triaxiality, const double rate)
      {
        const double x = rate / d.eps_dot0;
        return {x > 1. ? std::log(x) : 0., std::exp(d.D3 * triaxiality)};
      }

      /// eps_f = [D1 + D2 exp(D3 sigma*)][1 + D4 ln eps_dot*][1 + D5 T*],
      /// T* clipped to [0, 1], floored at eps_f_min.
      inline double
      jc_failure_strain(const Data &d, const JohnsonCookTerms &t, const double T)
      {
        const double Ts = std::min(1., std::max(0., homologous_temperature(d, T)));
        const double ef =
          (d.D1 + d.D2 * t.exp_D3_triax) * (1. + d.D4 * t.log_rate) * (1. + d.D5 * Ts);
        return std::max(ef, d.eps_f_min);
      }

      /**
     * D after a step that ended with deviator @p S, pressure @p p, strain
     * @p strain and plastic increment @p Delta (sigma_eq @p seq of S on
     * plastic steps); st holds eps_p, eps_p_rate and the temperature at
     * the end of the step. @p jc_terms(st, triaxiality) gives the
     * Johnson-Cook terms (johnson_cook_terms(), or the fast path's series).
     */
      template <bool three_d, typename JcTerms>
      inline void
      update_damage(const Data         &d,
                    const Sym          &S,
                    const double        p,
                    const Sym          &strain,
                    const double        Delta,
                    const double        seq,
                    MaterialPointState &st,
                    JcTerms           &&jc_terms)
      {
        double D = st.damage;
        switch (d.damage)
          {
            case DamageModel::none:
              return;
            case DamageModel::johnson_cook:
              // D += Delta / eps_f(sigma*, eps_dot*, T*), sigma* = -p/sigma_eq
              if (Delta > 0.)
                {
                  const double triax = seq > 0. ? -p / seq : 0.;
                  D += Delta / jc_failure_strain(d, jc_terms(st, triax), st.temperature);
                }
              break;
            case DamageModel::critical_plastic_strain:
              D = st.eps_p / d.eps_crit;
              break;
            case DamageModel::cockcroft_latham:
              // D += max(sigma_1, 0) Delta / W_c
              if (Delta > 0.)
                D += std::max(0., max_principal<three_d>(cauchy_stress(S, p))) * Delta / d.W_c;
              break;
            case DamageModel::max_principal_stress:
              D = std::max(D, max_principal<three_d>(cauchy_stress(S, p)) / d.sigma_crit);
              break;
            case DamageModel::max_principal_strain:
              D = std::max(D, max_principal<three_d>(strain) / d.strain_crit);
              break;
          }
        st.damage = std::min(d.damage_cap, D);
      }
    } // namespace
  }   // namespace material
} // namespace hybeam
