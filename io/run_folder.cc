#include <hybeam/core/exceptions.h>
#include <hybeam/core/parameters.h>
#include <hybeam/io/run_folder.h>
#include <hybeam/io/safe_file.h>

#include <algorithm>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include <fcntl.h>
#include <unistd.h>

namespace fs = std::filesystem;

namespace hybeam
{
  const std::vector<std::string> &
  RunFolder::result_names()
  {
    static const std::vector<std::string> names = {"original.prm",        "original.json",
                                                   "used_parameters.prm", "log.txt",
                                                   "solution.pvd",        "steps",
                                                   "history.h5",          "history.csv",
                                                   "summary.json",        "checkpoint",
                                                   "fem_history.csv"};
    return names;
  }

  std::string
  RunFolder::case_name_from_file(const std::string &case_file)
  {
    return fs::path(case_file).stem().string();
  }

  RunFolder::RunFolder(const std::string &case_name,
                       const Options     &options,
                       const bool         is_root_rank)
  {
    check_run_name(case_name);
    folder = (fs::path(options.output_root) / case_name).string();
    prepare(options, is_root_rank);
  }

  RunFolder
  RunFolder::at_path(const std::string &path, const Options &options, bool is_root_rank)
  {
    RunFolder r;
    r.folder = path;
    r.prepare(options, is_root_rank);
    return r;
  }

  void
  check_run_name(const std::string &name)
  {
    const std::string shown   = internal::printable(name, false);
    const bool        control = shown != name;
    HYBEAM_CHECK_INPUT(!control, "run/name = '", shown,
                       "' is not allowed: it holds a newline or another control character; "
                       "allowed: a plain folder name of printable characters (no '/').");
    HYBEAM_CHECK_INPUT(!name.empty() && name.find('/') == std::string::npos && name != "." &&
                         name != "..",
                       "run/name = '", name,
                       "' is not allowed: it must be a plain folder name (no '/').");
  }

  namespace
  {
    // Remove @p entries (relative to @p folder; folders end in '/'): the
    // files themselves (a link, not what it points to), then the folders
    // that are left empty, deepest first.
    void
    remove_entries(const fs::path &folder, const std::vector<std::string> &entries)
    {
      std::vector<fs::path> folders;
      std::error_code       ec;
      for (const auto &e : entries)
        {
          if (e.empty() || e.find("..") != std::string::npos || e.front() == '/')
            continue;
          if (e.back() == '/')
            {
              folders.push_back(folder / e.substr(0, e.size() - 1));
              continue;
            }
          const fs::path p = folder / e;
          const auto     t = fs::symlink_status(p, ec).type();
          if (t == fs::file_type::regular || t == fs::file_type::symlink)
            {
              fs::remove(p, ec);
              HYBEAM_CHECK_INPUT(!ec, "cannot remove '", p.string(), "': ", ec.message());
            }
        }
      std::sort(folders.begin(), folders.end(), [](const fs::path &x, const fs::path &y) {
        return x.string().size() > y.string().size();
      });
      for (const auto &f : folders)
        if (fs::symlink_status(f, ec).type() == fs::file_type::directory && fs::is_empty(f, ec))
          fs::remove(f, ec);
    }

    // The temporary files a killed run left beside the files of @p entries
    // (ENTRY.tmp.PID.N): removed when the folder is reused.
    void
    remove_stale_temporaries(const fs::path &folder, const std::vector<std::string> &entries)
    {
      const std::set<std::string> listed(entries.begin(), entries.end());
      std::error_code             ec;
      std::vector<fs::path>       stale;
      for (auto it = fs::recursive_directory_iterator(folder, ec);
           !ec && it != fs::recursive_directory_iterator(); it.increment(ec))
        {
          if (it->symlink_status(ec).type() != fs::file_type::regular)
            continue;
          const std::string rel = it->path().lexically_relative(folder).string();
          const auto        at  = rel.rfind(".tmp.");
          if (at == std::string::npos || listed.count(rel.substr(0, at)) == 0)
            continue;
          const std::string tail   = rel.substr(at + 5);
          const auto        dot    = tail.find('.');
          const auto        digits = [](const std::string &t) {
            return !t.empty() && t.find_first_not_of("0123456789") == std::string::npos;
          };
          if (dot != std::string::npos && digits(tail.substr(0, dot)) &&
              digits(tail.substr(dot + 1)))
            stale.push_back(it->path());
        }
      for (const auto &p : stale)
        fs::remove(p, ec);
    }

    // A run folder of a HyBeam without the manifest: the files it wrote, by
    // name (the top-level results; in steps/ and checkpoint/ only what has
    // HyBeam's names).
    std::vector<std::string>
    legacy_entries(const fs::path &folder)
    {
      std::vector<std::string> entries;
      std::error_code          ec;
      for (const auto &name : RunFolder::result_names())
        if (name != "steps" && name != "checkpoint")
          entries.push_back(name);
      auto ours = [](const std::string &sub, const std::string &name) {
        if (sub == "steps")
          return name.rfind("step-", 0) == 0;
        return name.rfind("rank-", 0) == 0 || name.rfind("history-", 0) == 0 || name == "meta.txt";
      };
      for (const std::string sub : {"steps", "checkpoint"})
        {
          if (fs::symlink_status(folder / sub, ec).type() != fs::file_type::directory)
            continue;
          for (auto it = fs::recursive_directory_iterator(folder / sub, ec);
               !ec && it != fs::recursive_directory_iterator(); it.increment(ec))
            {
              const fs::path rel = it->path().lexically_relative(folder / sub);
              if (!ours(sub, rel.begin()->string()))
                continue;
              const bool dir = it->symlink_status(ec).type() == fs::file_type::directory;
              entries.push_back(sub + "/" + rel.string() + (dir ? "/" : ""));
            }
          entries.push_back(sub + "/");
        }
      return entries;
    }
  } // namespace

  void
  RunFolder::prepare(const Options &options, const bool is_root_rank)
  {
    if (!is_root_rank)
      {
        // The other MPI ranks write their pieces of the output: they list
        // them in the manifest too.
        safe_file::set_run_folder(folder, false);
        return;
      }
    std::error_code ec;
    if (options.restart)
      {
        HYBEAM_CHECK_INPUT(fs::is_directory(folder, ec), "--restart '", folder,
                           "': no such run folder.");
        remove_stale_temporaries(folder, safe_file::read_manifest(folder));
        safe_file::set_run_folder(folder);
        return;
      }
    if (fs::exists(folder, ec))
      {
        HYBEAM_CHECK_INPUT(fs::is_directory(folder, ec), "output folder '", folder,
                           "' exists and is not a folder.");
        std::vector<std::string> found;
        for (const auto &name : result_names())
          if (fs::symlink_status(fs::path(folder) / name, ec).type() != fs::file_type::not_found)
            found.push_back(name);
        const auto listed = safe_file::read_manifest(folder);
        if (!found.empty() || !listed.empty())
          {
            HYBEAM_CHECK_INPUT(options.overwrite, "run folder '", folder,
                               "' already holds results (",
                               found.empty() ? std::string(safe_file::manifest_name) :
                                               found.front(),
                               found.size() > 1 ? ", ..." : "",
                               "). Use --overwrite to replace them, --restart to "
                               "continue that run, or choose another --output.");
            // Remove only what HyBeam wrote (its list of files, or for a
            // folder without one the files with HyBeam's names); leave
            // anything else alone.
            remove_stale_temporaries(folder, listed);
            remove_entries(folder, listed.empty() ? legacy_entries(folder) : listed);
            fs::remove(fs::path(folder) / safe_file::manifest_name, ec);
          }
      }
    else
      {
        fs::create_directories(folder, ec);
        HYBEAM_CHECK_INPUT(!ec, "cannot create the output folder '", folder, "': ", ec.message(),
                           ". Choose a writable --output.");
        created_folder = true;
      }
    // Probe that we can write there.
    {
      const int fd = ::open(file(".hybeam-write-test").c_str(),
                            O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, 0644);
      HYBEAM_CHECK_INPUT(fd >= 0 || errno == EEXIST, "output folder '", folder,
                         "' is not writable: ", std::strerror(errno),
                         ". Choose a writable --output.");
      if (fd >= 0)
        {
          ::close(fd);
          fs::remove(file(".hybeam-write-test"), ec);
        }
    }
    safe_file::set_run_folder(folder);
  }

  void
  RunFolder::roll_back() const
  {
    std::vector<std::string> entries = safe_file::recorded();
    remove_entries(folder, entries);
    std::error_code ec;
    fs::remove(file(safe_file::manifest_name), ec);
    if (created_folder && fs::is_empty(folder, ec))
      fs::remove(folder, ec);
  }

  std::string
  RunFolder::file(const std::string &name) const
  {
    return (fs::path(folder) / name).string();
  }

  void
  RunFolder::write_provenance(const std::string              &case_file,
                              const dealii::ParameterHandler &prm) const
  {
    // The case as it was read: a .prm file with its includes expanded
    // between marker comments.
    const bool  json = fs::path(case_file).extension() == ".json";
    std::string content;
    if (json)
      {
        std::ifstream in(case_file, std::ios::binary);
        HYBEAM_CHECK_INPUT(in.good(), "cannot read the case file '", case_file, "'.");
        std::ostringstream text;
        text << in.rdbuf();
        content = text.str();
      }
    else
      content = prm::read_case_text(case_file).text;
    write_file_atomically(file(json ? "original.json" : "original.prm"), content);

    std::ostringstream used;
    prm.print_parameters(used, dealii::ParameterHandler::OutputStyle::PRM);
    write_file_atomically(file("used_parameters.prm"), used.str());
  }

} // namespace hybeam
