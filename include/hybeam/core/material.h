#pragma once

#include <deal.II/base/parameter_handler.h>
#include <deal.II/base/symmetric_tensor.h>
#include <deal.II/base/tensor.h>

#include <hybeam/core/stress_state.h>

#include <cmath>
#include <exception>
#include <functional>
#include <memory>
#include <string>

namespace hybeam
{
  /**
   * Not physics: what lets the next update of a material point start
   * closer to its solution. Zero means nothing known. Only the fast path of
   * Material::update() reads and writes it (the reference path ignores it).
   * Each remembered value f(x) is stored with its key x, so pairs left by
   * earlier steps, or a state edited from outside, still give the correct
   * update, and the D_zz correction only moves where an iteration begins
   * (docs/theory_material.md §10).
   * It is part of the state so that a checkpoint restarts bitwise.
   */
  struct MaterialSolverMemory
  {
    /// Plane stress: D_zz of the last plastic step minus the
    /// elastic-perfectly plastic prediction of it, added to that prediction
    /// in the next plastic step so that the Newton on (D_zz, Delta eps_p)
    /// starts closer to the root. 0 after elastic steps [1/s].
    double dzz_predictor_correction = 0.;
    /// Pairs (x, f(x)) of the last evaluation of the yield function and of
    /// the Johnson-Cook failure strain, from which the next step continues
    /// eps_p^n, T*^m, ln(rate/rate0) and exp(D3 triaxiality) by a short
    /// series instead of calling pow/exp/log (the function is evaluated
    /// when the key is 0 or too far away).
    struct Pairs
    {
      double eps = 0., eps_pow_n = 0.;      ///< eps_p and eps_p^n
      double Ts = 0., Ts_pow_m = 0.;        ///< T* and T*^m
      double rate = 0., log_rate = 0.;      ///< eps_dot/eps_dot0 (> 1) and its ln
      double triax = 0., exp_D3_triax = 0.; ///< triaxiality and exp(D3 triaxiality)
    } pairs;
  };

  /**
   * Everything one material point (an SPH particle or an FE quadrature
   * point) carries from one step to the next. Units SI. Volumes "per unit
   * reference volume" refer to the volume at t = 0.
   *
   * A fresh state should come from Material::initial_state() (it sets the
   * initial temperature of the material); a default-constructed state is
   * the same except that its temperature is 293.15 K.
   */
  struct MaterialPointState
  {
    dealii::SymmetricTensor<2, 3> S;          ///< deviatoric Cauchy stress [Pa]
    double                        p     = 0.; ///< pressure, > 0 in compression [Pa]
    double                        eps_p = 0.; ///< equivalent plastic strain [-]
    double                        eps_p_rate =
      0.; ///< equivalent plastic strain rate of the last step, Delta eps_p / dt [1/s]
    double temperature = 293.15; ///< [K]
    double damage =
      0.; ///< local damage indicator D in [0, 1], or the local driver of the nonlocal damage (>= 0) [-]
    double w_p   = 0.; ///< plastic work per reference volume, sum J sigma_eq Delta eps_p [J/m^3]
    double w_int = 0.; ///< stress power integral J sigma:D dt per reference volume [J/m^3]
    double e_int = 0.; ///< specific internal energy, w_int / rho0 (used by Mie-Grueneisen) [J/kg]
    double thickness_stretch = 1.; ///< plane stress: lambda_z = h/h0 [-]
    dealii::SymmetricTensor<2, 3>
      strain; ///< integrated rate of deformation (Jaumann-rotated), for strain-based criteria [-]
    /// Not physics: what lets the next update start closer (fast path
    /// only; docs/theory_material.md §10).
    MaterialSolverMemory solver;

    /// Cauchy stress sigma = S - p I [Pa].
    dealii::SymmetricTensor<2, 3>
    stress() const
    {
      return S - p * dealii::unit_symmetric_tensor<3>();
    }
  };

  /// Equation of state, `set equation of state = ...` (docs/theory_material.md §2).
  enum class EquationOfState
  {
    linear,       ///< p = K (rho/rho0 - 1)
    mie_gruneisen ///< p = (1 - Gamma eta/2) p_H(eta) + Gamma rho e
  };

  /// Deviatoric strength, `set strength model = ...` (J2 in all plastic cases).
  enum class StrengthModel
  {
    elastic,          ///< no yield: hypoelastic only
    linear_hardening, ///< sigma_y = A + B eps_p
    power_law,        ///< sigma_y = A + B eps_p^n
    johnson_cook,     ///< (A + B eps_p^n)(1 + C ln eps_dot*)(1 - T*^m)
    cowper_symonds    ///< (A + B eps_p^n)(1 + (eps_dot/D)^(1/q))
  };

  /// Damage indicator, `set damage model = ...`. The material only
  /// accumulates D in [0, 1]; it does not degrade the stress (SPH breaks
  /// springs from it, FE erodes elements).
  enum class DamageModel
  {
    none,
    johnson_cook,            ///< D = sum Delta eps_p / eps_f(sigma*, eps_dot*, T*)
    critical_plastic_strain, ///< D = eps_p / eps_crit
    cockcroft_latham,        ///< D = int max(sigma_1, 0) d eps_p / W_c
    max_principal_stress,    ///< D = max over time of sigma_1 / sigma_crit
    max_principal_strain     ///< D = max over time of eps_1 / eps_crit
  };

  std::string
  to_string(EquationOfState e);
  std::string
  to_string(StrengthModel s);
  std::string
  to_string(DamageModel d);

  /**
   * The one material law shared by the SPH and FE sides (formulas in
   * docs/theory_material.md). Two paths give the same results to
   * round-off: the reference (closed-form law with libm, core/material/)
   * and, by default, the fast path (series continued from the solver
   * memory, SIMD lanes; core/material/fast/), chosen by `set fast update`
   * in subsection material and the build option HYBEAM_MATERIAL_FAST.
   * Reads its parameters from subsection "material". Thread safe: update()
   * is const, all state lives in MaterialPointState. Copies are cheap (the
   * constants are shared) and may carry a different stress state.
   */
  class Material
  {
  public:
    /// The built-in default material (preset = none): elastic steel,
    /// E = 210 GPa, nu = 0.3, rho0 = 7850 kg/m^3, linear EOS, plane strain.
    Material();

    static void
    declare_parameters(dealii::ParameterHandler &prm);
    /// Reads subsection "material", applies the preset, checks every
    /// constant (InputError naming "material/<entry>"), and writes the
    /// resolved values back into @p prm so used_parameters.prm shows them.
    void
    parse_parameters(dealii::ParameterHandler &prm);

    void
    set_stress_state(StressState s);
    StressState
    stress_state() const;

    /// A fresh state at the initial temperature of the material.
    MaterialPointState
    initial_state() const;

    /**
     * Advance @p state over @p dt.
     * @param L         velocity gradient at mid-step [1/s]
     * @param dt        time step [s]; dt <= 0 leaves the state unchanged
     * @param rho_ratio rho/rho0 at the end of the step: SPH density ratio, or
     *                  1/J on the FE side. In plane stress this is the in-plane
     *                  (areal) ratio; the material adds the thickness change.
     *
     * Allocation free, no virtual calls. In plane stress the material
     * finds D_zz itself (L_zz on input is ignored) and throws
     * NumericalFault only if that iteration fails to converge.
     */
    void
    update(const dealii::Tensor<2, 3> &L,
           const double                dt,
           const double                rho_ratio,
           MaterialPointState         &state) const;

    /**
     * update() at @p n points of a 2D stress state at once: point q has the
     * in-plane velocity gradient (L00[q], L01[q]; L10[q], L11[q]) and
     * rho_ratio[q], and its state is states[q]. The same results as n calls
     * of update() (to round-off: the same operations, in another order of
     * the compiler's choosing); in plane stress with a plastic model and
     * the linear EOS, the elastic-first updates and those of points in
     * continued plastic flow run four points at a time in SIMD lanes on
     * the fast path (docs/theory_material.md §10); the reference path
     * calls update() at each point.
     */
    void
    update_points(const unsigned int        n,
                  const double *const       L00,
                  const double *const       L01,
                  const double *const       L10,
                  const double *const       L11,
                  const double              dt,
                  const double *const       rho_ratio,
                  MaterialPointState *const states) const;

    /// What update_points() calls for a point whose update threw (point
    /// index, the exception); the other points are still updated.
    using PointErrorHandler = std::function<void(unsigned int, const std::exception &)>;

    /// update_points() on states[q] (pointers: any subset of an array).
    /// Without @p on_error an exception from a point is passed on (the
    /// points after it in the call are then not updated).
    void
    update_points(const unsigned int               n,
                  const double *const              L00,
                  const double *const              L01,
                  const double *const              L10,
                  const double *const              L11,
                  const double                     dt,
                  const double *const              rho_ratio,
                  MaterialPointState *const *const states,
                  const PointErrorHandler *const   on_error = nullptr) const;

    double
    density() const; ///< rho0 [kg/m^3]
    double
    youngs_modulus() const; ///< [Pa]
    double
    poisson_ratio() const; ///< [-]
    double
    shear_modulus() const; ///< [Pa]
    double
    bulk_modulus() const; ///< [Pa]
    /// Elastic wave speed used for the time step: sqrt((K + 4G/3)/rho0) in
    /// plane strain and 3D, sqrt(E/(rho0 (1 - nu^2))) in plane stress [m/s].
    double
    wave_speed() const;
    /// Current yield stress for a state (for checks and output) [Pa]:
    /// sigma_y(eps_p, eps_p_rate, temperature); +infinity for the elastic
    /// strength model. After a plastic step von_mises(state.S) equals it.
    double
    yield_stress(const MaterialPointState &state) const;

    /// @name Additions to the drafted API
    /// @{

    /// Longitudinal sound speed at the current density, for the SPH
    /// artificial viscosity: sqrt(dp/drho + (4G/3)/rho) with the EOS
    /// tangent at rho/rho0 = @p rho_ratio (3D ratio; in plane stress pass
    /// rho_ratio / thickness_stretch) [m/s].
    double
    sound_speed(const double rho_ratio) const;

    EquationOfState
    equation_of_state() const;
    StrengthModel
    strength_model() const;
    DamageModel
    damage_model() const;
    /// Radius l of the nonlocal average of the damage driver [m]
    /// (`damage/nonlocal length`); 0 with the local indicator or without a
    /// damage model. With l > 0, MaterialPointState::damage is the local
    /// driver (it may exceed 1) and the solvers average it
    /// (hybeam::NonlocalAverage).
    double
    nonlocal_length() const;
    /// The preset the constants came from ("none" for the built-in set).
    const std::string &
    preset() const;
    double
    specific_heat() const; ///< c_p [J/(kg K)]
    double
    initial_temperature() const; ///< [K]
    double
    melting_temperature() const; ///< [K]
    double
    reference_temperature() const; ///< [K]

    /// Johnson-Cook failure strain eps_f for a triaxiality sigma_m/sigma_eq,
    /// a plastic strain rate [1/s] and a temperature [K], with the rate
    /// clamp eps_dot* >= 1, T* clipped to [0, 1] and the floor
    /// "damage/minimum failure strain". NaN unless damage model = johnson-cook.
    double
    jc_failure_strain(const double triaxiality,
                      const double plastic_strain_rate,
                      const double temperature) const;

    /// Whether update() and update_points() take the fast path
    /// (`set fast update = true`, the default where the build has it).
    bool
    fast_update() const;

    /// Several lines describing models and resolved constants (for logs).
    std::string
    summary() const;
    /// @}

    // Implementation detail; defined in core/material_data.h.
    struct Data;

  private:
    // The material is small; the implementation keeps its constants here.
    // (see material.cc)
    std::shared_ptr<const Data> data;
    StressState                 state_kind = StressState::plane_strain;
  };

  /// Von Mises equivalent stress of a deviatoric tensor.
  inline double
  von_mises(const dealii::SymmetricTensor<2, 3> &S)
  {
    return std::sqrt(1.5 * (S * S));
  }
} // namespace hybeam
