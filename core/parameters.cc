#include <deal.II/base/exceptions.h>
#include <deal.II/base/utilities.h>

#include <hybeam/core/exceptions.h>
#include <hybeam/core/parameters.h>

#include <boost/property_tree/json_parser.hpp>
#include <boost/property_tree/ptree.hpp>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <memory>
#include <set>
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

      std::string
      trim(const std::string &s)
      {
        const auto b = s.find_first_not_of(" \t\r\n");
        if (b == std::string::npos)
          return {};
        const auto e = s.find_last_not_of(" \t\r\n");
        return s.substr(b, e - b + 1);
      }

      // A value as a message shows it: at most 80 characters.
      std::string
      shown(const std::string &value)
      {
        if (value.empty())
          return "'' (empty)";
        return value.size() <= 80 ? value : value.substr(0, 77) + "...";
      }

      enum class Form
      {
        ok,
        not_a_number,
        not_finite,
        too_large,
        subnormal
      };

      // Reads a decimal number ([+-]digits[.digits][(e|E)[+-]digits]),
      // without std::regex (which recurses per character).
      Form
      read_decimal(const std::string &text, double &x)
      {
        const std::string t = trim(text);
        std::size_t       i = 0;
        if (i < t.size() && (t[i] == '+' || t[i] == '-'))
          ++i;
        std::string word;
        for (std::size_t k = i; k < t.size(); ++k)
          word += static_cast<char>(std::tolower(static_cast<unsigned char>(t[k])));
        if (word.rfind("inf", 0) == 0 || word.rfind("nan", 0) == 0)
          return Form::not_finite;
        const auto digits = [&]() {
          const std::size_t start = i;
          while (i < t.size() && std::isdigit(static_cast<unsigned char>(t[i])))
            ++i;
          return i - start;
        };
        std::size_t mantissa = digits();
        if (i < t.size() && t[i] == '.')
          {
            ++i;
            mantissa += digits();
          }
        if (mantissa == 0)
          return Form::not_a_number;
        if (i < t.size() && (t[i] == 'e' || t[i] == 'E'))
          {
            ++i;
            if (i < t.size() && (t[i] == '+' || t[i] == '-'))
              ++i;
            if (digits() == 0)
              return Form::not_a_number;
          }
        if (i != t.size())
          return Form::not_a_number;
        errno = 0;
        x     = std::strtod(t.c_str(), nullptr);
        if (!std::isfinite(x))
          return Form::too_large;
        if (errno == ERANGE && std::abs(x) < 1.)
          return Form::subnormal; // also a nonzero number that rounds to 0
        if (x != 0. && std::abs(x) < std::numeric_limits<double>::min())
          return Form::subnormal;
        return Form::ok;
      }

      std::string
      number_text(const double x)
      {
        if (x >= dealii::Patterns::Double::max_double_value)
          return "1.8e308";
        if (x <= -dealii::Patterns::Double::max_double_value)
          return "-1.8e308";
        std::ostringstream s;
        s.precision(10);
        s << x;
        return s.str();
      }

      std::string
      bound_text(const std::string &b)
      {
        if (b == "MAX_DOUBLE")
          return "1.8e308";
        if (b == "-MAX_DOUBLE")
          return "-1.8e308";
        return b;
      }

      // The allowed values of a pattern (deal.II's description) in words.
      std::string
      allowed_text(const std::string &description)
      {
        const auto range = [&](const std::string &head, const std::string &kind) {
          // "[<head> LOW...HIGH (inclusive)]"
          const auto dots = description.find("...");
          if (description.rfind(head, 0) != 0 || dots == std::string::npos)
            return std::string();
          const std::string low = trim(description.substr(head.size(), dots - head.size()));
          const auto        end = description.find(' ', dots);
          const std::string high =
            trim(description.substr(dots + 3, end == std::string::npos ? end : end - dots - 3));
          if (low == "-MAX_DOUBLE" && high == "MAX_DOUBLE")
            return "a finite " + kind;
          if (high == "MAX_DOUBLE")
            return "a " + kind + " of at least " + bound_text(low) + " (up to 1.8e308)";
          return "a " + kind + " from " + bound_text(low) + " to " + bound_text(high);
        };
        if (description.rfind("[Double", 0) == 0)
          {
            const std::string r = range("[Double ", "number");
            return r.empty() ? "a finite number" : r;
          }
        if (description.rfind("[Integer", 0) == 0)
          {
            const std::string r = range("[Integer range ", "whole number");
            return r.empty() ? "a whole number" : r;
          }
        if (description.rfind("[Selection ", 0) == 0)
          {
            std::string choices = trim(description.substr(11, description.size() - 12));
            std::replace(choices.begin(), choices.end(), '|', ',');
            std::string out;
            for (const char c : choices)
              out += c == ',' ? std::string(", ") : std::string(1, c);
            return "one of " + out;
          }
        if (description == "[Bool]")
          return "true or false";
        return description;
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
    check_value(const std::string &where,
                const std::string &path,
                const std::string &value,
                const std::string &pattern_description)
    {
      const auto fail = [&](const std::string &what) {
        throw InputError((where.empty() ? "" : where + ": ") + path + " = " + shown(value) + " " +
                         what + "; allowed: " + allowed_text(pattern_description) + ".");
      };
      const std::unique_ptr<dealii::Patterns::PatternBase> pattern =
        dealii::Patterns::pattern_factory(pattern_description);
      const bool matches = pattern && pattern->match(value);
      if (pattern_description.rfind("[Double", 0) == 0)
        {
          double x = 0.;
          switch (read_decimal(value, x))
            {
              case Form::not_a_number:
                fail("is not a number");
                break;
              case Form::not_finite:
                fail("is not a finite number");
                break;
              case Form::too_large:
                fail("is beyond the largest number (1.8e308)");
                break;
              case Form::subnormal:
                fail("is a subnormal number (below " +
                     number_text(std::numeric_limits<double>::min()) +
                     " in magnitude), which this entry cannot take; use 0 or a larger magnitude");
                break;
              case Form::ok:
                if (!matches)
                  fail("is out of range");
                break;
            }
          return;
        }
      if (pattern_description.rfind("[Integer", 0) == 0)
        {
          const std::string t = trim(value);
          std::size_t       i = (!t.empty() && (t[0] == '+' || t[0] == '-')) ? 1 : 0;
          const bool whole = i < t.size() && std::all_of(t.begin() + i, t.end(), [](const char c) {
                               return std::isdigit(static_cast<unsigned char>(c));
                             });
          if (!whole)
            fail("is not a whole number");
          if (!matches)
            fail("is out of range");
          return;
        }
      if (!matches)
        fail("is not allowed");
    }

    double
    parse_number(const std::string &text, const std::string &what)
    {
      double x = 0.;
      switch (read_decimal(text, x))
        {
          case Form::ok:
            return x;
          case Form::not_a_number:
            throw InputError(what + " = '" +
                             (text.size() <= 80 ? text : text.substr(0, 77) + "...") + "'" +
                             " is not a number; allowed: a finite decimal number.");
          case Form::not_finite:
          case Form::too_large:
            throw InputError(what + " = '" +
                             (text.size() <= 80 ? text : text.substr(0, 77) + "...") + "'" +
                             " is not a finite number; allowed: a finite decimal number "
                             "(at most 1.8e308 in magnitude).");
          case Form::subnormal:
            break;
        }
      throw InputError(what + " = '" + (text.size() <= 80 ? text : text.substr(0, 77) + "...") +
                       "'" + " is a subnormal number (below " +
                       number_text(std::numeric_limits<double>::min()) +
                       " in magnitude); allowed: 0 or a larger magnitude.");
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
        HYBEAM_CHECK_INPUT(!ec || ec == std::errc::no_such_file_or_directory, "cannot read the ",
                           what, " '", name, "': ", ec.message(), ".");
        HYBEAM_CHECK_INPUT(fs::exists(st), "cannot read the ", what, " '", name,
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
        std::error_code ec;
        stack.push_back(fs::weakly_canonical(file, ec));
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
            const fs::path canonical = fs::weakly_canonical(path, ec);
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
            HYBEAM_CHECK_INPUT(out.text.size() + included.size() <= max_case_text_bytes, where,
                               ": the case with its includes would be more than ",
                               max_case_text_bytes, " bytes; allowed: at most ",
                               max_case_text_bytes, " bytes in all (each file at most ",
                               max_case_file_bytes, ").");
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

      // The declared structure of @p prm: every entry's path with its
      // pattern description, and every subsection's path.
      struct Declared
      {
        std::map<std::string, std::string> patterns;
        std::set<std::string>              sections;
        std::vector<std::string>           paths;
      };

      void
      collect_declared(const boost::property_tree::ptree &t, const std::string &path, Declared &d)
      {
        for (const auto &[key, child] : t)
          {
            const std::string name    = path.empty() ? key : path + "/" + key;
            const auto        pattern = child.get_optional<std::string>("pattern_description");
            if (pattern && child.get_optional<std::string>("value"))
              {
                d.patterns[name] = *pattern;
                d.paths.push_back(name);
              }
            else
              {
                d.sections.insert(name);
                collect_declared(child, name, d);
              }
          }
      }

      Declared
      declared(const ParameterHandler &prm)
      {
        std::ostringstream out;
        prm.print_parameters(out, ParameterHandler::OutputStyle::JSON);
        boost::property_tree::ptree tree;
        std::istringstream          in(out.str());
        boost::property_tree::read_json(in, tree);
        Declared d;
        collect_declared(tree, "", d);
        return d;
      }

      // Checks every "set NAME = VALUE" of an expanded .prm text whose
      // entry is declared, before deal.II reads it, so that a bad value is
      // named with its full path, file and line. Lines deal.II reads
      // otherwise (continued lines, unknown subsections) are left to it.
      void
      check_prm_values(const CaseText &t, const Declared &d)
      {
        std::istringstream       lines(t.text);
        std::string              line;
        std::vector<std::string> sections;
        bool                     continued = false;
        for (unsigned int n = 0; std::getline(lines, line); ++n)
          {
            const bool was_continued = continued;
            const auto last          = line.find_last_not_of(" \t\r");
            continued                = last != std::string::npos && line[last] == '\\';
            if (was_continued || continued)
              continue;
            const std::string body = trim(line.substr(0, line.find('#')));
            if (body.rfind("subsection ", 0) == 0)
              sections.push_back(trim(body.substr(11)));
            else if (body == "end")
              {
                if (sections.empty())
                  return;
                sections.pop_back();
              }
            else if (body.rfind("set ", 0) == 0 && body.find('=') != std::string::npos)
              {
                const auto  eq   = body.find('=');
                std::string path = trim(body.substr(4, eq - 4));
                for (auto s = sections.rbegin(); s != sections.rend(); ++s)
                  path = *s + "/" + path;
                const auto p = d.patterns.find(path);
                if (p == d.patterns.end() || n >= t.origin.size())
                  continue;
                const auto &[file, number] = t.origin[n];
                check_value("line " + std::to_string(number) + " of '" + t.files[file] + "'", path,
                            trim(body.substr(eq + 1)), p->second);
              }
          }
      }

      // A JSON value as the case reader keeps it: objects with their
      // members in order, numbers as written.
      struct JsonValue
      {
        enum class Kind
        {
          object,
          array,
          string,
          number,
          boolean,
          null
        } kind = Kind::null;
        std::string                                    text;
        std::vector<std::pair<std::string, JsonValue>> members;
      };

      std::string
      kind_text(const JsonValue &v)
      {
        switch (v.kind)
          {
            case JsonValue::Kind::object:
              return "an object";
            case JsonValue::Kind::array:
              return "a list";
            case JsonValue::Kind::string:
              return "the string '" + shown(v.text) + "'";
            case JsonValue::Kind::number:
              return "the number " + shown(v.text);
            case JsonValue::Kind::boolean:
              return "the value " + v.text;
            case JsonValue::Kind::null:
              return "null";
          }
        return "?";
      }

      // nlohmann's event parser (no recursion, however deep the text):
      // builds the JsonValue tree, refuses a member given twice and more
      // than max_json_depth levels, and says where a syntax error is.
      class JsonCaseReader : public nlohmann::json_sax<nlohmann::json>
      {
      public:
        explicit JsonCaseReader(const std::string &file)
          : file(file)
        {}

        JsonValue root;

        bool
        null() override
        {
          return add(JsonValue::Kind::null, "null");
        }
        bool
        boolean(bool v) override
        {
          return add(JsonValue::Kind::boolean, v ? "true" : "false");
        }
        bool
        number_integer(number_integer_t v) override
        {
          return add(JsonValue::Kind::number, std::to_string(v));
        }
        bool
        number_unsigned(number_unsigned_t v) override
        {
          return add(JsonValue::Kind::number, std::to_string(v));
        }
        bool
        number_float(number_float_t, const string_t &literal) override
        {
          return add(JsonValue::Kind::number, literal);
        }
        bool
        string(string_t &v) override
        {
          return add(JsonValue::Kind::string, v);
        }
        bool
        binary(binary_t &) override
        {
          return add(JsonValue::Kind::null, "null");
        }
        bool
        start_object(std::size_t) override
        {
          open(JsonValue::Kind::object);
          return true;
        }
        bool
        key(string_t &k) override
        {
          HYBEAM_CHECK_INPUT(keys.back().insert(k).second, "in case file '", file, "': '", here(k),
                             "' is given twice; allowed: each subsection and entry once.");
          pending = k;
          return true;
        }
        bool
        end_object() override
        {
          close();
          return true;
        }
        bool
        start_array(std::size_t) override
        {
          open(JsonValue::Kind::array);
          return true;
        }
        bool
        end_array() override
        {
          close();
          return true;
        }
        bool
        parse_error(std::size_t, const std::string &, const nlohmann::detail::exception &e) override
        {
          std::string what = e.what();
          if (const auto colon = what.find("] "); colon != std::string::npos)
            what = what.substr(colon + 2);
          throw InputError("in case file '" + file + "': not valid JSON" +
                           (path.empty() ? std::string() : " (in '" + here(pending) + "')") + ": " +
                           what);
        }

      private:
        std::string                        file;
        std::vector<JsonValue *>           stack;
        std::vector<std::set<std::string>> keys;
        std::vector<std::string>           path;
        std::string                        pending;

        std::string
        here(const std::string &k) const
        {
          std::string out;
          for (const auto &p : path)
            out += p + "/";
          return out + k;
        }

        JsonValue *
        insert(JsonValue &&v)
        {
          if (stack.empty())
            {
              root = std::move(v);
              return &root;
            }
          JsonValue &parent = *stack.back();
          parent.members.emplace_back(parent.kind == JsonValue::Kind::object ? pending : "",
                                      std::move(v));
          return &parent.members.back().second;
        }

        bool
        add(const JsonValue::Kind kind, const std::string &text)
        {
          JsonValue v;
          v.kind = kind;
          v.text = text;
          insert(std::move(v));
          return true;
        }

        void
        open(const JsonValue::Kind kind)
        {
          HYBEAM_CHECK_INPUT(stack.size() < max_json_depth, "in case file '", file,
                             "': the JSON nests more than ", max_json_depth,
                             " levels deep; allowed: at most ", max_json_depth, ".");
          const bool in_object = !stack.empty() && stack.back()->kind == JsonValue::Kind::object;
          JsonValue  v;
          v.kind           = kind;
          JsonValue *added = insert(std::move(v));
          if (!stack.empty())
            path.push_back(in_object ? pending : "[]");
          stack.push_back(added);
          keys.emplace_back();
        }

        void
        close()
        {
          stack.pop_back();
          keys.pop_back();
          if (!path.empty())
            path.pop_back();
        }
      };

      // Sets one entry; @p where names the source in a message.
      void
      set_value(ParameterHandler &prm, const Override &o, const std::string &where)
      {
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
            throw InputError(where + ": " + exception_text(e));
          }
        for (unsigned int i = 0; i < o.sections.size(); ++i)
          prm.leave_subsection();
      }

      // Checks the members of the JSON object @p v (the subsection @p path)
      // against the declared entries, and collects what to set.
      void
      collect_json(const JsonValue                &v,
                   const std::vector<std::string> &sections,
                   const Declared                 &d,
                   const std::string              &file,
                   std::vector<Override>          &out)
      {
        const std::string where = "in case file '" + file + "'";
        std::string       prefix;
        for (const auto &s : sections)
          prefix += s + "/";
        for (const auto &[key, child] : v.members)
          {
            const std::string path = prefix + key;
            if (d.sections.count(path) > 0)
              {
                HYBEAM_CHECK_INPUT(child.kind == JsonValue::Kind::object, where, ": '", path,
                                   "' is a subsection, but its value is ", kind_text(child),
                                   "; allowed: an object of its entries, e.g. {\"", path,
                                   "\": {...}}.");
                std::vector<std::string> inner = sections;
                inner.push_back(key);
                collect_json(child, inner, d, file, out);
                continue;
              }
            const auto p = d.patterns.find(path);
            HYBEAM_CHECK_INPUT(
              p != d.patterns.end(), where, ": there is no case parameter '", path,
              "'; the closest are ",
              [&]() {
                std::string c;
                for (const auto &x : closest_entry_paths(d.paths, path, 3))
                  c += (c.empty() ? "" : ", ") + x;
                return c;
              }(),
              " (hybeam --print-parameters FILE.json lists them all).");
            const JsonValue *value = &child;
            // deal.II's own form (what --print-parameters writes): an
            // object with the value under "value".
            if (child.kind == JsonValue::Kind::object)
              for (const auto &[k, c] : child.members)
                if (k == "value")
                  value = &c;
            const std::string allowed = allowed_text(p->second);
            HYBEAM_CHECK_INPUT(value->kind != JsonValue::Kind::array, where, ": '", path,
                               "' is a list; allowed: ", allowed, " (a string or a number).");
            HYBEAM_CHECK_INPUT(value->kind != JsonValue::Kind::object, where, ": '", path,
                               "' is an entry, but its value is an object",
                               value == &child ? "" : " under \"value\"", "; allowed: ", allowed,
                               " (a string or a number).");
            HYBEAM_CHECK_INPUT(value->kind != JsonValue::Kind::null, where, ": '", path,
                               "' is null; allowed: ", allowed, ".");
            check_value(where, path, value->text, p->second);
            out.push_back({sections, key, value->text});
          }
      }

      void
      read_json_case(ParameterHandler &prm, const std::string &file_name)
      {
        const std::string  text  = read_regular_file(file_name, "case file");
        const unsigned int depth = json_depth(text);
        HYBEAM_CHECK_INPUT(depth <= max_json_depth, "in case file '", file_name,
                           "': the JSON nests ", depth, " levels deep; allowed: at most ",
                           max_json_depth, ".");
        JsonCaseReader reader(file_name);
        nlohmann::json::sax_parse(text, &reader);
        const JsonValue &root = reader.root;
        HYBEAM_CHECK_INPUT(root.kind == JsonValue::Kind::object, "in case file '", file_name,
                           "': the top level is ", kind_text(root),
                           "; allowed: an object of subsections and entries, e.g. "
                           "{\"mode\": \"fem\", \"geometry\": {\"span\": 0.2}}.");
        std::vector<Override> assignments;
        collect_json(root, {}, declared(prm), file_name, assignments);
        for (const auto &a : assignments)
          set_value(prm, a, "in case file '" + file_name + "'");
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
      if (ends_with(file_name, ".json"))
        {
          read_json_case(prm, file_name);
          return;
        }
      const CaseText t = read_case_text(file_name);
      check_prm_values(t, declared(prm));
      try
        {
          std::istringstream in(t.text);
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

    void
    check_numbers(const ParameterHandler &prm)
    {
      // Every value deal.II holds; for the numbers, check_value's rules
      // (what the case file and the overrides were checked with as read).
      std::ostringstream out;
      prm.print_parameters(out, ParameterHandler::OutputStyle::JSON);
      boost::property_tree::ptree tree;
      std::istringstream          in(out.str());
      boost::property_tree::read_json(in, tree);
      Declared d;
      collect_declared(tree, "", d);
      for (const auto &[path, pattern] : d.patterns)
        {
          if (pattern.rfind("[Double", 0) != 0 && pattern.rfind("[Integer", 0) != 0)
            continue;
          const auto value = tree.get_optional<std::string>(
            boost::property_tree::ptree::path_type(path + "/value", '/'));
          if (value && !value->empty())
            check_value("", path, *value, pattern);
        }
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
      const Declared                 d     = declared(prm);
      for (const auto &text : overrides)
        {
          const std::string resolved = resolve_override(paths, text);
          const Override    o        = parse_override(resolved);
          const std::string path     = resolved.substr(0, resolved.find('='));
          if (const auto p = d.patterns.find(path); p != d.patterns.end())
            check_value("--set '" + text + "'", path, o.value, p->second);
          set_value(prm, o, "--set '" + text + "'");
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
            v.push_back(parse_number(x, path + " (in '" + item + "')"));
          out.push_back(v);
        }
      return out;
    }
  } // namespace prm
} // namespace hybeam
