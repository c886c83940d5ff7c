#include <deal.II/base/exceptions.h>
#include <deal.II/base/utilities.h>

#include <hybeam/core/exceptions.h>
#include <hybeam/core/parameters.h>

#include <boost/property_tree/json_parser.hpp>
#include <boost/property_tree/ptree.hpp>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>

namespace hybeam
{
  namespace prm
  {
    namespace
    {
      std::string
      with_unit(const std::string &doc, const std::string &unit)
      {
        if (unit.empty())
          return doc;
        return doc + " [" + unit + "]";
      }

      bool
      ends_with(const std::string &s, const std::string &suffix)
      {
        return s.size() >= suffix.size() &&
               s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
      }

      std::string
      join(const std::vector<std::string> &parts, const std::string &sep)
      {
        std::string out;
        for (unsigned int i = 0; i < parts.size(); ++i)
          out += (i > 0 ? sep : "") + parts[i];
        return out;
      }

      // deal.II exception texts come with a trailing newline and sometimes
      // leading blanks; make them one tidy paragraph.
      std::string
      tidy(const std::string &s)
      {
        // Collapse the line breaks and indentation into single blanks.
        std::string out;
        bool        blank = false;
        for (const char c : s)
          {
            if (c == '\n' || c == ' ' || c == '\t')
              blank = !out.empty();
            else
              {
                if (blank)
                  out += ' ';
                out += c;
                blank = false;
              }
          }
        return out;
      }
    } // namespace

    void
    declare_real(ParameterHandler  &prm,
                 const std::string &name,
                 const double       default_value,
                 const double       min_value,
                 const double       max_value,
                 const std::string &unit,
                 const std::string &doc)
    {
      std::ostringstream def;
      def.precision(12);
      def << default_value;
      prm.declare_entry(name, def.str(), dealii::Patterns::Double(min_value, max_value),
                        with_unit(doc, unit));
    }

    void
    declare_positive(ParameterHandler  &prm,
                     const std::string &name,
                     const double       default_value,
                     const std::string &unit,
                     const std::string &doc)
    {
      declare_real(prm, name, default_value, 0., dealii::Patterns::Double::max_double_value, unit,
                   doc + " Must be > 0.");
    }

    double
    get_positive(const ParameterHandler &prm, const std::string &name, const std::string &path)
    {
      const double value = prm.get_double(name);
      HYBEAM_CHECK_INPUT(value > 0. && std::isfinite(value), path, " = ", value,
                         " is not allowed: it must be a finite number > 0.");
      return value;
    }

    void
    declare_selection(ParameterHandler               &prm,
                      const std::string              &name,
                      const std::string              &default_value,
                      const std::vector<std::string> &choices,
                      const std::string              &doc)
    {
      prm.declare_entry(name, default_value, dealii::Patterns::Selection(join(choices, "|")),
                        doc + " Choices: " + join(choices, ", ") + ".");
    }

    std::string
    exception_text(const std::exception &e)
    {
      if (const auto *d = dynamic_cast<const dealii::ExceptionBase *>(&e))
        {
          std::ostringstream s;
          d->print_info(s);
          return tidy(s.str());
        }
      return tidy(e.what());
    }

    namespace
    {
      namespace fs = std::filesystem;

      std::string
      file_kind(const fs::file_status &st)
      {
        switch (st.type())
          {
            case fs::file_type::directory:
              return "folder";
            case fs::file_type::fifo:
              return "named pipe";
            case fs::file_type::character:
              return "character device";
            case fs::file_type::block:
              return "block device";
            case fs::file_type::socket:
              return "socket";
            default:
              return "special file";
          }
      }

      // The whole text of a regular file of at most max_case_file_bytes:
      // no folder, pipe, device or socket, which could hang or never end.
      std::string
      read_regular_file(const std::string &name, const std::string &what)
      {
        std::error_code ec;
        const auto      st = fs::status(name, ec);
        HYBEAM_CHECK_INPUT(!ec && fs::exists(st), "cannot read the ", what, " '", name,
                           "': it does not exist.");
        HYBEAM_CHECK_INPUT(fs::is_regular_file(st), "the ", what, " '", name,
                           "' is not a regular file (it is a ", file_kind(st),
                           "); allowed: a regular file.");
        const auto size = fs::file_size(name, ec);
        HYBEAM_CHECK_INPUT(!ec && size <= max_case_file_bytes, "the ", what, " '", name, "' has ",
                           size, " bytes; allowed: at most ", max_case_file_bytes, ".");
        std::ifstream in(name, std::ios::binary);
        HYBEAM_CHECK_INPUT(in.good(), "cannot read the ", what, " '", name,
                           "': ", std::strerror(errno), ".");
        std::string text(size, '\0');
        in.read(text.data(), static_cast<std::streamsize>(size));
        HYBEAM_CHECK_INPUT(in.gcount() == static_cast<std::streamsize>(size), "cannot read the ",
                           what, " '", name, "' (it changed while being read).");
        return text;
      }

      // The file name of an `include` line ("include NAME", comment and
      // blanks around it removed), or empty if the line is no include.
      std::string
      include_target(const std::string &line)
      {
        const std::string body  = line.substr(0, line.find('#'));
        const auto        first = body.find_first_not_of(" \t");
        if (first == std::string::npos || body.compare(first, 7, "include") != 0)
          return {};
        const auto after = first + 7;
        if (after >= body.size() || (body[after] != ' ' && body[after] != '\t'))
          return {};
        const auto b = body.find_first_not_of(" \t", after);
        const auto e = body.find_last_not_of(" \t\r");
        return b == std::string::npos ? std::string() : body.substr(b, e - b + 1);
      }

      // Appends @p text, read from @p file, to @p out with its includes
      // expanded, each between two marker comments; @p stack: the files
      // that include it.
      void
      expand_includes(const fs::path        &file,
                      const std::string     &text,
                      std::vector<fs::path> &stack,
                      CaseText              &out)
      {
        stack.push_back(fs::weakly_canonical(file));
        const unsigned int index = out.files.size();
        out.files.push_back(file.string());
        std::istringstream lines(text);
        std::string        line;
        for (unsigned int n = 1; std::getline(lines, line); ++n)
          {
            const std::string target = include_target(line);
            if (target.empty())
              {
                out.text += line + "\n";
                out.origin.emplace_back(index, n);
                continue;
              }
            const fs::path path =
              fs::path(target).is_absolute() ? fs::path(target) : file.parent_path() / target;
            const std::string where =
              "line " + std::to_string(n) + " of '" + file.string() + "': include '" + target + "'";
            HYBEAM_CHECK_INPUT(path.extension() == ".prm", where,
                               ": only .prm case files can be included.");
            HYBEAM_CHECK_INPUT(stack.size() < max_include_depth, where, ": includes nest ",
                               stack.size() + 1, " deep; allowed: at most ", max_include_depth,
                               ".");
            std::error_code ec;
            const fs::path  canonical = fs::weakly_canonical(path, ec);
            for (const auto &f : stack)
              HYBEAM_CHECK_INPUT(
                ec || canonical != f, where, ": '", path.string(),
                "' includes itself (a file may not include one that includes it).");
            std::string included;
            try
              {
                included = read_regular_file(path.string(), "included file");
              }
            catch (const InputError &e)
              {
                throw InputError(where + ": " + e.what());
              }
            out.text += "# >>> include '" + target + "' (" + canonical.string() + ")\n";
            out.origin.emplace_back(index, n);
            expand_includes(path, included, stack, out);
            out.text += "# <<< end of include '" + target + "'\n";
            out.origin.emplace_back(index, n);
          }
        stack.pop_back();
      }

      // deal.II names the line of the expanded text ("Line <12> of file
      // <case>"): name the file and line it came from instead, in the same
      // form.
      std::string
      locate(const std::string &message, const CaseText &t)
      {
        const std::string tag = "Line <";
        const auto        a   = message.find(tag);
        const auto        b   = a == std::string::npos ? a : message.find("> of file <case>", a);
        if (b == std::string::npos)
          return message;
        const unsigned long n = std::strtoul(message.c_str() + a + tag.size(), nullptr, 10);
        if (n == 0 || n > t.origin.size())
          return message;
        const auto &[file, line] = t.origin[n - 1];
        return message.substr(0, a) + "Line <" + std::to_string(line) + "> of file <" +
               t.files[file] + ">" + message.substr(b + std::string("> of file <case>").size());
      }

      // Nesting depth of a JSON text (brackets outside strings), without
      // recursion: deal.II's JSON reader recurses once per level.
      unsigned int
      json_depth(const std::string &text)
      {
        unsigned int depth = 0, deepest = 0;
        bool         in_string = false, escaped = false;
        for (const char c : text)
          {
            if (in_string)
              {
                if (escaped)
                  escaped = false;
                else if (c == '\\')
                  escaped = true;
                else if (c == '"')
                  in_string = false;
                continue;
              }
            if (c == '"')
              in_string = true;
            else if (c == '{' || c == '[')
              deepest = std::max(deepest, ++depth);
            else if ((c == '}' || c == ']') && depth > 0)
              --depth;
          }
        return deepest;
      }

      // A JSON case is an object of objects and strings (or numbers and
      // booleans, which deal.II reads as text): no lists anywhere.
      void
      check_json_shape(const boost::property_tree::ptree &t,
                       const std::string                 &path,
                       const std::string                 &file)
      {
        for (const auto &[key, child] : t)
          {
            HYBEAM_CHECK_INPUT(!key.empty(), "in case file '", file, "': ",
                               path.empty() ? std::string("the top level") : "'" + path + "'",
                               " is a list; allowed: an object of subsections and entries, each "
                               "entry's value a string or a number.");
            check_json_shape(child, path.empty() ? key : path + "/" + key, file);
          }
      }
    } // namespace

    CaseText
    read_case_text(const std::string &file_name)
    {
      CaseText              t;
      std::vector<fs::path> stack;
      expand_includes(fs::path(file_name), read_regular_file(file_name, "case file"), stack, t);
      return t;
    }

    void
    read_case_file(ParameterHandler &prm, const std::string &file_name)
    {
      const bool json = ends_with(file_name, ".json");
      CaseText   t;
      if (json)
        {
          t.text = read_regular_file(file_name, "case file");
          t.files.push_back(file_name);
          const unsigned int depth = json_depth(t.text);
          HYBEAM_CHECK_INPUT(depth <= max_json_depth, "in case file '", file_name,
                             "': the JSON nests ", depth, " levels deep; allowed: at most ",
                             max_json_depth, ".");
          boost::property_tree::ptree tree;
          try
            {
              std::istringstream in(t.text);
              boost::property_tree::read_json(in, tree);
            }
          catch (const std::exception &e)
            {
              throw InputError("in case file '" + file_name + "': not valid JSON: " + e.what());
            }
          check_json_shape(tree, "", file_name);
        }
      else
        t = read_case_text(file_name);
      try
        {
          std::istringstream in(t.text);
          if (json)
            prm.parse_input_from_json(in, /*skip_undefined=*/false);
          else
            prm.parse_input(in, "case", "", /*skip_undefined=*/false);
        }
      catch (const InputError &)
        {
          throw;
        }
      catch (const std::exception &e)
        {
          // The cursor may be left inside a subsection after a failed parse.
          throw InputError("in case file '" + file_name + "': " + locate(exception_text(e), t));
        }
    }

    namespace
    {
      // Every entry of @p t (deal.II's JSON output: entries are the nodes
      // with a "value" and a "pattern_description").
      void
      check_numbers_below(const boost::property_tree::ptree &t, const std::string &path)
      {
        for (const auto &[key, child] : t)
          {
            const std::string name    = path.empty() ? key : path + "/" + key;
            const auto        value   = child.get_optional<std::string>("value");
            const auto        pattern = child.get_optional<std::string>("pattern_description");
            if (!value || !pattern)
              {
                check_numbers_below(child, name);
                continue;
              }
            const bool is_double = pattern->rfind("[Double", 0) == 0;
            const bool is_int    = pattern->rfind("[Integer", 0) == 0;
            if ((!is_double && !is_int) || value->empty())
              continue;
            errno     = 0;
            char *end = nullptr;
            if (is_double)
              {
                const double x = std::strtod(value->c_str(), &end);
                HYBEAM_CHECK_INPUT(std::isfinite(x) && !(errno == ERANGE && std::abs(x) > 1.), name,
                                   " = ", *value, " is not a finite number; allowed: ", *pattern,
                                   ".");
                HYBEAM_CHECK_INPUT(
                  x == 0. || std::abs(x) >= std::numeric_limits<double>::min(), name, " = ", *value,
                  " is a subnormal number (below ", std::numeric_limits<double>::min(),
                  " in magnitude), which this entry cannot take; allowed: 0 or a magnitude of at "
                  "least ",
                  std::numeric_limits<double>::min(), ", within ", *pattern, ".");
              }
            else
              {
                std::strtoll(value->c_str(), &end, 10);
                HYBEAM_CHECK_INPUT(errno != ERANGE, name, " = ", *value,
                                   " is out of range; allowed: ", *pattern, ".");
              }
          }
      }
    } // namespace

    void
    check_numbers(const ParameterHandler &prm)
    {
      std::ostringstream out;
      prm.print_parameters(out, ParameterHandler::OutputStyle::JSON);
      boost::property_tree::ptree tree;
      std::istringstream          in(out.str());
      boost::property_tree::read_json(in, tree);
      check_numbers_below(tree, "");
    }

    Override
    parse_override(const std::string &text)
    {
      const auto eq = text.find('=');
      HYBEAM_CHECK_INPUT(eq != std::string::npos && eq > 0, "--set '", text,
                         "' is not of the form section/entry=value.");
      Override    o;
      std::string path  = text.substr(0, eq);
      o.value           = text.substr(eq + 1);
      std::size_t start = 0;
      while (true)
        {
          const auto slash = path.find('/', start);
          if (slash == std::string::npos)
            {
              o.entry = path.substr(start);
              break;
            }
          o.sections.push_back(path.substr(start, slash - start));
          start = slash + 1;
        }
      HYBEAM_CHECK_INPUT(!o.entry.empty(), "--set '", text, "' names no entry after the last '/'.");
      return o;
    }

    std::vector<std::string>
    entry_paths(const ParameterHandler &prm)
    {
      std::ostringstream text;
      prm.print_parameters(text, ParameterHandler::OutputStyle::ShortPRM);
      std::vector<std::string> paths, sections;
      std::istringstream       in(text.str());
      std::string              line;
      while (std::getline(in, line))
        {
          const auto first = line.find_first_not_of(" \t");
          if (first == std::string::npos)
            continue;
          line = line.substr(first);
          if (line.rfind("subsection ", 0) == 0)
            sections.push_back(line.substr(11));
          else if (line == "end")
            {
              if (!sections.empty())
                sections.pop_back();
            }
          else if (line.rfind("set ", 0) == 0)
            {
              std::string name = line.substr(4, line.find('=') - 4);
              while (!name.empty() && name.back() == ' ')
                name.pop_back();
              std::string path;
              for (const auto &s : sections)
                path += s + "/";
              paths.push_back(path + name);
            }
        }
      return paths;
    }

    namespace
    {
      // Edit distance (insertions, deletions, substitutions) between a and b.
      std::size_t
      edit_distance(const std::string &a, const std::string &b)
      {
        std::vector<std::size_t> row(b.size() + 1);
        for (std::size_t j = 0; j <= b.size(); ++j)
          row[j] = j;
        for (std::size_t i = 1; i <= a.size(); ++i)
          {
            std::size_t diagonal = row[0];
            row[0]               = i;
            for (std::size_t j = 1; j <= b.size(); ++j)
              {
                const std::size_t above = row[j];
                row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (a[i - 1] != b[j - 1])});
                diagonal = above;
              }
          }
        return row[b.size()];
      }

      // The last @p n '/'-separated components of @p path (all if fewer).
      std::string
      last_components(const std::string &path, const std::size_t n)
      {
        std::size_t start = path.size();
        for (std::size_t k = 0; k < n; ++k)
          {
            const auto slash = start == 0 ? std::string::npos : path.rfind('/', start - 1);
            if (slash == std::string::npos)
              return path;
            start = slash;
          }
        return path.substr(start + 1);
      }
    } // namespace

    std::vector<std::string>
    closest_entry_paths(const std::vector<std::string> &paths,
                        const std::string              &key,
                        const unsigned int              n)
    {
      const std::size_t components = std::count(key.begin(), key.end(), '/') + 1;
      std::vector<std::pair<std::size_t, std::string>> scored;
      for (const auto &p : paths)
        scored.emplace_back(std::min(edit_distance(key, last_components(p, components)),
                                     edit_distance(key, p)),
                            p);
      std::stable_sort(scored.begin(), scored.end(),
                       [](const auto &a, const auto &b) { return a.first < b.first; });
      std::vector<std::string> out;
      for (unsigned int i = 0; i < scored.size() && i < n; ++i)
        out.push_back(scored[i].second);
      return out;
    }

    std::string
    resolve_entry_path(const std::vector<std::string> &paths,
                       const std::string              &key,
                       const std::string              &what)
    {
      std::vector<std::string> matches;
      for (const auto &p : paths)
        {
          if (p == key)
            return p;
          if (p.size() > key.size() && p.compare(p.size() - key.size(), key.size(), key) == 0 &&
              p[p.size() - key.size() - 1] == '/')
            matches.push_back(p);
        }
      HYBEAM_CHECK_INPUT(!matches.empty(), what, ": there is no case parameter '", key,
                         "'; the closest are ", join(closest_entry_paths(paths, key, 3), ", "),
                         ". Give an entry's full path section/subsection/entry or a unique "
                         "ending of it (hybeam --print-parameters FILE.prm lists them all).");
      HYBEAM_CHECK_INPUT(matches.size() == 1, what, ": '", key, "' is ambiguous; it may be ",
                         join(matches, ", "), ". Give more of the path.");
      return matches[0];
    }

    std::string
    resolve_override(const std::vector<std::string> &paths, const std::string &text)
    {
      const Override    o   = parse_override(text);
      const std::string key = text.substr(0, text.find('=')); // parse_override checked the form
      return resolve_entry_path(paths, key, "--set '" + text + "'") + "=" + o.value;
    }

    void
    apply_overrides(ParameterHandler &prm, const std::vector<std::string> &overrides)
    {
      const std::vector<std::string> paths = entry_paths(prm);
      for (const auto &text : overrides)
        {
          const Override o = parse_override(resolve_override(paths, text));
          for (const auto &s : o.sections)
            prm.enter_subsection(s);
          try
            {
              prm.set(o.entry, o.value);
            }
          catch (const std::exception &e)
            {
              for (unsigned int i = 0; i < o.sections.size(); ++i)
                prm.leave_subsection();
              throw InputError("--set '" + text + "': " + exception_text(e));
            }
          for (unsigned int i = 0; i < o.sections.size(); ++i)
            prm.leave_subsection();
        }
    }

    void
    print_parameters(const ParameterHandler &prm, const std::string &file_name)
    {
      const auto    style = ends_with(file_name, ".json") ? ParameterHandler::OutputStyle::JSON :
                                                            ParameterHandler::OutputStyle::PRM;
      std::ofstream out(file_name);
      HYBEAM_CHECK_INPUT(out.good(), "cannot write '", file_name, "': ", std::strerror(errno), ".");
      prm.print_parameters(out, style);
      out.flush();
      HYBEAM_CHECK_INPUT(out.good(), "writing '", file_name, "' failed (disk full?).");
    }

    std::vector<std::vector<double>>
    parse_number_tuples(const std::string &text,
                        const std::string &path,
                        const unsigned int min_size,
                        const unsigned int max_size,
                        const std::string &what)
    {
      std::vector<std::vector<double>> out;
      for (const auto &item : dealii::Utilities::split_string_list(text, ';'))
        {
          if (item.empty())
            continue;
          const auto parts = dealii::Utilities::split_string_list(item, ',');
          HYBEAM_CHECK_INPUT(parts.size() >= min_size && parts.size() <= max_size, path, ": '",
                             item, "' is not ", what, ".");
          std::vector<double> v;
          for (const auto &x : parts)
            {
              char *end = nullptr;
              v.push_back(std::strtod(x.c_str(), &end));
              HYBEAM_CHECK_INPUT(!x.empty() && end && *end == '\0' && std::isfinite(v.back()), path,
                                 ": '", x, "' in '", item, "' is not a number.");
            }
          out.push_back(v);
        }
      return out;
    }
  } // namespace prm
} // namespace hybeam
