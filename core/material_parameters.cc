// Parameters of the material (subsection "material"): named models,
// presets (the files data/materials/*.prm, embedded at build time), range
// checks and write-back of the resolved values. Formulas:
// docs/theory_material.md.

#include "material_data.h"

#include <hybeam/core/exceptions.h>
#include <hybeam/core/parameters.h>

#include <cmath>
#include <cstdlib>
#include <map>
#include <sstream>
#include <utility>
#include <vector>

namespace hybeam
{
  namespace material
  {
    /// The preset files (name, text), generated from data/materials/*.prm
    /// at build time (data/materials/embed.cmake).
    const std::vector<std::pair<const char *, const char *>> &
    preset_files();
  } // namespace material

  std::string
  to_string(const EquationOfState e)
  {
    switch (e)
      {
        case EquationOfState::linear:
          return "linear";
        case EquationOfState::mie_gruneisen:
          return "mie-gruneisen";
      }
    return "?";
  }

  std::string
  to_string(const StrengthModel s)
  {
    switch (s)
      {
        case StrengthModel::elastic:
          return "elastic";
        case StrengthModel::linear_hardening:
          return "linear hardening";
        case StrengthModel::power_law:
          return "power law";
        case StrengthModel::johnson_cook:
          return "johnson-cook";
        case StrengthModel::cowper_symonds:
          return "cowper-symonds";
      }
    return "?";
  }

  std::string
  to_string(const DamageModel d)
  {
    switch (d)
      {
        case DamageModel::none:
          return "none";
        case DamageModel::johnson_cook:
          return "johnson-cook";
        case DamageModel::critical_plastic_strain:
          return "critical plastic strain";
        case DamageModel::cockcroft_latham:
          return "cockcroft-latham";
        case DamageModel::max_principal_stress:
          return "max principal stress";
        case DamageModel::max_principal_strain:
          return "max principal strain";
      }
    return "?";
  }

  namespace
  {
    using Data             = Material::Data;
    constexpr double unset = Data::unset;

    const char *from_preset = "from preset";


    // ------------------------------------------------------------ entries

    enum class Check
    {
      positive,    // > 0
      nonnegative, // >= 0
      finite,      // any finite number
      fraction,    // [0, 1]
      poisson,     // [0, 0.5)
      exponent     // (0, 1]
    };

    struct Entry
    {
      const char *section; ///< subsection below "material" ("" = none)
      const char *name;
      const char *unit; ///< "" for dimensionless
      const char *doc;
      Check       check;
      double Data::*field;
      double        builtin; ///< value for preset = none; NaN: none (or derived)
    };

    // The order is the order of declaration and of resolution (density,
    // E and nu come before the derived default of C0; the reference
    // temperature before the initial temperature).
    const std::vector<Entry> &
    entries()
    {
      static const std::vector<Entry> list = {
        {"", "density", "kg/m^3", "Reference density rho0.", Check::positive, &Data::rho0, 7850.},
        {"", "Young's modulus", "Pa", "Young's modulus E.", Check::positive, &Data::E, 210e9},
        {"", "Poisson's ratio", "", "Poisson's ratio nu, 0 <= nu < 0.5.", Check::poisson, &Data::nu,
         0.3},

        {"mie-gruneisen", "bulk sound speed C0", "m/s",
         "C0 of the Hugoniot U_s = C0 + S u_p; a0 = rho0 C0^2. Empty with preset = none: "
         "sqrt(K/rho0), so that the EOS starts with the bulk modulus of E and nu.",
         Check::positive, &Data::mg_C0, unset},
        {"mie-gruneisen", "Hugoniot slope S", "", "S of the Hugoniot U_s = C0 + S u_p.",
         Check::nonnegative, &Data::mg_S, unset},
        {"mie-gruneisen", "Gruneisen gamma", "", "Grueneisen coefficient Gamma.",
         Check::nonnegative, &Data::mg_gamma, unset},

        {"hardening", "yield stress A", "Pa",
         "A in sigma_s = A + B eps_p^n (initial yield stress sigma0; static part of "
         "every plastic strength model).",
         Check::nonnegative, &Data::A, 300e6},
        {"hardening", "hardening modulus B", "Pa",
         "B in sigma_s = A + B eps_p^n (H of linear hardening).", Check::nonnegative, &Data::B, 0.},
        {"hardening", "hardening exponent n", "",
         "n in sigma_s = A + B eps_p^n, 0 < n <= 1 (linear hardening uses n = 1).", Check::exponent,
         &Data::n, 1.},

        {"johnson-cook", "strain rate constant C", "",
         "C in (1 + C ln eps_dot*), eps_dot* = max(eps_dot_p/eps_dot0, 1).", Check::nonnegative,
         &Data::C, 0.},
        {"johnson-cook", "reference strain rate", "1/s",
         "eps_dot0 of the Johnson-Cook strength and damage rate terms.", Check::positive,
         &Data::eps_dot0, 1.},
        {"johnson-cook", "thermal softening exponent m", "",
         "m in (1 - T*^m), T* = (T - T_r)/(T_m - T_r) clipped to [0, 1].", Check::positive,
         &Data::m, 1.},

        {"cowper-symonds", "D", "1/s", "D in 1 + (eps_dot_p/D)^(1/q).", Check::positive,
         &Data::cs_D, 40.4},
        {"cowper-symonds", "q", "", "q in 1 + (eps_dot_p/D)^(1/q).", Check::positive, &Data::cs_q,
         5.},

        {"thermal", "reference temperature", "K", "T_r (room temperature of the Johnson-Cook fit).",
         Check::positive, &Data::T_ref, 293.15},
        {"thermal", "melting temperature", "K", "T_m, must be > T_r.", Check::positive,
         &Data::T_melt, 1800.},
        {"thermal", "initial temperature", "K",
         "Temperature of a fresh material point. Empty: the reference temperature.",
         Check::positive, &Data::T_init, unset},
        {"thermal", "specific heat", "J/(kg K)",
         "c_p in the adiabatic heating chi sigma_eq d eps_p/(rho c_p).", Check::positive,
         &Data::c_p, 460.},
        {"thermal", "Taylor-Quinney coefficient", "",
         "chi, fraction of plastic work turned into heat, 0 <= chi <= 1 (0: isothermal).",
         Check::fraction, &Data::chi, 0.9},

        {"damage", "D1", "",
         "Johnson-Cook damage: eps_f = [D1 + D2 exp(D3 sigma*)][1 + D4 ln eps_dot*][1 + D5 T*].",
         Check::finite, &Data::D1, unset},
        {"damage", "D2", "", "Johnson-Cook damage D2.", Check::finite, &Data::D2, unset},
        {"damage", "D3", "",
         "Johnson-Cook damage D3 (multiplies the triaxiality sigma_m/sigma_eq).", Check::finite,
         &Data::D3, unset},
        {"damage", "D4", "", "Johnson-Cook damage D4 (rate term).", Check::finite, &Data::D4,
         unset},
        {"damage", "D5", "", "Johnson-Cook damage D5 (temperature term).", Check::finite, &Data::D5,
         unset},
        {"damage", "minimum failure strain", "",
         "Floor of the Johnson-Cook eps_f (a fit may go negative at high triaxiality).",
         Check::positive, &Data::eps_f_min, 0.01},
        {"damage", "critical plastic strain", "",
         "eps_crit of damage model = critical plastic strain: D = eps_p/eps_crit.", Check::positive,
         &Data::eps_crit, unset},
        {"damage", "Cockcroft-Latham critical work", "J/m^3",
         "W_c of damage model = cockcroft-latham: D = int max(sigma_1, 0) d eps_p / W_c.",
         Check::positive, &Data::W_c, unset},
        {"damage", "critical principal stress", "Pa",
         "sigma_crit of damage model = max principal stress: D = max(sigma_1)/sigma_crit.",
         Check::positive, &Data::sigma_crit, unset},
        {"damage", "critical principal strain", "",
         "eps_crit of damage model = max principal strain: D = max(eps_1)/eps_crit "
         "(eps is the integrated, Jaumann-rotated rate of deformation).",
         Check::positive, &Data::strain_crit, unset},
        {"damage", "nonlocal length", "m",
         "Radius l of the nonlocal average of the damage driver over the reference configuration "
         "(weight (1 - r^2/l^2)^2, the same l for particles and quadrature points; "
         "docs/theory_material.md §6): the damage that breaks springs and erodes elements is "
         "that average, so failure does not shrink into one particle spacing or one element. "
         "Resolve it with at least two particle spacings or element lengths. 0: the local "
         "indicator (failure then moves with the resolution).",
         Check::nonnegative, &Data::nonlocal_length, 1e-3},
      };
      return list;
    }

    std::string
    path_of(const Entry &e)
    {
      return std::string("material/") + (e.section[0] ? std::string(e.section) + "/" : "") + e.name;
    }

    std::string
    key_of(const Entry &e)
    {
      return (e.section[0] ? std::string(e.section) + "/" : "") + e.name;
    }

    struct Preset
    {
      StrengthModel                               strength;
      DamageModel                                 damage;
      std::vector<std::pair<std::string, double>> values; ///< key_of(entry) -> value
    };

    // --------------------------------------------------------- selections

    const std::vector<std::pair<std::string, StrengthModel>> strength_names = {
      {"elastic", StrengthModel::elastic},
      {"linear hardening", StrengthModel::linear_hardening},
      {"power law", StrengthModel::power_law},
      {"johnson-cook", StrengthModel::johnson_cook},
      {"cowper-symonds", StrengthModel::cowper_symonds}};

    const std::vector<std::pair<std::string, DamageModel>> damage_names = {
      {"none", DamageModel::none},
      {"johnson-cook", DamageModel::johnson_cook},
      {"critical plastic strain", DamageModel::critical_plastic_strain},
      {"cockcroft-latham", DamageModel::cockcroft_latham},
      {"max principal stress", DamageModel::max_principal_stress},
      {"max principal strain", DamageModel::max_principal_strain}};

    template <typename T>
    std::vector<std::string>
    names_of(const std::vector<std::pair<std::string, T>> &list, const bool with_preset)
    {
      std::vector<std::string> out;
      if (with_preset)
        out.push_back(from_preset);
      for (const auto &p : list)
        out.push_back(p.first);
      return out;
    }

    template <typename T>
    T
    lookup(const std::vector<std::pair<std::string, T>> &list,
           const std::string                            &value,
           const std::string                            &path)
    {
      std::string allowed;
      for (const auto &p : list)
        {
          if (p.first == value)
            return p.second;
          allowed += (allowed.empty() ? "" : ", ") + p.first;
        }
      throw InputError(path + " = '" + value + "' is not known; allowed: " + from_preset + ", " +
                       allowed + ".");
    }

    // ------------------------------------------------------------ presets

    std::string
    trim(const std::string &t)
    {
      const auto b = t.find_first_not_of(" \t\r");
      if (b == std::string::npos)
        return "";
      return t.substr(b, t.find_last_not_of(" \t\r") - b + 1);
    }

    /// A preset file (data/materials/NAME.prm, embedded at build time): the
    /// `set` lines below `subsection material`, in ParameterHandler syntax.
    /// Its errors are the repository's, not the user's: checked once by
    /// AssertThrow, and by the tests (every preset parses).
    Preset
    parse_preset(const std::string &name, const std::string &text)
    {
      Preset                   p{StrengthModel::elastic, DamageModel::none, {}};
      std::istringstream       in(text);
      std::string              line;
      std::vector<std::string> path; // subsections, "material" first
      const auto               fail = [&](const std::string &why) {
        return dealii::ExcMessage("data/materials/" + name + ".prm: " + why + ": '" + line + "'");
      };
      while (std::getline(in, line))
        {
          const std::string t = trim(line.substr(0, line.find('#')));
          if (t.empty())
            continue;
          if (t.rfind("subsection ", 0) == 0)
            path.push_back(trim(t.substr(11)));
          else if (t == "end")
            {
              AssertThrow(!path.empty(), fail("end without subsection"));
              path.pop_back();
            }
          else
            {
              const auto eq = t.find('=');
              AssertThrow(t.rfind("set ", 0) == 0 && eq != std::string::npos,
                          fail("not a set, subsection or end line"));
              AssertThrow(!path.empty() && path[0] == "material", fail("outside material"));
              std::string key;
              for (unsigned int i = 1; i < path.size(); ++i)
                key += path[i] + "/";
              key += trim(t.substr(4, eq - 4));
              const std::string value = trim(t.substr(eq + 1));
              if (key == "strength model")
                p.strength = lookup(strength_names, value, "preset " + name + " strength model");
              else if (key == "damage model")
                p.damage = lookup(damage_names, value, "preset " + name + " damage model");
              else
                {
                  bool known = false;
                  for (const Entry &e : entries())
                    known = known || key_of(e) == key;
                  AssertThrow(known, fail("unknown entry"));
                  p.values.emplace_back(key, std::stod(value));
                }
            }
        }
      AssertThrow(path.empty(), fail("subsection without end"));
      return p;
    }

    /// The presets by name: "none" (the built-in constants) and the files.
    const std::map<std::string, Preset> &
    presets()
    {
      static const std::map<std::string, Preset> list = [] {
        std::map<std::string, Preset> m;
        m["none"] = {StrengthModel::elastic, DamageModel::none, {}};
        for (const auto &[name, text] : material::preset_files())
          m[name] = parse_preset(name, text);
        return m;
      }();
      return list;
    }

    /// "none" and the preset files' names, in the order of data/materials/embed.cmake.
    std::vector<std::string>
    preset_names()
    {
      std::vector<std::string> names = {"none"};
      for (const auto &file : material::preset_files())
        names.push_back(file.first);
      return names;
    }

    std::string
    format(const double v)
    {
      std::ostringstream s;
      s.precision(12);
      s << v;
      return s.str();
    }

    std::string
    unit_suffix(const Entry &e)
    {
      return e.unit[0] ? std::string(" [") + e.unit + "]" : std::string();
    }

    double
    parse_number(const std::string &text, const Entry &e)
    {
      const char  *begin = text.c_str();
      char        *end   = nullptr;
      const double v     = std::strtod(begin, &end);
      while (end && (*end == ' ' || *end == '\t'))
        ++end;
      HYBEAM_CHECK_INPUT(end != begin && *end == '\0' && std::isfinite(v), path_of(e), " = '", text,
                         "' is not allowed: it must be a finite number", unit_suffix(e),
                         ", or empty for the preset's value.");
      return v;
    }

    void
    check_range(const double v, const Entry &e)
    {
      const char *rule = nullptr;
      bool        ok   = std::isfinite(v);
      switch (e.check)
        {
          case Check::positive:
            ok   = ok && v > 0.;
            rule = "> 0";
            break;
          case Check::nonnegative:
            ok   = ok && v >= 0.;
            rule = ">= 0";
            break;
          case Check::finite:
            rule = "a finite number";
            break;
          case Check::fraction:
            ok   = ok && v >= 0. && v <= 1.;
            rule = ">= 0 and <= 1";
            break;
          case Check::poisson:
            ok   = ok && v >= 0. && v < 0.5;
            rule = ">= 0 and < 0.5";
            break;
          case Check::exponent:
            ok   = ok && v > 0. && v <= 1.;
            rule = "> 0 and <= 1";
            break;
        }
      HYBEAM_CHECK_INPUT(ok, path_of(e), " = ", v, " is not allowed: it must be ", rule,
                         unit_suffix(e), ".");
    }

    void
    enter(dealii::ParameterHandler &prm, const Entry &e)
    {
      if (e.section[0])
        prm.enter_subsection(e.section);
    }

    void
    leave(dealii::ParameterHandler &prm, const Entry &e)
    {
      if (e.section[0])
        prm.leave_subsection();
    }

    // Which constants a model combination needs (only those without a
    // built-in value can be missing).
    bool
    needed(const Data &d, const std::string &key)
    {
      const bool mg = d.eos == EquationOfState::mie_gruneisen;
      if (key == "mie-gruneisen/Hugoniot slope S" || key == "mie-gruneisen/Gruneisen gamma")
        return mg;
      if (key.rfind("damage/D", 0) == 0 && key.size() == 9)
        return d.damage == DamageModel::johnson_cook;
      if (key == "damage/critical plastic strain")
        return d.damage == DamageModel::critical_plastic_strain;
      if (key == "damage/Cockcroft-Latham critical work")
        return d.damage == DamageModel::cockcroft_latham;
      if (key == "damage/critical principal stress")
        return d.damage == DamageModel::max_principal_stress;
      if (key == "damage/critical principal strain")
        return d.damage == DamageModel::max_principal_strain;
      return false;
    }

    std::string
    model_of(const std::string &key)
    {
      if (key.rfind("mie-gruneisen/", 0) == 0)
        return "equation of state = mie-gruneisen";
      if (key.rfind("damage/D", 0) == 0 && key.size() == 9)
        return "damage model = johnson-cook";
      if (key == "damage/critical plastic strain")
        return "damage model = critical plastic strain";
      if (key == "damage/Cockcroft-Latham critical work")
        return "damage model = cockcroft-latham";
      if (key == "damage/critical principal stress")
        return "damage model = max principal stress";
      return "damage model = max principal strain";
    }
  } // namespace

  void
  Material::declare_parameters(dealii::ParameterHandler &prm)
  {
    prm.enter_subsection("material");
    {
      prm::declare_selection(
        prm, "preset", "none", preset_names(),
        "Named parameter set: the file data/materials/NAME.prm (its source and values; "
        "copy its block into a case to change them), embedded in the program. Every "
        "numeric entry left empty takes the preset's value; none = the built-in elastic "
        "steel (E = 210 GPa, nu = 0.3, rho0 = 7850 kg/m^3).");
      prm::declare_selection(prm, "equation of state", "linear", {"linear", "mie-gruneisen"},
                             "Pressure: linear p = K (rho/rho0 - 1), K = E/(3(1 - 2 nu)); or "
                             "Mie-Grueneisen with C0, S, Gamma (subsection mie-gruneisen).");
      prm::declare_selection(prm, "strength model", from_preset, names_of(strength_names, true),
                             "Deviatoric response, J2 with radial return: elastic; linear "
                             "hardening A + B eps_p; power law A + B eps_p^n; johnson-cook "
                             "(A + B eps_p^n)(1 + C ln eps_dot*)(1 - T*^m); cowper-symonds "
                             "(A + B eps_p^n)(1 + (eps_dot_p/D)^(1/q)). 'from preset': the "
                             "preset's model (elastic for preset = none).");
      prm::declare_selection(prm, "damage model", from_preset, names_of(damage_names, true),
                             "Damage indicator D in [0, 1] (the stress is not degraded; SPH "
                             "springs and FE erosion use D): none; johnson-cook; critical "
                             "plastic strain; cockcroft-latham; max principal stress; max "
                             "principal strain. 'from preset': the preset's model (none for "
                             "preset = none).");
      prm.declare_entry("fast update", "true", dealii::Patterns::Bool(),
                        "true: the fast path of the material update (eps_p^n, T*^m, ln rate "
                        "continued by short series from the solver memory; plane-stress points "
                        "four at a time in SIMD lanes); false: the reference path (the "
                        "closed-form law with libm). The two agree to round-off "
                        "(docs/theory_material.md §10). A build with HYBEAM_MATERIAL_FAST=OFF "
                        "has only the reference path and ignores this entry.");

      std::string current;
      for (const Entry &e : entries())
        {
          if (e.section != current)
            {
              if (!current.empty())
                prm.leave_subsection();
              current = e.section;
              if (!current.empty())
                prm.enter_subsection(current);
            }
          std::string doc = std::string(e.doc) + " Empty: the preset's value";
          if (std::isfinite(e.builtin))
            doc += " (preset = none: " + format(e.builtin) + ")";
          doc += ".";
          if (e.unit[0])
            doc += std::string(" [") + e.unit + "]";
          prm.declare_entry(e.name, "", dealii::Patterns::Anything(), doc);
        }
      if (!current.empty())
        prm.leave_subsection();
    }
    prm.leave_subsection();
  }

  void
  Material::parse_parameters(dealii::ParameterHandler &prm)
  {
    auto d = std::make_shared<Data>();

    prm.enter_subsection("material");
    try
      {
        d->preset    = prm.get("preset");
        const auto p = presets().find(d->preset);
        if (p == presets().end())
          {
            std::string allowed;
            for (const std::string &name : preset_names())
              allowed += (allowed.empty() ? "" : ", ") + name;
            HYBEAM_CHECK_INPUT(false, "material/preset = '", d->preset,
                               "' is not known; allowed: ", allowed, ".");
          }
        const Preset &preset = p->second;

        const std::string eos = prm.get("equation of state");
        HYBEAM_CHECK_INPUT(eos == "linear" || eos == "mie-gruneisen",
                           "material/equation of state = '", eos,
                           "' is not known; allowed: linear, mie-gruneisen.");
        d->eos         = eos == "linear" ? EquationOfState::linear : EquationOfState::mie_gruneisen;
        d->fast_update = HYBEAM_MATERIAL_FAST != 0 && prm.get_bool("fast update");

        const std::string strength = prm.get("strength model");
        d->strength                = strength == from_preset ?
                                       preset.strength :
                                       lookup(strength_names, strength, "material/strength model");
        const std::string damage   = prm.get("damage model");
        d->damage                  = damage == from_preset ? preset.damage :
                                                             lookup(damage_names, damage, "material/damage model");

        // Resolve every numeric entry: user value, else preset, else
        // built-in (or derived), else unset.
        for (const Entry &e : entries())
          {
            enter(prm, e);
            const std::string text = prm.get(e.name);
            leave(prm, e);
            double            value = unset;
            const std::string key   = key_of(e);
            if (text.find_first_not_of(" \t") != std::string::npos)
              value = parse_number(text, e);
            else
              {
                for (const auto &kv : preset.values)
                  if (kv.first == key)
                    value = kv.second;
                if (!std::isfinite(value))
                  {
                    if (key == "mie-gruneisen/bulk sound speed C0")
                      value = std::sqrt(d->E / (3. * (1. - 2. * d->nu)) / d->rho0);
                    else if (key == "thermal/initial temperature")
                      value = d->T_ref;
                    else
                      value = e.builtin;
                  }
              }
            if (std::isfinite(value))
              check_range(value, e);
            else
              HYBEAM_CHECK_INPUT(!needed(*d, key), path_of(e), " is empty and preset = ", d->preset,
                                 " has no value for it, but ", model_of(key),
                                 " needs it: set it in the case file", unit_suffix(e), ".");
            (*d).*(e.field) = value;
          }

        HYBEAM_CHECK_INPUT(d->T_melt > d->T_ref,
                           "material/thermal/melting temperature = ", d->T_melt,
                           " K is not allowed: it must be > material/thermal/reference "
                           "temperature = ",
                           d->T_ref, " K.");
        d->finalize();

        // Write the resolved values back (used_parameters.prm shows numbers).
        prm.set("strength model", to_string(d->strength));
        prm.set("damage model", to_string(d->damage));
        for (const Entry &e : entries())
          {
            const double v = (*d).*(e.field);
            if (!std::isfinite(v))
              continue;
            enter(prm, e);
            prm.set(e.name, format(v));
            leave(prm, e);
          }
      }
    catch (...)
      {
        prm.leave_subsection();
        throw;
      }
    prm.leave_subsection();
    data = d;
  }

  std::string
  Material::summary() const
  {
    const Data        &d = *data;
    std::ostringstream s;
    s.precision(6);
    s << "material: preset " << d.preset << ", equation of state " << to_string(d.eos)
      << ", strength " << to_string(d.strength) << ", damage " << to_string(d.damage) << ", "
      << to_string(state_kind) << "\n";
    s << "  rho0 = " << d.rho0 << " kg/m^3, E = " << d.E << " Pa, nu = " << d.nu << ", G = " << d.G
      << " Pa, K = " << d.K << " Pa\n";
    if (d.eos == EquationOfState::mie_gruneisen)
      s << "  Mie-Gruneisen C0 = " << d.mg_C0 << " m/s, S = " << d.mg_S
        << ", Gamma = " << d.mg_gamma << "\n";
    if (d.strength != StrengthModel::elastic)
      {
        s << "  sigma_s = " << d.A << " + " << d.B << " eps_p";
        if (d.n != 1.)
          s << "^" << d.n;
        s << " Pa\n";
      }
    if (d.strength == StrengthModel::johnson_cook)
      s << "  Johnson-Cook C = " << d.C << ", eps_dot0 = " << d.eps_dot0 << " 1/s, m = " << d.m
        << "\n";
    if (d.strength == StrengthModel::cowper_symonds)
      s << "  Cowper-Symonds D = " << d.cs_D << " 1/s, q = " << d.cs_q << "\n";
    s << "  T_r = " << d.T_ref << " K, T_m = " << d.T_melt << " K, T_0 = " << d.T_init
      << " K, c_p = " << d.c_p << " J/(kg K), chi = " << d.chi << "\n";
    switch (d.damage)
      {
        case DamageModel::none:
          break;
        case DamageModel::johnson_cook:
          s << "  damage D1..D5 = " << d.D1 << ", " << d.D2 << ", " << d.D3 << ", " << d.D4 << ", "
            << d.D5 << ", eps_f >= " << d.eps_f_min << "\n";
          break;
        case DamageModel::critical_plastic_strain:
          s << "  damage eps_crit = " << d.eps_crit << "\n";
          break;
        case DamageModel::cockcroft_latham:
          s << "  damage W_c = " << d.W_c << " J/m^3\n";
          break;
        case DamageModel::max_principal_stress:
          s << "  damage sigma_crit = " << d.sigma_crit << " Pa\n";
          break;
        case DamageModel::max_principal_strain:
          s << "  damage eps_crit = " << d.strain_crit << "\n";
          break;
      }
    return s.str();
  }
} // namespace hybeam
