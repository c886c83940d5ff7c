#include <hybeam/core/exceptions.h>
#include <hybeam/core/parameters.h>

#include "arguments.h"

#include <cmath>
#include <cstdlib>

namespace hybeam
{
  namespace app
  {
    Arguments::Arguments(const std::vector<std::string> &args,
                         const std::vector<OptionSpec>  &specs,
                         const std::string              &command)
      : command(command)
    {
      for (std::size_t i = 0; i < args.size(); ++i)
        {
          const std::string &a = args[i];
          if (a.size() > 1 && a[0] == '-' && !(a.size() > 1 && std::isdigit(a[1])))
            {
              std::string name = a;
              std::string value;
              bool        inline_value = false;
              if (const auto eq = a.find('='); a.rfind("--", 0) == 0 && eq != std::string::npos)
                {
                  name         = a.substr(0, eq);
                  value        = a.substr(eq + 1);
                  inline_value = true;
                }
              const OptionSpec *spec = nullptr;
              for (const auto &s : specs)
                if (s.name == name)
                  spec = &s;
              std::string allowed;
              for (const auto &s : specs)
                allowed += (allowed.empty() ? "" : ", ") + s.name;
              HYBEAM_CHECK_INPUT(spec != nullptr, command, ": unknown option '", a,
                                 "'; allowed: ", allowed.empty() ? "none" : allowed, ". See ",
                                 command, " --help.");
              if (spec->has_value && !inline_value)
                {
                  HYBEAM_CHECK_INPUT(i + 1 < args.size(), command, ": option ", name,
                                     " needs a value.");
                  value = args[++i];
                }
              HYBEAM_CHECK_INPUT(spec->has_value || !inline_value, command, ": option ", name,
                                 " takes no value.");
              HYBEAM_CHECK_INPUT(spec->repeatable || !has(name), command, ": option ", name,
                                 " is given twice.");
              options.emplace_back(name, value);
            }
          else
            positionals.push_back(a);
        }
    }

    bool
    Arguments::has(const std::string &option) const
    {
      for (const auto &o : options)
        if (o.first == option)
          return true;
      return false;
    }

    std::string
    Arguments::value(const std::string &option, const std::string &fallback) const
    {
      for (const auto &o : options)
        if (o.first == option)
          return o.second;
      return fallback;
    }

    std::vector<std::string>
    Arguments::values(const std::string &option) const
    {
      std::vector<std::string> v;
      for (const auto &o : options)
        if (o.first == option)
          v.push_back(o.second);
      return v;
    }

    double
    Arguments::number(const std::string &option, const double fallback) const
    {
      if (!has(option))
        return fallback;
      return prm::parse_number(value(option), command + ": option " + option);
    }
  } // namespace app
} // namespace hybeam
