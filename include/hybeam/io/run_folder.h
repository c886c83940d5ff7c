#pragma once

#include <deal.II/base/parameter_handler.h>

#include <string>
#include <vector>

namespace hybeam
{
  /**
   * The folder a run writes into: <output>/<case name>/ with original.prm
   * (the input, verbatim), used_parameters.prm (every parameter, defaults
   * included), log.txt, and the results of later modules.
   *
   * A folder that already holds results of a run is refused unless
   * `overwrite` is set; then only the files HyBeam writes are removed,
   * nothing else.
   */
  class RunFolder
  {
  public:
    struct Options
    {
      std::string output_root = "output";
      bool        overwrite   = false;
      bool        restart     = false; ///< reuse the folder as it is
    };

    /// Names of the files and folders a run writes (what --overwrite removes).
    static const std::vector<std::string> &
    result_names();

    /// The case name: the case file name without folder and extension,
    /// unless the case sets run/name.
    static std::string
    case_name_from_file(const std::string &case_file);

    /**
     * Create (or, for restart, reopen) the folder. Only rank 0 touches the
     * file system; throws InputError if the folder cannot be created or
     * written, or holds results and neither overwrite nor restart is set.
     */
    RunFolder(const std::string &case_name, const Options &options, const bool is_root_rank = true);

    /// Create a run folder at exactly @p path (used by studies that lay out
    /// their own sub-folders).
    static RunFolder
    at_path(const std::string &path, const Options &options, bool is_root_rank = true);

    const std::string &
    path() const
    {
      return folder;
    }
    /// path()/name
    std::string
    file(const std::string &name) const;

    /// Copy the case file verbatim to original.prm (or original.json) and
    /// write every parameter to used_parameters.prm.
    void
    write_provenance(const std::string &case_file, const dealii::ParameterHandler &prm) const;

    /// Whether this run created the folder (it did not exist before).
    bool
    created() const
    {
      return created_folder;
    }

    /// Undo a run refused during its setup: remove the files and folders
    /// this process wrote there (and the folder if it created it), so the
    /// folder is as the run found it.
    void
    roll_back() const;

  private:
    RunFolder() = default;
    void
    prepare(const Options &options, bool is_root_rank);

    std::string folder;
    bool        created_folder = false;
  };

  /// Refuse a run/name that is not a plain folder name of printable
  /// characters (InputError naming the value, control characters shown as
  /// \xNN).
  void
  check_run_name(const std::string &name);

  /// Write @p content to @p file_name through a temporary file and a rename,
  /// so a crash never leaves a half-written file. Throws InputError on
  /// failure (disk full, unwritable folder).
  void
  write_file_atomically(const std::string &file_name, const std::string &content);
} // namespace hybeam
