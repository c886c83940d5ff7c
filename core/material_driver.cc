// `hybeam material`: one material point along a strain path.

#include <hybeam/core/case_settings.h>
#include <hybeam/core/exceptions.h>
#include <hybeam/core/material_driver.h>
#include <hybeam/core/parameters.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <sstream>

namespace hybeam
{
  namespace
  {
    double
    parse_double(const std::string &text, const std::string &what)
    {
      const char  *begin = text.c_str();
      char        *end   = nullptr;
      const double v     = std::strtod(begin, &end);
      HYBEAM_CHECK_INPUT(end != begin && *end == '\0' && std::isfinite(v),
                         "hybeam material: ", what, " = '", text, "' is not a number.");
      return v;
    }

    // Residuals of the mixed control: the stress components that the
    // lateral velocity gradient must drive to their target.
    struct Control
    {
      unsigned int n_unknowns = 0;
      // L(u) and the residuals r(sigma)
      std::function<void(const double *u, dealii::Tensor<2, 3> &L)> set_L;
      std::function<void(const MaterialPointState &s, double *r)>   residual;
      double guess[2] = {0., 0.}; ///< elastic guess of the unknowns
    };

    double
    norm(const double *r, const unsigned int n)
    {
      double s = 0.;
      for (unsigned int i = 0; i < n; ++i)
        s += r[i] * r[i];
      return std::sqrt(s);
    }

    void
    check_path(const MaterialPath &path)
    {
      HYBEAM_CHECK_INPUT(path.rate > 0. && std::isfinite(path.rate),
                         "hybeam material: --rate = ", path.rate,
                         " is not allowed: it must be > 0 [1/s].");
      HYBEAM_CHECK_INPUT(path.final_strain != 0. && std::isfinite(path.final_strain),
                         "hybeam material: --to = ", path.final_strain,
                         " is not allowed: it must be a non-zero strain.");
      HYBEAM_CHECK_INPUT(path.n_steps >= 1, "hybeam material: --steps must be >= 1.");
      HYBEAM_CHECK_INPUT(path.kind != MaterialPathKind::triaxiality ||
                           path.stress_state != StressState::plane_stress ||
                           std::abs(path.triaxiality) <= 2. / 3.,
                         "hybeam material: --path triaxiality=", path.triaxiality,
                         " cannot be held in plane stress: allowed -2/3 <= X <= 2/3.");
    }

    // The control of a path: the prescribed velocity gradient component
    // (rate Lx), the lateral unknowns, their elastic guess, and the stress
    // residuals they must drive to zero.
    Control
    path_control(const MaterialPath &path, const Material &m, const double Lx)
    {
      const bool   three_d = path.stress_state == StressState::three_dimensional;
      const double nu      = m.poisson_ratio();
      const double X       = path.triaxiality;
      Control      c;
      switch (path.kind)
        {
          case MaterialPathKind::uniaxial_strain:
            c.set_L = [Lx](const double *, dealii::Tensor<2, 3> &L) { L[0][0] = Lx; };
            break;
          case MaterialPathKind::simple_shear:
            c.set_L = [Lx](const double *, dealii::Tensor<2, 3> &L) { L[0][1] = Lx; };
            break;
          case MaterialPathKind::uniaxial_stress:
            if (three_d)
              {
                c.n_unknowns = 2;
                c.guess[0] = c.guess[1] = -nu * Lx;
                c.set_L                 = [Lx](const double *v, dealii::Tensor<2, 3> &L) {
                  L[0][0] = Lx;
                  L[1][1] = v[0];
                  L[2][2] = v[1];
                };
                c.residual = [](const MaterialPointState &s, double *r) {
                  const auto sigma = s.stress();
                  r[0]             = sigma[1][1];
                  r[1]             = sigma[2][2];
                };
              }
            else
              {
                c.n_unknowns = 1;
                c.guess[0] =
                  (path.stress_state == StressState::plane_strain ? -nu / (1. - nu) : -nu) * Lx;
                c.set_L = [Lx](const double *v, dealii::Tensor<2, 3> &L) {
                  L[0][0] = Lx;
                  L[1][1] = v[0];
                };
                c.residual = [](const MaterialPointState &s, double *r) {
                  r[0] = s.stress()[1][1];
                };
              }
            break;
          case MaterialPathKind::triaxiality:
            {
              c.n_unknowns = 1;
              if (three_d)
                {
                  // axisymmetric elastic guess: sigma_2 = k sigma_1
                  const double k   = (3. * X - 1.) / (3. * X + 2.);
                  const double den = 1. - 2. * nu * k;
                  c.guess[0]       = (std::isfinite(k) && std::abs(den) > 1e-3) ?
                                       (k - nu * (1. + k)) / den * Lx :
                                       0.;
                }
              c.set_L = [Lx, three_d](const double *v, dealii::Tensor<2, 3> &L) {
                L[0][0] = Lx;
                L[1][1] = v[0];
                if (three_d)
                  L[2][2] = v[0];
              };
              c.residual = [X](const MaterialPointState &s, double *r) {
                r[0] = -s.p - X * von_mises(s.S);
              };
              break;
            }
        }

      return c;
    }

    // Newton iterations (finite-difference Jacobian, backtracking) on the
    // lateral unknowns u of one step until the control residuals are within
    // the tolerance that evaluate() returns; then the state belongs to the
    // accepted unknowns.
    void
    solve_mixed_control(const std::function<double(const double *, double *)> &evaluate,
                        const Control                                         &c,
                        const double                                           rate,
                        const unsigned int                                     step,
                        const double                                           strain,
                        double                                                *u)
    {
      double r[2]      = {0., 0.};
      double tol       = evaluate(u, r);
      bool   converged = norm(r, c.n_unknowns) <= tol;
      for (unsigned int it = 0; it < 50 && !converged; ++it)
        {
          // Finite-difference Jacobian.
          const unsigned int n = c.n_unknowns;
          double             Jm[2][2];
          for (unsigned int j = 0; j < n; ++j)
            {
              double       v[2] = {u[0], u[1]};
              const double h    = 1e-6 * (std::abs(u[j]) + rate);
              v[j] += h;
              double rp[2];
              evaluate(v, rp);
              for (unsigned int i = 0; i < n; ++i)
                Jm[i][j] = (rp[i] - r[i]) / h;
            }
          double du[2] = {0., 0.};
          if (n == 1)
            du[0] = -r[0] / Jm[0][0];
          else
            {
              const double det = Jm[0][0] * Jm[1][1] - Jm[0][1] * Jm[1][0];
              du[0]            = -(Jm[1][1] * r[0] - Jm[0][1] * r[1]) / det;
              du[1]            = -(-Jm[1][0] * r[0] + Jm[0][0] * r[1]) / det;
            }
          // Backtracking on the residual norm.
          const double r0     = norm(r, n);
          double       lambda = 1.;
          double       v[2], rv[2];
          for (unsigned int ls = 0; ls < 30; ++ls, lambda *= 0.5)
            {
              for (unsigned int i = 0; i < n; ++i)
                v[i] = u[i] + lambda * du[i];
              tol = evaluate(v, rv);
              if (norm(rv, n) < r0 || norm(rv, n) <= tol)
                break;
            }
          for (unsigned int i = 0; i < n; ++i)
            {
              u[i] = v[i];
              r[i] = rv[i];
            }
          converged = norm(r, n) <= tol;
        }
      if (!converged)
        throw NumericalFault(
          internal::concat("hybeam material: the mixed control did not converge at step ", step,
                           " (strain ", strain, "); residual ", norm(r, c.n_unknowns), " Pa."));
      // The state must belong to the accepted unknowns.
      evaluate(u, r);
    }

  } // namespace

  void
  parse_material_path_name(const std::string &text, MaterialPath &path)
  {
    if (text == "uniaxial-stress")
      path.kind = MaterialPathKind::uniaxial_stress;
    else if (text == "uniaxial-strain")
      path.kind = MaterialPathKind::uniaxial_strain;
    else if (text == "simple-shear")
      path.kind = MaterialPathKind::simple_shear;
    else if (text.rfind("triaxiality=", 0) == 0)
      {
        path.kind        = MaterialPathKind::triaxiality;
        path.triaxiality = parse_double(text.substr(12), "--path triaxiality");
      }
    else
      throw InputError("hybeam material: --path '" + text +
                       "' is not known; allowed: uniaxial-stress, uniaxial-strain, "
                       "simple-shear, triaxiality=X.");
  }

  void
  drive_material_path(const Material                                        &material,
                      const MaterialPath                                    &path,
                      const std::function<void(const MaterialPathSample &)> &sink)
  {
    check_path(path);
    Material m = material;
    m.set_stress_state(path.stress_state);
    const bool   three_d = path.stress_state == StressState::three_dimensional;
    const double sgn     = path.final_strain > 0. ? 1. : -1.;
    const double Lx      = sgn * path.rate;
    const double dt      = std::abs(path.final_strain) / path.rate / path.n_steps;

    const Control      c    = path_control(path, m, Lx);
    double             u[2] = {c.guess[0], c.guess[1]};
    MaterialPathSample sample;
    sample.state = m.initial_state();
    sink(sample);

    const double floor_abs = 1e-15 * m.shear_modulus();
    for (unsigned int step = 1; step <= path.n_steps; ++step)
      {
        const MaterialPointState &old   = sample.state;
        double                    J_new = 1.;
        MaterialPointState        trial;
        dealii::Tensor<2, 3>      L;
        // One material update from the old state with lateral unknowns v.
        auto evaluate = [&](const double *v, double *r) {
          L = 0;
          c.set_L(v, L);
          const double trL = L[0][0] + L[1][1] + (three_d ? L[2][2] : 0.);
          J_new            = sample.J * std::exp(trL * dt);
          trial            = old;
          m.update(L, dt, 1. / J_new, trial);
          if (c.n_unknowns > 0)
            c.residual(trial, r);
          const auto   sigma = trial.stress();
          const double scale = von_mises(trial.S) + std::abs(trial.p) + sigma.norm();
          return 1e-11 * scale + floor_abs;
        };

        if (c.n_unknowns > 0)
          solve_mixed_control(evaluate, c, path.rate, step, sample.strain, u);
        else
          {
            double r[2];
            evaluate(u, r);
          }
        sample.step = step;
        sample.time = step * dt;
        sample.strain += Lx * dt;
        sample.J     = J_new;
        sample.L     = L;
        sample.state = trial;
        sink(sample);
      }
  }

  std::vector<MaterialPathSample>
  drive_material_path(const Material &material, const MaterialPath &path)
  {
    std::vector<MaterialPathSample> out;
    out.reserve(path.n_steps + 1);
    drive_material_path(material, path, [&](const MaterialPathSample &s) { out.push_back(s); });
    return out;
  }

  std::string
  material_csv_header()
  {
    return "time_s,strain,sxx_Pa,syy_Pa,szz_Pa,sxy_Pa,syz_Pa,sxz_Pa,seq_Pa,p_Pa,eps_p,T_K,D,"
           "w_p_J_per_m3";
  }

  std::string
  material_csv_row(const MaterialPathSample &s)
  {
    const auto         sigma = s.state.stress();
    std::ostringstream o;
    o.precision(12);
    o << s.time << ',' << s.strain << ',' << sigma[0][0] << ',' << sigma[1][1] << ',' << sigma[2][2]
      << ',' << sigma[0][1] << ',' << sigma[1][2] << ',' << sigma[0][2] << ','
      << von_mises(s.state.S) << ',' << s.state.p << ',' << s.state.eps_p << ','
      << s.state.temperature
      << ','
      // a uniform field: its nonlocal average is the local driver, capped
      << std::min(1., s.state.damage) << ',' << s.state.w_p;
    return o.str();
  }

  std::string
  material_command_usage()
  {
    return "Usage: hybeam material CASE.prm --path PATH --rate R --to STRAIN [options]\n"
           "\n"
           "Drive one material point of the case's material along a strain path and\n"
           "write a CSV (time, strain, stress components, sigma_eq, p, eps_p, T, D, w_p).\n"
           "\n"
           "Options:\n"
           "  --path PATH          uniaxial-stress | uniaxial-strain | simple-shear |\n"
           "                       triaxiality=X  (sigma_m/sigma_eq = X held constant)\n"
           "  --rate R             strain rate of the controlled component, > 0 [1/s]\n"
           "  --to STRAIN          final strain (ln stretch along x, or shear gamma);\n"
           "                       negative compresses\n"
           "  --steps N            number of steps (default 1000)\n"
           "  --stress-state S     plane-stress | plane-strain | 3d (default 3d)\n"
           "  --output FILE.csv    write the CSV there (default: standard output)\n"
           "  --set s/e=value      override a case-file entry (repeatable)\n"
           "  --help               this text\n"
           "\n"
           "Example:\n"
           "  hybeam material cases/notched_beam/notched_beam.prm --path uniaxial-stress "
           "--rate 1000 --to 0.5 --output weldox.csv\n";
  }

  int
  run_material_command(const std::vector<std::string> &args)
  {
    return run_material_command(
      args,
      [](dealii::ParameterHandler &prm) {
        CaseSettings::declare_parameters(prm);
        Material::declare_parameters(prm);
      },
      std::cout);
  }

  int
  run_material_command(const std::vector<std::string>                        &args,
                       const std::function<void(dealii::ParameterHandler &)> &declare_parameters,
                       std::ostream                                          &out)
  {
    std::string              case_file, output, path_name, rate_text, to_text;
    std::vector<std::string> overrides;
    MaterialPath             path;

    for (unsigned int i = 0; i < args.size(); ++i)
      {
        std::string a = args[i], value;
        if (a == "--help" || a == "-h")
          {
            out << material_command_usage();
            return exit_ok;
          }
        if (a.rfind("--", 0) != 0)
          {
            HYBEAM_CHECK_INPUT(case_file.empty(), "hybeam material: more than one case file ('",
                               case_file, "' and '", a, "').\n", material_command_usage());
            case_file = a;
            continue;
          }
        const auto eq = a.find('=');
        if (eq != std::string::npos)
          {
            value = a.substr(eq + 1);
            a     = a.substr(0, eq);
          }
        else
          {
            HYBEAM_CHECK_INPUT(i + 1 < args.size(), "hybeam material: option ", a,
                               " needs a value.\n", material_command_usage());
            value = args[++i];
          }
        if (a == "--path")
          path_name = value;
        else if (a == "--rate")
          rate_text = value;
        else if (a == "--to")
          to_text = value;
        else if (a == "--steps")
          {
            const double n = parse_double(value, "--steps");
            HYBEAM_CHECK_INPUT(n >= 1. && n == std::floor(n) && n < 1e9,
                               "hybeam material: --steps = ", value,
                               " is not allowed: it must be a whole number >= 1.");
            path.n_steps = static_cast<unsigned int>(n);
          }
        else if (a == "--output")
          output = value;
        else if (a == "--stress-state")
          {
            if (value == "plane-stress" || value == "plane stress")
              path.stress_state = StressState::plane_stress;
            else if (value == "plane-strain" || value == "plane strain")
              path.stress_state = StressState::plane_strain;
            else if (value == "3d" || value == "3D")
              path.stress_state = StressState::three_dimensional;
            else
              throw InputError("hybeam material: --stress-state '" + value +
                               "' is not known; allowed: plane-stress, plane-strain, 3d.");
          }
        else if (a == "--set")
          overrides.push_back(value);
        else
          throw InputError("hybeam material: unknown option '" + a + "'.\n" +
                           material_command_usage());
      }

    HYBEAM_CHECK_INPUT(!case_file.empty(), "hybeam material: no case file given.\n",
                       material_command_usage());
    HYBEAM_CHECK_INPUT(!path_name.empty(), "hybeam material: --path is required.\n",
                       material_command_usage());
    HYBEAM_CHECK_INPUT(!rate_text.empty(), "hybeam material: --rate is required.\n",
                       material_command_usage());
    HYBEAM_CHECK_INPUT(!to_text.empty(), "hybeam material: --to is required.\n",
                       material_command_usage());
    parse_material_path_name(path_name, path);
    path.rate         = parse_double(rate_text, "--rate");
    path.final_strain = parse_double(to_text, "--to");

    dealii::ParameterHandler prm;
    declare_parameters(prm);
    prm::read_case_file(prm, case_file);
    prm::apply_overrides(prm, overrides);
    Material material;
    material.parse_parameters(prm);
    material.set_stress_state(path.stress_state);

    std::ofstream file;
    if (!output.empty())
      {
        file.open(output);
        HYBEAM_CHECK_INPUT(file.good(), "hybeam material: cannot write '", output, "'.");
      }
    std::ostream &csv = output.empty() ? out : file;
    csv << material_csv_header() << '\n';
    unsigned int n_rows = 0;
    drive_material_path(material, path, [&](const MaterialPathSample &s) {
      csv << material_csv_row(s) << '\n';
      ++n_rows;
    });
    csv.flush();
    HYBEAM_CHECK_INPUT(csv.good(), "hybeam material: writing '",
                       output.empty() ? std::string("standard output") : output, "' failed.");
    if (!output.empty())
      out << material.summary() << "wrote " << n_rows << " rows to " << output << '\n';
    return exit_ok;
  }
} // namespace hybeam
