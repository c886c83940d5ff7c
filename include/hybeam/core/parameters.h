#pragma once

#include <deal.II/base/parameter_handler.h>

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

namespace hybeam
{
  /**
   * Helpers around deal.II's ParameterHandler shared by every component.
   *
   * Each component (material, geometry, striker, fem, sph, coupling, output,
   * ...) has a `declare_parameters(ParameterHandler &)` that enters its own
   * subsection and documents every entry with its SI unit, and a
   * `parse_parameters(ParameterHandler &)` that reads them back and runs the
   * checks that a pattern cannot express. Range checks that a pattern can
   * express are put in the pattern, so ParameterHandler rejects the value at
   * read time with the file, line, entry and allowed range.
   */
  namespace prm
  {
    using dealii::ParameterHandler;

    /// Declare a real entry in [min, max] with its unit appended to the doc.
    void
    declare_real(ParameterHandler  &prm,
                 const std::string &name,
                 const double       default_value,
                 const double       min_value,
                 const double       max_value,
                 const std::string &unit,
                 const std::string &doc);

    /// Declare a real entry that must be > 0 (checked when parsing).
    void
    declare_positive(ParameterHandler  &prm,
                     const std::string &name,
                     const double       default_value,
                     const std::string &unit,
                     const std::string &doc);

    /// Read a real entry that was declared with declare_positive and check it
    /// is strictly positive; @p path names it in the message
    /// (e.g. "geometry/span").
    double
    get_positive(const ParameterHandler &prm, const std::string &name, const std::string &path);

    /// Declare a selection entry; the allowed names are listed in the doc.
    void
    declare_selection(ParameterHandler               &prm,
                      const std::string              &name,
                      const std::string              &default_value,
                      const std::vector<std::string> &choices,
                      const std::string              &doc);

    /// Limits of case reading: no input may make it crash, hang or run out
    /// of memory.
    constexpr std::uintmax_t max_case_file_bytes = 1u << 20; ///< per file
    constexpr std::uintmax_t max_case_text_bytes = 4u << 20; ///< a case with its includes
    constexpr unsigned int   max_include_depth   = 8;        ///< nested includes
    constexpr unsigned int   max_json_depth      = 64;       ///< nested JSON levels

    /**
     * The one check of a value for an entry, wherever it comes from (a line
     * of a .prm file, a JSON member, --set): @p value must match the entry's
     * pattern (its @p pattern_description, as deal.II prints it), and a real
     * must be a finite decimal number that is not subnormal. Otherwise
     * InputError "<where>: <path> = <value> <what is wrong>; allowed: <the
     * allowed values in words>." (@p where: e.g. "line 7 of 'case.prm'").
     */
    void
    check_value(const std::string &where,
                const std::string &path,
                const std::string &value,
                const std::string &pattern_description);

    /**
     * The one reader of a real number outside the entries' patterns (the
     * numbers of a list entry, the numbers of command-line options): a
     * finite decimal number, not subnormal. Otherwise InputError "<what> =
     * '<text>' <what is wrong>; allowed: a finite decimal number ...".
     */
    double
    parse_number(const std::string &text, const std::string &what);

    /// A .prm case file with its `include` lines expanded: the text deal.II
    /// parses, the files read (the case file first) and where each line of
    /// the text comes from (file index, line number).
    struct CaseText
    {
      std::string                                        text;
      std::vector<std::string>                           files;
      std::vector<std::pair<unsigned int, unsigned int>> origin;
    };

    /**
     * Read a .prm case file with its includes: `include NAME` on a line of
     * its own reads the .prm file NAME (relative to the folder of the file
     * that includes it) in its place. Only regular files of at most
     * max_case_file_bytes are read (no pipes or devices), includes nest at
     * most max_include_depth deep, and a file that includes itself, directly
     * or through others, is refused. Each included text stands between two
     * marker comments naming the file, so the text is a complete record of
     * what was read (the run folder's original.prm).
     */
    CaseText
    read_case_text(const std::string &file_name);

    /**
     * Read a case file (.prm with its includes, or .json) into @p prm. Every
     * problem (missing, special or oversized file, include cycle, JSON
     * nested too deep or holding a list, unknown entry, value that does not
     * match its pattern) is turned into an InputError naming the file, the
     * line, the entry and the value.
     */
    void
    read_case_file(ParameterHandler &prm, const std::string &file_name);

    /**
     * Check every number in @p prm once more than its pattern does: an entry
     * with a real pattern must hold a finite, representable value that is
     * not subnormal (deal.II cannot convert those), an integer entry one in
     * range. Throws InputError naming the entry, the value and what is
     * allowed. Run after the case file and the overrides are read.
     */
    void
    check_numbers(const ParameterHandler &prm);

    /**
     * Apply command-line overrides "key=value" after the case file has been
     * read; the key names an entry as resolve_entry_path() says. Throws
     * InputError naming the override if the key names no entry (with the
     * closest entry paths), more than one, or the value is not allowed.
     */
    void
    apply_overrides(ParameterHandler &prm, const std::vector<std::string> &overrides);

    /// Every entry of @p prm as its path "section/sub/entry", in the order
    /// deal.II prints them.
    std::vector<std::string>
    entry_paths(const ParameterHandler &prm);

    /**
     * The one key rule of --set and --vary: a key names the entry whose full
     * path it is ("geometry/notch/depth"), or else the one entry whose path
     * ends in "/" + key (whole components: "notch/depth", "depth" if no other
     * entry is called so). Returns the full path; InputError starting with
     * @p what otherwise, naming the key and the closest full paths (no
     * entry) or every candidate (ambiguous).
     */
    std::string
    resolve_entry_path(const std::vector<std::string> &paths,
                       const std::string              &key,
                       const std::string              &what);

    /// "key=value" with the key resolved to its full path (resolve_entry_path;
    /// messages name the override as --set 'key=value').
    std::string
    resolve_override(const std::vector<std::string> &paths, const std::string &text);

    /// The @p n entry paths closest to @p key (edit distance to their last
    /// components, as many as the key has), closest first.
    std::vector<std::string>
    closest_entry_paths(const std::vector<std::string> &paths,
                        const std::string              &key,
                        unsigned int                    n);

    /// Split "a/b/c=value" into ({"a","b"}, "c", "value"); throws InputError
    /// if there is no '='.
    struct Override
    {
      std::vector<std::string> sections;
      std::string              entry;
      std::string              value;
    };
    Override
    parse_override(const std::string &text);

    /// Write every parameter with its documentation; the style follows the
    /// extension (.prm or .json).
    void
    print_parameters(const ParameterHandler &prm, const std::string &file_name);

    /**
     * Split a list "a, b; c, d; ..." into tuples of numbers (empty items are
     * skipped). Each tuple must have between @p min_size and @p max_size
     * finite numbers; otherwise InputError "<path>: '<item>' is not
     * <what>." or "<path>: '<x>' in '<item>' is not a number.".
     */
    std::vector<std::vector<double>>
    parse_number_tuples(const std::string &text,
                        const std::string &path,
                        unsigned int       min_size,
                        unsigned int       max_size,
                        const std::string &what);

    /// The message of a deal.II exception without its file/line banner.
    std::string
    exception_text(const std::exception &e);
  } // namespace prm
} // namespace hybeam
