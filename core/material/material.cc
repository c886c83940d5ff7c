// The material law shared by SPH particles and FE quadrature points
// (docs/theory_material.md). Material::update() dispatches on the stress
// state and the model to one instantiation of update_point() (the stages
// in update_point.h): the reference (ReferencePolicy: closed-form law
// with libm) or, with `fast update`, the fast path in fast/.
//
// Hot path: no allocation, no virtual call; the models are enums in the
// shared constants.

#include "update_point.h"

#if HYBEAM_MATERIAL_FAST
#  include "fast/fast.h"
#endif

#include <algorithm>
#include <cmath>
#include <limits>

namespace hybeam
{
  namespace
  {
    using material::Data;
    using material::ReferencePolicy;

    void
    reference_update(const Data                 &d,
                     const StressState           kind,
                     const dealii::Tensor<2, 3> &L,
                     const double                dt,
                     const double                rho_ratio,
                     MaterialPointState         &st)
    {
      const bool plastic = d.strength != StrengthModel::elastic;
      material::with_stress_state(kind, [&](auto k) {
        constexpr StressState s = decltype(k)::value;
        if (plastic)
          material::update_point<s, true, false, ReferencePolicy>(d, L, dt, rho_ratio, st);
        else
          material::update_point<s, false, false, ReferencePolicy>(d, L, dt, rho_ratio, st);
      });
    }
  } // namespace

  Material::Material()
  {
    auto d = std::make_shared<Data>();
    d->finalize();
    data = d;
  }

  void
  Material::set_stress_state(const StressState s)
  {
    state_kind = s;
  }

  StressState
  Material::stress_state() const
  {
    return state_kind;
  }

  MaterialPointState
  Material::initial_state() const
  {
    MaterialPointState s;
    s.temperature = data->T_init;
    return s;
  }

  bool
  Material::fast_update() const
  {
    return data->fast_update;
  }

  void
  Material::update(const dealii::Tensor<2, 3> &L,
                   const double                dt,
                   const double                rho_ratio,
                   MaterialPointState         &state) const
  {
    Assert(rho_ratio > 0., dealii::ExcMessage("rho_ratio must be > 0"));
    if (!(dt > 0.))
      return;
#if HYBEAM_MATERIAL_FAST
    if (data->fast_update)
      {
        material::fast::update(*data, state_kind, L, dt, rho_ratio, state);
        return;
      }
#endif
    reference_update(*data, state_kind, L, dt, rho_ratio, state);
  }

  void
  Material::update_points(const unsigned int        n,
                          const double *const       L00,
                          const double *const       L01,
                          const double *const       L10,
                          const double *const       L11,
                          const double              dt,
                          const double *const       rho_ratio,
                          MaterialPointState *const states) const
  {
    constexpr unsigned int chunk = 64;
    MaterialPointState    *st[chunk];
    for (unsigned int q0 = 0; q0 < n; q0 += chunk)
      {
        const unsigned int m = std::min(chunk, n - q0);
        for (unsigned int l = 0; l < m; ++l)
          st[l] = &states[q0 + l];
        update_points(m, L00 + q0, L01 + q0, L10 + q0, L11 + q0, dt, rho_ratio + q0, st);
      }
  }

  void
  Material::update_points(const unsigned int               n,
                          const double *const              L00,
                          const double *const              L01,
                          const double *const              L10,
                          const double *const              L11,
                          const double                     dt,
                          const double *const              rho_ratio,
                          MaterialPointState *const *const states,
                          const PointErrorHandler *const   on_error) const
  {
    if (!(dt > 0.))
      return;
#if HYBEAM_MATERIAL_FAST
    if (data->fast_update)
      {
        material::fast::update_points(*data, state_kind, n, L00, L01, L10, L11, dt, rho_ratio,
                                      states, on_error);
        return;
      }
#endif
    for (unsigned int q = 0; q < n; ++q)
      {
        Assert(rho_ratio[q] > 0., dealii::ExcMessage("rho_ratio must be > 0"));
        try
          {
            reference_update(*data, state_kind, material::in_plane_gradient(L00, L01, L10, L11, q),
                             dt, rho_ratio[q], *states[q]);
          }
        catch (const std::exception &e)
          {
            if (!on_error)
              throw;
            (*on_error)(q, e);
          }
      }
  }

  double
  Material::density() const
  {
    return data->rho0;
  }

  double
  Material::youngs_modulus() const
  {
    return data->E;
  }

  double
  Material::poisson_ratio() const
  {
    return data->nu;
  }

  double
  Material::shear_modulus() const
  {
    return data->G;
  }

  double
  Material::bulk_modulus() const
  {
    return data->K;
  }

  double
  Material::wave_speed() const
  {
    const Data &d = *data;
    if (state_kind == StressState::plane_stress)
      return std::sqrt(d.E / (d.rho0 * (1. - d.nu * d.nu)));
    return std::sqrt((d.K + 4. * d.G / 3.) / d.rho0);
  }

  double
  Material::sound_speed(const double rho_ratio) const
  {
    const Data  &d       = *data;
    const double rho     = d.rho0 * rho_ratio;
    const double dp_drho = std::max(0., material::pressure_tangent(d, rho_ratio)) / d.rho0;
    return std::sqrt(dp_drho + 4. * d.G / (3. * rho));
  }

  double
  Material::yield_stress(const MaterialPointState &s) const
  {
    const Data &d = *data;
    if (d.strength == StrengthModel::elastic)
      return std::numeric_limits<double>::infinity();
    return material::static_yield(d, s.eps_p) * material::rate_factor(d, s.eps_p_rate) *
           material::thermal_factor(d, s.temperature);
  }

  double
  Material::jc_failure_strain(const double triaxiality,
                              const double plastic_strain_rate,
                              const double temperature) const
  {
    const Data &d = *data;
    if (d.damage != DamageModel::johnson_cook)
      return std::numeric_limits<double>::quiet_NaN();
    return material::jc_failure_strain(
      d, material::johnson_cook_terms(d, triaxiality, plastic_strain_rate), temperature);
  }

  EquationOfState
  Material::equation_of_state() const
  {
    return data->eos;
  }

  StrengthModel
  Material::strength_model() const
  {
    return data->strength;
  }

  DamageModel
  Material::damage_model() const
  {
    return data->damage;
  }

  double
  Material::nonlocal_length() const
  {
    return data->nonlocal_length;
  }

  const std::string &
  Material::preset() const
  {
    return data->preset;
  }

  double
  Material::specific_heat() const
  {
    return data->c_p;
  }

  double
  Material::initial_temperature() const
  {
    return data->T_init;
  }

  double
  Material::melting_temperature() const
  {
    return data->T_melt;
  }

  double
  Material::reference_temperature() const
  {
    return data->T_ref;
  }
} // namespace hybeam
