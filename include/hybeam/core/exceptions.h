#pragma once

#include <sstream>
#include <stdexcept>
#include <string>

namespace hybeam
{
  /**
   * Exit codes of the `hybeam` command. They are part of the user interface:
   * scripts (and the ballistic-limit search) rely on them.
   */
  enum ExitCode : int
  {
    exit_ok              = 0,
    exit_internal_error  = 1, ///< a bug or an unexpected failure
    exit_bad_input       = 2, ///< the user can fix it: case file, option, folder
    exit_numerical_fault = 3, ///< the run became unphysical and was stopped
    exit_interrupted     = 4  ///< SIGINT/SIGTERM; a checkpoint was written
  };

  /**
   * Something the user can fix: a bad parameter, a missing or unreadable
   * file, an unwritable folder. The message names the file, the entry, the
   * value found and what is allowed. `hybeam` exits with exit_bad_input.
   */
  namespace internal
  {
    /// @p text with control characters (but line breaks and tabs, unless
    /// @p keep_line_breaks is false: a value quoted in a message) written
    /// as \xNN, so that text from a case file cannot move the cursor,
    /// change colours or clear the terminal when a message shows it.
    inline std::string
    printable(const std::string &text, const bool keep_line_breaks = true)
    {
      std::string out;
      out.reserve(text.size());
      for (const char c : text)
        {
          const auto u = static_cast<unsigned char>(c);
          if ((u < 0x20 && !(keep_line_breaks && (c == '\n' || c == '\t'))) || u == 0x7f)
            {
              const char *hex = "0123456789abcdef";
              out += "\\x";
              out += hex[u >> 4];
              out += hex[u & 15];
            }
          else
            out += c;
        }
      return out;
    }
  } // namespace internal

  class InputError : public std::runtime_error
  {
  public:
    explicit InputError(const std::string &what)
      : std::runtime_error(internal::printable(what))
    {}
    explicit InputError(const char *what)
      : InputError(std::string(what))
    {}
  };

  /**
   * The run became unphysical (NaN, collapsing time step, inverted element,
   * ...). The state before the fault has been written. Exit code 3.
   */
  class NumericalFault : public std::runtime_error
  {
  public:
    using std::runtime_error::runtime_error;
  };

  /**
   * The run was interrupted by a signal after writing a checkpoint.
   */
  class Interrupted : public std::runtime_error
  {
  public:
    using std::runtime_error::runtime_error;
  };

  namespace internal
  {
    template <typename... Args>
    std::string
    concat(const Args &...args)
    {
      std::ostringstream s;
      s.precision(10);
      (s << ... << args);
      return s.str();
    }
  } // namespace internal
} // namespace hybeam

/**
 * Throw an InputError unless @p cond holds. The remaining arguments are
 * streamed into the message, e.g.
 *   HYBEAM_CHECK_INPUT(depth < thickness, "geometry/notch/depth = ", depth,
 *                      " m is not less than geometry/thickness = ", thickness);
 */
#define HYBEAM_CHECK_INPUT(cond, ...)                                        \
  do                                                                         \
    {                                                                        \
      if (!(cond))                                                           \
        throw ::hybeam::InputError(::hybeam::internal::concat(__VA_ARGS__)); \
    }                                                                        \
  while (false)
