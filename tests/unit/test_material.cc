// Physics checks of the material-point update (docs/theory_material.md).
// Every reference is computed here from the formulas with the constants
// written out as literals, not taken from the implementation.

#include <deal.II/base/parameter_handler.h>

#include <hybeam/core/material.h>
#include <hybeam/core/material_driver.h>

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <limits>
#include <random>
#include <string>
#include <vector>

using namespace hybeam;

namespace
{
  // A material from the body of a "subsection material" block.
  Material
  make_material(const std::string &body, const StressState s = StressState::three_dimensional)
  {
    dealii::ParameterHandler prm;
    Material::declare_parameters(prm);
    prm.parse_input_from_string("subsection material\n" + body + "\nend\n");
    Material m;
    m.parse_parameters(prm);
    m.set_stress_state(s);
    return m;
  }

  // Weldox 460E, data/materials/weldox460e.prm.
  constexpr double wx_A = 499e6, wx_B = 382e6, wx_n = 0.458;
  constexpr double wx_D1 = 0.636, wx_D2 = 1.936, wx_D3 = -2.969;

  double
  weldox_static(const double eps_p)
  {
    return wx_A + wx_B * std::pow(eps_p, wx_n);
  }

  MaterialPath
  path(const MaterialPathKind kind,
       const double           rate,
       const double           to,
       const unsigned int     n,
       const StressState      s = StressState::three_dimensional)
  {
    MaterialPath p;
    p.kind         = kind;
    p.rate         = rate;
    p.final_strain = to;
    p.n_steps      = n;
    p.stress_state = s;
    return p;
  }

  const char *states_names[] = {"plane strain", "plane stress", "3d"};
} // namespace

// Uniaxial stress at a quasi-static rate: sigma_xx = A + B eps_p^n within
// 0.5% up to eps_p = 0.5. Isothermal: Taylor-Quinney chi = 0, so
// T stays at T_r and (1 - T*^m) = 1. Rate 1e-3 1/s < eps_dot0 = 1 1/s, so the
// clamp eps_dot* >= 1 gives a rate factor of 1.
TEST(Material, JohnsonCookQuasiStaticUniaxialStress)
{
  for (const StressState s : {StressState::three_dimensional, StressState::plane_stress})
    {
      const Material m =
        make_material("set preset = weldox460e\n"
                      "subsection thermal\n set Taylor-Quinney coefficient = 0\nend");
      const auto samples =
        drive_material_path(m, path(MaterialPathKind::uniaxial_stress, 1e-3, 0.52, 2000, s));
      unsigned int n_checked = 0;
      for (const auto &x : samples)
        if (x.state.eps_p > 0. && x.state.eps_p <= 0.5)
          {
            const double ref = weldox_static(x.state.eps_p);
            EXPECT_NEAR(x.state.stress()[0][0] / ref, 1., 5e-3)
              << to_string(s) << " eps_p = " << x.state.eps_p;
            ++n_checked;
          }
      EXPECT_GT(samples.back().state.eps_p, 0.5) << to_string(s);
      EXPECT_GT(n_checked, 1500u);
      EXPECT_DOUBLE_EQ(samples.back().state.temperature, 293.15);
    }
}

// At 1e3 1/s the flow stress is (A + B eps_p^n)(1 + C ln(eps_dot/eps_dot0))
// within 0.5% of that factor. C is raised to 0.05 (factor 1.345)
// so that a missing or wrong rate term cannot hide inside the tolerance.
// The rate entering the law is the plastic rate, which in steady uniaxial
// flow equals the applied rate up to the elastic part (~0.3%: changes the
// factor by C ln(0.997) = 1.5e-4). Isothermal (chi = 0).
TEST(Material, JohnsonCookRateFactor)
{
  const double   C = 0.05;
  const Material m =
    make_material("set preset = weldox460e\n"
                  "subsection johnson-cook\n set strain rate constant C = 0.05\nend\n"
                  "subsection thermal\n set Taylor-Quinney coefficient = 0\nend");
  const auto samples =
    drive_material_path(m, path(MaterialPathKind::uniaxial_stress, 1e3, 0.3, 1500));
  const double factor    = 1. + C * std::log(1e3 / 1.);
  unsigned int n_checked = 0;
  for (const auto &x : samples)
    if (x.state.eps_p > 0.05)
      {
        EXPECT_NEAR(x.state.stress()[0][0] / weldox_static(x.state.eps_p) / factor, 1., 5e-3)
          << "eps_p = " << x.state.eps_p;
        ++n_checked;
      }
  EXPECT_GT(n_checked, 1000u);
}

// Cowper-Symonds (mild-steel preset, sigma_s = 300 MPa + 1 GPa eps_p,
// D = 40.4 1/s, q = 5): at eps_dot = D the factor is 1 + 1^(1/5) = 2; 0.5%.
TEST(Material, CowperSymondsRateFactor)
{
  const Material m = make_material("set preset = mild-steel\n"
                                   "subsection thermal\n set Taylor-Quinney coefficient = 0\nend");
  const auto     samples =
    drive_material_path(m, path(MaterialPathKind::uniaxial_stress, 40.4, 0.2, 1000));
  unsigned int n_checked = 0;
  for (const auto &x : samples)
    if (x.state.eps_p > 0.05)
      {
        const double ref = (300e6 + 1e9 * x.state.eps_p) * 2.;
        EXPECT_NEAR(x.state.stress()[0][0] / ref, 1., 5e-3) << "eps_p = " << x.state.eps_p;
        ++n_checked;
      }
  EXPECT_GT(n_checked, 500u);
}

// After each plastic step sigma_eq equals the current yield stress
// sigma_y(eps_p, eps_p_rate, T) to 1e-8 relative, for every
// plastic model, with rate dependence and adiabatic heating (chi = 0.9)
// active, in all three stress states, in tension and in shear.
TEST(Material, YieldConsistencyAfterEveryPlasticStep)
{
  const std::string models[] = {
    "set preset = weldox460e", "set preset = 42crmo4", "set preset = mild-steel",
    "set strength model = linear hardening\nsubsection hardening\n set yield stress A = 300e6\n"
    " set hardening modulus B = 2e9\nend",
    "set strength model = power law\nsubsection hardening\n set yield stress A = 200e6\n"
    " set hardening modulus B = 500e6\n set hardening exponent n = 0.3\nend"};
  for (const auto &model : models)
    for (const StressState s :
         {StressState::plane_strain, StressState::plane_stress, StressState::three_dimensional})
      for (const MaterialPathKind kind :
           {MaterialPathKind::uniaxial_stress, MaterialPathKind::simple_shear})
        {
          const Material m         = make_material(model, s);
          const auto     samples   = drive_material_path(m, path(kind, 1e3, 0.4, 400, s));
          unsigned int   n_plastic = 0;
          for (unsigned int i = 1; i < samples.size(); ++i)
            if (samples[i].state.eps_p > samples[i - 1].state.eps_p)
              {
                const double sy = m.yield_stress(samples[i].state);
                EXPECT_NEAR(von_mises(samples[i].state.S) / sy, 1., 1e-8)
                  << model << ", " << states_names[static_cast<int>(s)] << ", step " << i;
                ++n_plastic;
              }
          EXPECT_GT(n_plastic, 300u) << model;
        }
}

// A rigid rotation of a pre-stressed point by 90 degrees in 1000 steps keeps
// sigma_eq and p to 1e-10 relative and rotates S: compared with
// R S0 R^T for the exact rotation R(90 deg) within 1e-6 (the Hughes-Winget
// rotation turns by 2 atan(w dt/2) per step, 4e-8 rad short of 90 deg in
// total), and with the rotation by that angle within 1e-12.
TEST(Material, RigidRotationKeepsInvariantsAndRotatesS)
{
  // Mie-Grueneisen so that p also depends on the internal energy, which a
  // rigid rotation must not change.
  const std::string body = "set preset = weldox460e\nset equation of state = mie-gruneisen";
  struct Case
  {
    StressState          s;
    dealii::Tensor<1, 3> axis;
  };
  dealii::Tensor<1, 3> z, general;
  z[2]       = 1.;
  general[0] = 1.;
  general[1] = 2.;
  general[2] = 3.;
  general /= general.norm();
  for (const Case &c :
       {Case{StressState::plane_strain, z}, Case{StressState::three_dimensional, general}})
    {
      const Material     m  = make_material(body, c.s);
      MaterialPointState st = m.initial_state();
      // deviatoric pre-stress, sigma_eq below the yield stress A = 499 MPa
      st.S[0][0] = 150e6;
      st.S[1][1] = -40e6;
      st.S[2][2] = -110e6;
      st.S[0][1] = 80e6;
      if (c.s == StressState::three_dimensional)
        {
          st.S[1][2] = -30e6;
          st.S[0][2] = 55e6;
        }
      const double rho_ratio = 1.002;
      st.e_int               = 100.; // J/kg
      const double p0 =
        7750. * 4569. * 4569. * 0.002 *
          (1. + (1. + 2. * 0.49) * 0.002 + (2. * 0.49 + 3. * 0.49 * 0.49) * 0.002 * 0.002) *
          (1. - 0.5 * 2.17 * 0.002) +
        2.17 * 7750. * rho_ratio * 100.;
      st.p                                     = p0;
      const dealii::SymmetricTensor<2, 3> S0   = st.S;
      const double                        seq0 = von_mises(S0);

      const double         omega = 100.; // rad/s
      const double         dt    = 0.5 * M_PI / omega / 1000.;
      dealii::Tensor<2, 3> L; // L x = omega axis x x
      const auto          &a = c.axis;
      L[0][1]                = -omega * a[2];
      L[0][2]                = omega * a[1];
      L[1][0]                = omega * a[2];
      L[1][2]                = -omega * a[0];
      L[2][0]                = -omega * a[1];
      L[2][1]                = omega * a[0];
      for (unsigned int i = 0; i < 1000; ++i)
        {
          m.update(L, dt, rho_ratio, st);
          EXPECT_NEAR(von_mises(st.S) / seq0, 1., 1e-10);
          EXPECT_NEAR(st.p / p0, 1., 1e-10);
        }
      EXPECT_EQ(st.eps_p, 0.);

      auto rodrigues = [&](const double theta) {
        dealii::Tensor<2, 3> K, R;
        K[0][1]                       = -a[2];
        K[0][2]                       = a[1];
        K[1][0]                       = a[2];
        K[1][2]                       = -a[0];
        K[2][0]                       = -a[1];
        K[2][1]                       = a[0];
        const dealii::Tensor<2, 3> K2 = K * K;
        for (unsigned int i = 0; i < 3; ++i)
          for (unsigned int j = 0; j < 3; ++j)
            R[i][j] =
              (i == j ? 1. : 0.) + std::sin(theta) * K[i][j] + (1. - std::cos(theta)) * K2[i][j];
        return R;
      };
      auto rotated = [&](const dealii::Tensor<2, 3> &R) {
        return dealii::Tensor<2, 3>(R * dealii::Tensor<2, 3>(S0) * dealii::transpose(R));
      };
      const dealii::Tensor<2, 3> S(st.S);
      const double exact_err = (S - rotated(rodrigues(0.5 * M_PI))).norm() / S0.norm();
      const double hw_angle  = 1000. * 2. * std::atan(0.5 * omega * dt);
      const double hw_err    = (S - rotated(rodrigues(hw_angle))).norm() / S0.norm();
      EXPECT_LT(exact_err, 1e-6) << states_names[static_cast<int>(c.s)];
      EXPECT_LT(hw_err, 1e-12) << states_names[static_cast<int>(c.s)];
      // The rotation really happened: S differs from S0 by O(|S0|).
      EXPECT_GT((S - dealii::Tensor<2, 3>(S0)).norm() / S0.norm(), 0.5);
    }
}

// At constant triaxiality X (quasi-static, isothermal) Johnson-Cook damage
// reaches 1 at eps_f = D1 + D2 exp(D3 X) (rate and temperature brackets
// are 1 for eps_dot* = 1, T* = 0) within 1%. Weldox 460E D1-D3.
TEST(Material, JohnsonCookDamageAtConstantTriaxiality)
{
  const Material m = make_material("set preset = weldox460e\n"
                                   "subsection thermal\n set Taylor-Quinney coefficient = 0\nend");
  for (const double X : {1. / 3., 0.8, 1.5})
    {
      const double eps_f        = wx_D1 + wx_D2 * std::exp(wx_D3 * X);
      MaterialPath p            = path(MaterialPathKind::triaxiality, 1e-3, 1.3 * eps_f, 3000);
      p.triaxiality             = X;
      const auto samples        = drive_material_path(m, p);
      double     eps_at_failure = -1.;
      for (unsigned int i = 1; i < samples.size(); ++i)
        {
          const auto &a = samples[i - 1].state, &b = samples[i].state;
          if (b.eps_p > 0.)
            {
              EXPECT_NEAR(-b.p / von_mises(b.S), X, 1e-8) << "step " << i;
            }
          if (a.damage < 1. && b.damage >= 1.)
            {
              // the step in which D crosses 1: interpolate eps_p linearly
              const double db = b.damage > a.damage ? b.damage - a.damage : 1.;
              eps_at_failure  = a.eps_p + (1. - a.damage) / db * (b.eps_p - a.eps_p);
            }
        }
      ASSERT_GT(eps_at_failure, 0.) << "X = " << X;
      EXPECT_NEAR(eps_at_failure / eps_f, 1., 1e-2) << "X = " << X;
      // With the nonlocal length of the preset (1 mm) the point keeps its
      // local driver past 1 (sum of d eps_p / eps_f, docs/theory_material.md
      // §6); the material driver prints the clamped value.
      EXPECT_NEAR(samples.back().state.damage / (samples.back().state.eps_p / eps_f), 1., 1e-2)
        << "X = " << X;
      EXPECT_NEAR(m.jc_failure_strain(X, 1e-3, 293.15) / eps_f, 1., 1e-12);
    }
  // ... and with nonlocal length = 0 the local indicator is clamped to 1.
  const Material local =
    make_material("set preset = weldox460e\n"
                  "subsection thermal\n set Taylor-Quinney coefficient = 0\nend\n"
                  "subsection damage\n set nonlocal length = 0\nend");
  EXPECT_EQ(local.nonlocal_length(), 0.);
  MaterialPath p = path(MaterialPathKind::triaxiality, 1e-3, 2., 3000);
  p.triaxiality  = 1. / 3.;
  EXPECT_EQ(drive_material_path(local, p).back().state.damage, 1.);
  EXPECT_EQ(m.nonlocal_length(), 1e-3);
}

// Adiabatic temperature rise and plastic work density match their
// integrals within 0.5%: the references are trapezoid sums over
// the recorded steps of J sigma_eq d eps_p (w_p, per reference volume) and
// chi J sigma_eq d eps_p / (rho0 c_p) (T; J sigma_eq/rho0 = sigma_eq/rho
// with the current density), with Weldox 460E rho0 = 7750, c_p = 452,
// chi = 0.9, at 1e3 1/s to eps = 0.5.
TEST(Material, AdiabaticHeatingAndPlasticWork)
{
  for (const StressState s : {StressState::three_dimensional, StressState::plane_stress})
    {
      const Material m = make_material("set preset = weldox460e", s);
      const auto     samples =
        drive_material_path(m, path(MaterialPathKind::uniaxial_stress, 1e3, 0.5, 2000, s));
      double w_ref = 0.;
      for (unsigned int i = 1; i < samples.size(); ++i)
        {
          const auto &a = samples[i - 1], &b = samples[i];
          // J of the 3D volume: in plane stress the driver's J is areal
          const double Ja = a.J * a.state.thickness_stretch, Jb = b.J * b.state.thickness_stretch;
          w_ref += 0.5 * (Ja * von_mises(a.state.S) + Jb * von_mises(b.state.S)) *
                   (b.state.eps_p - a.state.eps_p);
        }
      const double T_ref = 293.15 + 0.9 * w_ref / (7750. * 452.);
      const auto  &end   = samples.back().state;
      EXPECT_NEAR(end.w_p / w_ref, 1., 5e-3) << states_names[static_cast<int>(s)];
      EXPECT_NEAR((end.temperature - 293.15) / (T_ref - 293.15), 1., 5e-3)
        << states_names[static_cast<int>(s)];
      EXPECT_GT(end.temperature - 293.15, 50.); // the heating is not negligible
      // Thermal softening acts: the flow stress is below the isothermal one.
      EXPECT_LT(von_mises(end.S), weldox_static(end.eps_p) * (1. + 0.0079 * std::log(1e3)));
    }
}

// Plane stress keeps |sigma_zz| < 1e-6 sigma_eq in a plastic uniaxial test
//, and the thickness follows the plastic flow: lambda_z matches
// the in-plane lateral stretch exp(int L_yy dt) within 1% (isotropic J2:
// D_zz = D_yy in uniaxial stress) and is well below 1.
TEST(Material, PlaneStressKeepsSigmaZzZero)
{
  const Material m   = make_material("set preset = weldox460e", StressState::plane_stress);
  const auto samples = drive_material_path(m, path(MaterialPathKind::uniaxial_stress, 1e3, 0.3, 600,
                                                   StressState::plane_stress));
  double     lateral = 0.;
  for (unsigned int i = 1; i < samples.size(); ++i)
    {
      const auto &x = samples[i];
      lateral += x.L[1][1] * (x.time - samples[i - 1].time);
      const double seq = von_mises(x.state.S);
      ASSERT_GT(seq, 0.);
      EXPECT_LT(std::abs(x.state.stress()[2][2]), 1e-6 * seq) << "step " << i;
    }
  EXPECT_GT(samples.back().state.eps_p, 0.25);
  EXPECT_NEAR(samples.back().state.thickness_stretch / std::exp(lateral), 1., 1e-2);
  EXPECT_LT(samples.back().state.thickness_stretch, 0.9);
  // strain_zz is the log thickness strain
  EXPECT_NEAR(samples.back().state.strain[2][2], std::log(samples.back().state.thickness_stretch),
              1e-12);
}

// Elastic uniaxial strain: sigma_xx = (K + 4G/3) eps, sigma_yy = (K - 2G/3) eps
// with K = E/(3(1 - 2 nu)), G = E/(2(1 + nu)) for E = 210 GPa, nu = 0.3
// (built-in material), within 1e-6 relative at eps = 1e-7 (the EOS p =
// K(rho/rho0 - 1) differs from -K eps by K eps^2/2). Stored energy
// w_int = (K + 4G/3) eps^2 / 2 within 1e-6.
TEST(Material, ElasticUniaxialStrain)
{
  const double E = 210e9, nu = 0.3, K = E / (3. * (1. - 2. * nu)), G = E / (2. * (1. + nu));
  for (const StressState s : {StressState::three_dimensional, StressState::plane_strain})
    for (const double eps : {1e-7, -1e-7})
      {
        Material   m;
        const auto samples =
          drive_material_path(m, path(MaterialPathKind::uniaxial_strain, 1., eps, 10, s));
        const auto sigma = samples.back().state.stress();
        EXPECT_NEAR(sigma[0][0] / ((K + 4. * G / 3.) * eps), 1., 1e-6);
        EXPECT_NEAR(sigma[1][1] / ((K - 2. * G / 3.) * eps), 1., 1e-6);
        EXPECT_NEAR(sigma[2][2] / ((K - 2. * G / 3.) * eps), 1., 1e-6);
        EXPECT_NEAR(samples.back().state.w_int / (0.5 * (K + 4. * G / 3.) * eps * eps), 1., 1e-6);
        EXPECT_EQ(samples.back().state.eps_p, 0.);
      }
}

// Plane-stress elastic uniaxial stress: sigma_xx = E eps within 1e-6
// relative at eps = 1e-7, sigma_yy = sigma_zz = 0 (to 1e-6), and the thickness strain
// is -nu eps (Hooke).
TEST(Material, PlaneStressElasticUniaxialStress)
{
  const double E = 210e9, nu = 0.3;
  Material     m;
  const auto  samples = drive_material_path(m, path(MaterialPathKind::uniaxial_stress, 1., 1e-7, 10,
                                                    StressState::plane_stress));
  const auto &st      = samples.back().state;
  const auto  sigma   = st.stress();
  EXPECT_NEAR(sigma[0][0] / (E * 1e-7), 1., 1e-6);
  // (1e-6: p = K(rho/rho0 - 1) is resolved to about K 1e-15 = 2e-4 Pa,
  // here 1e-8 of sigma_xx)
  EXPECT_LT(std::abs(sigma[1][1]), 1e-6 * sigma[0][0]);
  EXPECT_LT(std::abs(sigma[2][2]), 1e-6 * sigma[0][0]);
  EXPECT_NEAR(std::log(st.thickness_stretch) / (-nu * 1e-7), 1., 1e-5);
}

// Mie-Grueneisen with S = Gamma = 0 reduces to p = a0 eta, a0 = rho0 C0^2
// (docs/theory_material.md §2), for small eta: with C0 = 5000 m/s (deliberately not
// sqrt(K/rho0)), rho0 = 7850, eta = +-1e-5 the quadratic term b0 eta^2 =
// -a0 eta^2 allows a relative difference of eta; we check 2e-5.
TEST(Material, MieGruneisenReducesToLinearForSmallEta)
{
  const Material m = make_material("set equation of state = mie-gruneisen\n"
                                   "subsection mie-gruneisen\n set bulk sound speed C0 = 5000\n"
                                   " set Hugoniot slope S = 0\n set Gruneisen gamma = 0\nend",
                                   StressState::three_dimensional);
  for (const double eta : {1e-5, -1e-5})
    {
      MaterialPointState   st = m.initial_state();
      dealii::Tensor<2, 3> L;
      L[0][0] = -eta; // volume change only along x, dt = 1 s: rho/rho0 = 1 + eta
      m.update(L, 1., 1. + eta, st);
      EXPECT_NEAR(st.p / (7850. * 5000. * 5000. * eta), 1., 2e-5);
    }
  // and the built-in C0 = sqrt(K/rho0) gives the linear EOS itself
  const Material       lin;
  const Material       mg = make_material("set equation of state = mie-gruneisen\n"
                                                "subsection mie-gruneisen\n set Hugoniot slope S = 0\n"
                                                " set Gruneisen gamma = 0\nend");
  MaterialPointState   a = lin.initial_state(), b = mg.initial_state();
  dealii::Tensor<2, 3> L;
  L[0][0] = 1e-6;
  lin.update(L, 1., 1. / (1. + 1e-6), a);
  mg.update(L, 1., 1. / (1. + 1e-6), b);
  EXPECT_NEAR(b.p / a.p, 1., 2e-6);
}

// Mie-Grueneisen at a strong compression (eta ~ 0.05, uniaxial strain):
// p = (1 - Gamma eta/2) p_H + Gamma rho e with p_H = a0 eta + b0 eta^2 +
// c0 eta^3 and the constants of the steel presets (C0 = 4569, S = 1.49,
// Gamma = 2.17) evaluated here, using the state's own e_int, to 1e-10; and
// e_int is the trapezoid integral of sigma:d(eps)/rho over the path within 1e-4.
TEST(Material, MieGruneisenHugoniotPressure)
{
  const Material m =
    make_material("set preset = weldox460e\nset equation of state = mie-gruneisen\n"
                  "set strength model = elastic");
  const auto samples =
    drive_material_path(m, path(MaterialPathKind::uniaxial_strain, 1e3, -0.05, 2000));
  const auto  &end  = samples.back();
  const double rho0 = 7750., C0 = 4569., S = 1.49, Gamma = 2.17;
  const double a0 = rho0 * C0 * C0, b0 = a0 * (1. + 2. * (S - 1.)),
               c0  = a0 * (2. * (S - 1.) + 3. * (S - 1.) * (S - 1.));
  const double eta = 1. / end.J - 1.;
  const double pH  = a0 * eta + b0 * eta * eta + c0 * eta * eta * eta;
  const double p   = (1. - 0.5 * Gamma * eta) * pH + Gamma * rho0 * (1. + eta) * end.state.e_int;
  EXPECT_GT(eta, 0.05);
  EXPECT_NEAR(end.state.p / p, 1., 1e-10);
  double e = 0.;
  for (unsigned int i = 1; i < samples.size(); ++i)
    {
      const auto &a = samples[i - 1], &b = samples[i];
      // uniaxial strain: sigma : D dt = sigma_xx d(ln stretch), per unit mass
      e += 0.5 * (a.state.stress()[0][0] * a.J + b.state.stress()[0][0] * b.J) / rho0 *
           (b.strain - a.strain);
    }
  // The material weights each step with J at its end, the trapezoid here
  // with J at both ends: a first-order difference of about dJ/2 = 1.3e-5.
  EXPECT_NEAR(end.state.e_int / e, 1., 1e-4);
  EXPECT_GT(end.state.e_int, 0.);
}

// Other damage models, against their definitions: critical plastic strain
// (D = eps_p/0.3, mild-steel preset), Cockcroft-Latham (trapezoid of
// max(sigma_1, 0) d eps_p / W_c; in uniaxial tension sigma_1 = sigma_xx),
// max principal stress (elastic, D = sigma_xx/sigma_crit).
TEST(Material, OtherDamageModels)
{
  {
    const Material m = make_material("set preset = mild-steel");
    const auto s = drive_material_path(m, path(MaterialPathKind::uniaxial_stress, 1., 0.2, 200));
    EXPECT_NEAR(s.back().state.damage, s.back().state.eps_p / 0.3, 1e-14);
  }
  {
    const Material m =
      make_material("set preset = steel1006\nset damage model = cockcroft-latham\n"
                    "subsection damage\n set Cockcroft-Latham critical work = 5e8\nend");
    const auto s = drive_material_path(m, path(MaterialPathKind::uniaxial_stress, 1., 0.3, 600));
    double     W = 0.;
    for (unsigned int i = 1; i < s.size(); ++i)
      W += 0.5 * (s[i - 1].state.stress()[0][0] + s[i].state.stress()[0][0]) *
           (s[i].state.eps_p - s[i - 1].state.eps_p);
    EXPECT_NEAR(s.back().state.damage / std::min(1., W / 5e8), 1., 5e-3);
  }
  {
    const Material m =
      make_material("set damage model = max principal stress\n"
                    "subsection damage\n set critical principal stress = 1e9\nend");
    const auto s = drive_material_path(m, path(MaterialPathKind::uniaxial_stress, 1., 1e-3, 10));
    EXPECT_NEAR(s.back().state.damage, 210e9 * 1e-3 / 1e9, 1e-3 * 0.21);
  }
}

// Elastic strength: no plasticity, infinite yield stress; the sound speed
// at rho0 equals the wave speed sqrt((K + 4G/3)/rho0) = 6001 m/s (for
// E = 210 GPa, nu = 0.3, rho = 7850) and the plane-stress wave speed
// sqrt(E/(rho (1 - nu^2))) = 5422 m/s, both to 1 m/s.
TEST(Material, ElasticWaveSpeeds)
{
  Material m;
  EXPECT_TRUE(std::isinf(m.yield_stress(m.initial_state())));
  EXPECT_NEAR(m.wave_speed(), 6001., 1.);
  EXPECT_NEAR(m.sound_speed(1.), 6001., 1.);
  m.set_stress_state(StressState::plane_stress);
  EXPECT_NEAR(m.wave_speed(), std::sqrt(210e9 / (7850. * (1. - 0.09))), 1e-9);
  EXPECT_NEAR(m.wave_speed(), 5422., 1.);
}

// Robustness: random velocity gradients that change abruptly every step
// (loading, unloading, reversal; strain increments 1e-5 to 1e-2 per step)
// for a rate- and temperature-dependent Johnson-Cook material (thermal
// softening from the adiabatic heating) in every stress state. After every
// step: sigma_eq <= sigma_y(state) (1e-8; equality after a plastic step,
// checked to 1e-8), plane stress keeps |sigma_zz| < 1e-6 sigma_eq (+1 Pa
// absolute), and nothing throws. A fixed seed makes the run deterministic.
TEST(Material, RandomLoadingStaysOnOrInsideTheYieldSurface)
{
  for (const StressState s :
       {StressState::plane_strain, StressState::plane_stress, StressState::three_dimensional})
    {
      const Material                         m = make_material("set preset = weldox460e", s);
      std::mt19937                           rng(12345);
      std::uniform_real_distribution<double> u(-1., 1.);
      MaterialPointState                     st        = m.initial_state();
      double                                 rho_ratio = 1.;
      unsigned int                           n_plastic = 0;
      for (unsigned int step = 0; step < 4000; ++step)
        {
          dealii::Tensor<2, 3> L;
          const unsigned int   nd = (s == StressState::three_dimensional ? 3 : 2);
          for (unsigned int i = 0; i < nd; ++i)
            for (unsigned int j = 0; j < nd; ++j)
              L[i][j] = 1e3 * u(rng);
          // mostly small steps, now and then a large one
          const double dt  = (step % 97 == 0 ? 1e-5 : 1e-7) * (1. + u(rng));
          double       trL = 0.;
          for (unsigned int i = 0; i < nd; ++i)
            trL += L[i][i];
          rho_ratio *= std::exp(-trL * dt);
          const double eps_before = st.eps_p;
          ASSERT_NO_THROW(m.update(L, dt, rho_ratio, st)) << "step " << step;
          const double seq = von_mises(st.S), sy = m.yield_stress(st);
          if (st.eps_p > eps_before)
            {
              EXPECT_NEAR(seq / sy, 1., 1e-8) << to_string(s) << " step " << step;
              ++n_plastic;
            }
          else
            {
              EXPECT_LE(seq, sy * (1. + 1e-8)) << to_string(s) << " step " << step;
            }
          if (s == StressState::plane_stress)
            {
              EXPECT_LT(std::abs(st.stress()[2][2]), 1e-6 * seq + 1.) << "step " << step;
            }
          ASSERT_TRUE(std::isfinite(st.p) && std::isfinite(st.temperature));
        }
      EXPECT_GT(n_plastic, 100u) << to_string(s);
      EXPECT_GT(st.temperature, 300.) << to_string(s);
    }
}

// The continued powers of the yield function (eps_p^n and T*^m from the
// pairs cached by the previous step, docs/theory_material.md §10) against
// Material::yield_stress(), which evaluates the Johnson-Cook law with
// std::pow and std::log directly: on every plastic step of a stretch at a
// rate that jumps by up to a factor 3 from step to step (so the relative
// change of eps_p and T* per step spreads over 1e-4 ... 1e-1, through all
// three branches of power_from_u() in core/material.cc), sigma_eq /
// sigma_y = 1 within 1e-10. The return maps converge to ~1e-12; a
// continued power off by more than 1e-10 relative would show here (a
// wrong series coefficient fails it).
// Reference: the closed-form law, docs/theory_material.md §3.
TEST(Material, ContinuedPowersMatchTheClosedFormLaw)
{
  for (const StressState s : {StressState::plane_strain, StressState::plane_stress})
    {
      const Material                         m = make_material("set preset = weldox460e", s);
      std::mt19937                           rng(4711);
      std::uniform_real_distribution<double> u(0., 1.);
      MaterialPointState                     st = m.initial_state();
      unsigned int bands[3]                     = {0, 0, 0}; // Delta/eps_n < 1e-3, < 3e-2, larger
      for (unsigned int step = 0; step < 3000; ++step)
        {
          const double         rate = 2e3 * std::pow(3., 2. * u(rng) - 1.);
          dealii::Tensor<2, 3> L;
          L[0][0]                 = rate;
          L[1][1]                 = -0.5 * rate;
          L[0][1]                 = 0.2 * rate;
          const double eps_before = st.eps_p;
          ASSERT_NO_THROW(m.update(L, 1e-7, 1., st)) << "step " << step;
          if (st.eps_p > eps_before && eps_before > 0.)
            {
              const double rel = (st.eps_p - eps_before) / eps_before;
              ++bands[rel < 1e-3 ? 0 : rel < 3e-2 ? 1 : 2];
              EXPECT_NEAR(von_mises(st.S) / m.yield_stress(st), 1., 1e-10)
                << to_string(s) << " step " << step;
            }
        }
      // each branch taken often
      EXPECT_GT(bands[0], 100u) << to_string(s);
      EXPECT_GT(bands[1], 100u) << to_string(s);
      EXPECT_GT(bands[2], 10u) << to_string(s);
    }
}

// A plastic model inside its elastic range: every update of a point whose
// last step was elastic goes through the elastic-first path
// (docs/theory_material.md §10), which must give the elastic update of the
// same constants. Reference: the same material with `strength model =
// elastic` (the elastic-only code), fed the same random small velocity
// gradients with spin; all state fields agree within 1e-12 of their scale
// (the two are compiled separately, so the last bits may differ), and the
// Johnson-Cook point never yields (stresses stay below 100 MPa, A = 499
// MPa).
TEST(Material, ElasticRangeOfAPlasticModelIsTheElasticUpdate)
{
  for (const StressState s :
       {StressState::plane_strain, StressState::plane_stress, StressState::three_dimensional})
    {
      const Material jc = make_material("set preset = weldox460e", s);
      const Material el = make_material("set preset = weldox460e\nset strength model = elastic", s);
      std::mt19937   rng(2026);
      std::uniform_real_distribution<double> u(-1., 1.);
      MaterialPointState                     a = jc.initial_state(), b = el.initial_state();
      double                                 rho_ratio = 1.;
      const unsigned int                     nd = (s == StressState::three_dimensional ? 3 : 2);
      double                                 max_seq = 0.;
      for (unsigned int step = 0; step < 300; ++step)
        {
          dealii::Tensor<2, 3> L;
          for (unsigned int i = 0; i < nd; ++i)
            for (unsigned int j = 0; j < nd; ++j)
              L[i][j] = 1e2 * u(rng);
          const double dt  = 1e-7 * (1. + 0.5 * u(rng));
          double       trL = 0.;
          for (unsigned int i = 0; i < nd; ++i)
            trL += L[i][i];
          rho_ratio *= std::exp(-trL * dt);
          jc.update(L, dt, rho_ratio, a);
          el.update(L, dt, rho_ratio, b);
          ASSERT_EQ(a.eps_p, 0.) << to_string(s) << " step " << step;
          const double sc = 1. + std::abs(b.S.norm()) + std::abs(b.p); // [Pa]
          for (unsigned int i = 0; i < 3; ++i)
            for (unsigned int j = 0; j < 3; ++j)
              {
                ASSERT_NEAR(a.S[i][j], b.S[i][j], 1e-12 * sc) << to_string(s) << " step " << step;
                ASSERT_NEAR(a.strain[i][j], b.strain[i][j], 1e-12 * (1e-6 + b.strain.norm()))
                  << to_string(s) << " step " << step;
              }
          ASSERT_NEAR(a.p, b.p, 1e-12 * sc) << to_string(s) << " step " << step;
          ASSERT_NEAR(a.w_int, b.w_int, 1e-12 * (1. + std::abs(b.w_int))) << to_string(s);
          ASSERT_NEAR(a.e_int, b.e_int, 1e-12 * (1. + std::abs(b.e_int))) << to_string(s);
          ASSERT_NEAR(a.thickness_stretch, b.thickness_stretch, 1e-14) << to_string(s);
          ASSERT_EQ(a.temperature, b.temperature) << to_string(s);
          ASSERT_EQ(a.eps_p_rate, 0.) << to_string(s);
          max_seq = std::max(max_seq, von_mises(a.S));
        }
      EXPECT_GT(max_seq, 1e6) << to_string(s); // the loading did something
      EXPECT_LT(max_seq, 1e8) << to_string(s); // and stayed elastic
    }
}

// update_points() (several points in one call; in plane stress with a
// plastic model and the linear EOS, the elastic-first and continued-flow
// updates run in SIMD lanes) against update() at each point, for 1 to 9 points (full and
// padded lane groups) loaded so that some stay elastic, some yield, unload
// and reload: every state field within 1e-12 of its scale after each step
// (the lanes do the operations of the scalar update, but the compiler may
// fuse them differently), the pressure p = K (rho/rho0 - 1) within one ulp
// of rho/rho0 more (K 1e-15), and the work densities within that times
// the volume change. Also the stress states and models without lanes.
// Reference: Material::update(), point by point.
TEST(Material, UpdatePointsIsUpdateAtEachPoint)
{
  struct Case
  {
    std::string body;
    StressState s;
    double      noise = 50.; ///< random part of L [1/s]
  };
  const std::vector<Case> cases = {
    {"set preset = weldox460e", StressState::plane_stress},
    // smooth loading: continued plastic flow in the plastic lanes
    {"set preset = weldox460e", StressState::plane_stress, 0.},
    {"set preset = weldox460e\nset damage model = none", StressState::plane_stress},
    {"set strength model = linear hardening\nsubsection hardening\n set yield stress A = 300e6\n"
     " set hardening modulus B = 1e9\nend",
     StressState::plane_stress},
    {"set preset = weldox460e", StressState::plane_strain},
    {"set preset = weldox460e\nset strength model = elastic", StressState::plane_stress}};
  for (const Case &c : cases)
    for (unsigned int n = 1; n <= 9; ++n)
      {
        const Material                         m = make_material(c.body, c.s);
        std::mt19937                           rng(7 + n);
        std::uniform_real_distribution<double> u(-1., 1.);
        std::vector<MaterialPointState>        a(n, m.initial_state()), b(n, m.initial_state());
        std::vector<std::array<double, 4>>     M(n);
        std::vector<double> phase(n), amp(n), rr(n, 1.), sw(n, 0.), se(n, 0.), ss(n, 0.), sv(n, 0.),
          sz(n, 0.);
        for (unsigned int q = 0; q < n; ++q)
          {
            for (double &x : M[q])
              x = u(rng);
            phase[q] = 3. * u(rng);
            amp[q]   = 2e3 * (0.1 + (q + 1) % 4) / 3.; // 67 to 2100 1/s
          }
        unsigned int n_elastic = 0, n_plastic = 0;
        for (unsigned int step = 0; step < 400; ++step)
          {
            const double        dt = 1e-7 * (1. + 0.3 * u(rng));
            std::vector<double> L[4];
            for (auto &l : L)
              l.resize(n);
            for (unsigned int q = 0; q < n; ++q)
              {
                const double f = amp[q] * std::sin(2. * M_PI * step / 150. + phase[q]);
                for (unsigned int k = 0; k < 4; ++k)
                  L[k][q] = f * M[q][k] + c.noise * u(rng);
                rr[q] *= std::exp(-(L[0][q] + L[3][q]) * dt);
                sv[q] += std::abs(L[0][q] + L[3][q]) * dt;
              }
            m.update_points(n, L[0].data(), L[1].data(), L[2].data(), L[3].data(), dt, rr.data(),
                            a.data());
            for (unsigned int q = 0; q < n; ++q)
              {
                dealii::Tensor<2, 3> Lq;
                Lq[0][0] = L[0][q];
                Lq[0][1] = L[1][q];
                Lq[1][0] = L[2][q];
                Lq[1][1] = L[3][q];
                m.update(Lq, dt, rr[q], b[q]);
                const MaterialPointState &x = a[q], &y = b[q];
                const std::string         where = c.body.substr(0, 40) + " " + to_string(c.s) +
                                          ", n = " + std::to_string(n) + ", point " +
                                          std::to_string(q) + ", step " + std::to_string(step);
                // Scales: the largest so far (round-off accumulates over
                // the history, and a tensor can pass through 0).
                se[q] = std::max(se[q], 1e-6 + y.strain.norm());
                // D_zz dt is resolved only to the round-off of rho/rho0 in
                // the pressure of the sigma_zz = 0 residual (an ulp, 2.2e-16,
                // where the lanes and the scalar update round it
                // differently): allow two ulp of strain per step.
                sz[q] += 4.4e-16;
                ss[q]           = std::max(ss[q], 1. + y.S.norm() + std::abs(y.p));
                const double sc = ss[q];
                // p = K (rho/rho0 - 1): one ulp of rho/rho0 is K 1.1e-16
                const double pr = 1e-15 * m.bulk_modulus();
                for (unsigned int i = 0; i < 3; ++i)
                  for (unsigned int j = 0; j < 3; ++j)
                    {
                      ASSERT_NEAR(x.S[i][j], y.S[i][j], 1e-12 * sc) << where;
                      ASSERT_NEAR(x.strain[i][j], y.strain[i][j], 1e-12 * se[q] + sz[q]) << where;
                    }
                ASSERT_NEAR(x.p, y.p, 1e-12 * sc + pr) << where;
                ASSERT_NEAR(x.eps_p, y.eps_p, 1e-12 * (se[q] + y.eps_p)) << where;
                ASSERT_NEAR(x.eps_p_rate, y.eps_p_rate, 1e-12 * (se[q] + y.eps_p) / dt) << where;
                ASSERT_NEAR(x.temperature, y.temperature, 1e-12 * y.temperature) << where;
                ASSERT_NEAR(x.damage, y.damage, 1e-12) << where;
                // Work densities: on the scale of stress times strain (the
                // stored energy; w_int itself can be near 0 after unloading).
                sw[q] =
                  std::max(sw[q], 1. + std::abs(y.w_int) + std::abs(y.w_p) + sc * y.strain.norm());
                // and the pressure's round-off pr times the volume change
                // (tr D dt, D_zz included: at most twice the in-plane trace).
                const double swp = 1e-12 * sw[q] + 2. * pr * sv[q];
                ASSERT_NEAR(x.w_int, y.w_int, swp) << where;
                ASSERT_NEAR(x.w_p, y.w_p, 1e-12 * sw[q]) << where;
                ASSERT_NEAR(x.e_int, y.e_int, swp / m.density()) << where;
                ASSERT_NEAR(x.thickness_stretch, y.thickness_stretch, 1e-14) << where;
                if (y.eps_p_rate > 0.)
                  ++n_plastic;
                else
                  ++n_elastic;
              }
          }
        // Both paths were taken (loading, yielding, unloading, reloading).
        EXPECT_GT(n_elastic, 40u) << c.body << " n = " << n;
        if (c.body.find("elastic") == std::string::npos)
          {
            EXPECT_GT(n_plastic, 40u) << c.body << " n = " << n;
          }
      }
}

// update_points() with an error handler: a point whose update throws (a NaN
// velocity gradient: the plane-stress D_zz iteration cannot converge) is
// reported by its index, and the other points of the call are still
// updated as update() updates them; without a handler the exception is
// passed on. Reference: Material::update() at each point.
TEST(Material, UpdatePointsReportsAFailingPointAndUpdatesTheOthers)
{
  const Material     m = make_material("set preset = weldox460e", StressState::plane_stress);
  const unsigned int n = 6;
  double             L[4][n], rr[n];
  for (unsigned int q = 0; q < n; ++q)
    {
      L[0][q] = 100. * (q + 1);
      L[1][q] = 30.;
      L[2][q] = -20.;
      L[3][q] = -40. * q;
      rr[q]   = 1. - 1e-6 * q;
    }
  L[0][2] = std::numeric_limits<double>::quiet_NaN();
  std::vector<MaterialPointState>   a(n, m.initial_state()), b(n, m.initial_state());
  std::vector<MaterialPointState *> pa(n);
  for (unsigned int q = 0; q < n; ++q)
    pa[q] = &a[q];
  std::vector<unsigned int>         failed;
  const Material::PointErrorHandler on_error = [&](unsigned int q, const std::exception &) {
    failed.push_back(q);
  };
  m.update_points(n, L[0], L[1], L[2], L[3], 1e-7, rr, pa.data(), &on_error);
  ASSERT_EQ(failed, std::vector<unsigned int>{2});
  for (unsigned int q = 0; q < n; ++q)
    {
      if (q == 2)
        continue;
      dealii::Tensor<2, 3> Lq;
      Lq[0][0] = L[0][q];
      Lq[0][1] = L[1][q];
      Lq[1][0] = L[2][q];
      Lq[1][1] = L[3][q];
      m.update(Lq, 1e-7, rr[q], b[q]);
      EXPECT_GT(b[q].S.norm(), 0.) << q;
      for (unsigned int i = 0; i < 3; ++i)
        for (unsigned int j = 0; j < 3; ++j)
          EXPECT_NEAR(a[q].S[i][j], b[q].S[i][j], 1e-12 * b[q].S.norm()) << q;
      // and the pressure's one ulp of rho/rho0 (K 1.1e-16; as in
      // UpdatePointsIsUpdateAtEachPoint)
      EXPECT_NEAR(a[q].p, b[q].p, 1e-12 * (1. + std::abs(b[q].p)) + 1e-15 * m.bulk_modulus()) << q;
    }
  std::vector<MaterialPointState> c(n, m.initial_state());
  EXPECT_ANY_THROW(m.update_points(n, L[0], L[1], L[2], L[3], 1e-7, rr, c.data()));
}
