#include <deal.II/base/parameter_handler.h>

#include <hybeam/core/exceptions.h>
#include <hybeam/core/geometry.h>
#include <hybeam/core/parameters.h>
#include <hybeam/coupling/case.h>
#include <hybeam/io/json.h>
#include <hybeam/studies/summary.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace hybeam
{
  namespace studies
  {
    Summary
    Summary::parse(const std::string &text, const std::string &where)
    {
      Summary s;
      s.document = std::make_shared<const nlohmann::json>(parse_json(text, where));
      return s;
    }

    Summary
    Summary::read(const std::string &file)
    {
      Summary s;
      s.document = std::make_shared<const nlohmann::json>(read_json_file(file));
      return s;
    }

    const nlohmann::json *
    Summary::find(const std::string &key) const
    {
      if (!document)
        return nullptr;
      const nlohmann::json *node  = document.get();
      std::size_t           begin = 0;
      while (node && begin <= key.size())
        {
          const std::size_t end  = std::min(key.find('/', begin), key.size());
          const std::string part = key.substr(begin, end - begin);
          if (node->is_object())
            {
              const auto it = node->find(part);
              node          = it == node->end() ? nullptr : &*it;
            }
          else if (node->is_array() && !part.empty() && part.size() < 10 &&
                   part.find_first_not_of("0123456789") == std::string::npos &&
                   std::stoul(part) < node->size())
            node = &(*node)[std::stoul(part)];
          else
            node = nullptr;
          begin = end + 1;
        }
      return node;
    }

    bool
    Summary::has(const std::string &key) const
    {
      return find(key) != nullptr;
    }

    double
    Summary::number(const std::string &key, const double fallback) const
    {
      const nlohmann::json *v = find(key);
      return (v && v->is_number()) ? v->get<double>() : fallback;
    }

    std::string
    Summary::text(const std::string &key, const std::string &fallback) const
    {
      const nlohmann::json *v = find(key);
      if (!v)
        return fallback;
      return v->is_string() ? v->get<std::string>() : v->dump();
    }

    std::optional<bool>
    Summary::boolean(const std::string &key) const
    {
      const nlohmann::json *v = find(key);
      if (v && v->is_boolean())
        return v->get<bool>();
      return {};
    }

    Criterion
    criterion_from_string(const std::string &name)
    {
      if (name == "through-crack")
        return Criterion::through_crack;
      if (name == "perforation")
        return Criterion::perforation;
      throw InputError("--criterion '" + name +
                       "' is not known; allowed: through-crack, perforation.");
    }

    std::string
    to_string(const Criterion c)
    {
      return c == Criterion::through_crack ? "through-crack" : "perforation";
    }

    std::string
    summary_key(const Criterion c)
    {
      return c == Criterion::through_crack ? "through_crack" : "perforation";
    }

    Outcome
    outcome_of(const Summary &summary, const Criterion criterion, const std::string &run_folder)
    {
      Outcome o;
      o.failure_mode    = summary.text("failure_mode");
      o.crack_length    = summary.number("crack_length");
      o.impact_finished = summary.boolean("impact/finished").value_or(false);
      o.impact_reason =
        summary.text("impact/reason",
                     "summary.json has no impact/finished (a build without the impact rule)");
      if (const auto v = summary.boolean(summary_key(criterion)))
        {
          o.fails = *v;
          return o;
        }

      // Interim rule on the FE erosion data of summary.json.
      o.interim = true;
      if (summary.text("mode", "fem") != "fem")
        {
          o.known        = false;
          o.failure_mode = "unknown (no classifier keys in summary.json)";
          return o;
        }
      dealii::ParameterHandler prm;
      declare_case_parameters(prm);
      const std::string used = (std::filesystem::path(run_folder) / "used_parameters.prm").string();
      prm::read_case_file(prm, used);
      Geometry geometry;
      geometry.parse_parameters(prm);
      prm.enter_subsection("fem");
      const double n_through = prm.get_integer("elements through thickness");
      prm.leave_subsection();
      prm.enter_subsection("striker");
      const double v0 = prm.get_double("velocity");
      prm.leave_subsection();

      const double H        = geometry.height();
      const double h        = H / std::max(1., n_through);
      const double n_eroded = summary.number("eroded_cells", 0.);
      bool         through  = false;
      double       covered  = 0.;
      if (n_eroded > 0)
        {
          const double x_c =
            0.5 * (summary.number("eroded_region/x_min") + summary.number("eroded_region/x_max"));
          double ligament = H;
          for (const auto &n : geometry.notches)
            if ((n.face == Notch::Face::bottom || n.face == Notch::Face::top) &&
                std::abs(x_c - n.position) < std::max(n.width, H))
              ligament = H - n.depth;
          // The mesh has a line at the notch root: the ligament holds about
          // ligament / h elements of equal height.
          const double n_lig = std::max(1., std::round(ligament / h));
          covered = summary.number("eroded_region/y_max") - summary.number("eroded_region/y_min") +
                    ligament / n_lig;
          covered = std::min(covered, ligament);
          through = covered >= 0.9 * ligament - 1e-12 * H;
        }
      const bool moves_down = summary.number("striker_velocity", 0.) < -1e-3 * v0;
      o.fails        = criterion == Criterion::through_crack ? through : (through && moves_down);
      o.crack_length = covered;
      o.failure_mode = n_eroded == 0 ? "none" : through ? "through crack" : "partial failure";
      return o;
    }
  } // namespace studies
} // namespace hybeam
