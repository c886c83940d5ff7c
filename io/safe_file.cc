#include <hybeam/core/exceptions.h>
#include <hybeam/io/run_folder.h>
#include <hybeam/io/safe_file.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <set>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

namespace fs = std::filesystem;

namespace hybeam
{
  namespace safe_file
  {
    const char *const manifest_name = ".hybeam-files";

    namespace
    {
      struct Manifest
      {
        std::string              folder; ///< lexically normal, absolute
        std::set<std::string>    seen;
        std::vector<std::string> list;
      };
      Manifest &
      manifest()
      {
        static Manifest m;
        return m;
      }

      std::string
      absolute_normal(const std::string &path)
      {
        std::error_code ec;
        fs::path        p = fs::absolute(path, ec);
        return (ec ? fs::path(path) : p).lexically_normal().string();
      }

      unsigned long temporary_counter = 0;
    } // namespace

    int
    create_exclusive(const std::string &path)
    {
      const int fd =
        ::open(path.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, 0644);
      HYBEAM_CHECK_INPUT(fd >= 0, "cannot create '", path, "': ", std::strerror(errno),
                         errno == EEXIST ? " (something is in the way: HyBeam does not write "
                                           "through an existing file or link there)" :
                                           "",
                         ".");
      return fd;
    }

    std::string
    temporary_name(const std::string &final_name)
    {
      for (int attempt = 0; attempt < 1000; ++attempt)
        {
          const std::string name = final_name + ".tmp." + std::to_string(::getpid()) + "." +
                                   std::to_string(temporary_counter++);
          struct stat st;
          if (::lstat(name.c_str(), &st) != 0 && errno == ENOENT)
            return name;
        }
      throw InputError("cannot find a free temporary name beside '" + final_name + "'.");
    }

    Temporary
    create_temporary(const std::string &final_name)
    {
      for (int attempt = 0; attempt < 1000; ++attempt)
        {
          const std::string name = temporary_name(final_name);
          const int         fd =
            ::open(name.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, 0644);
          if (fd >= 0)
            return {name, fd};
          HYBEAM_CHECK_INPUT(errno == EEXIST, "cannot create '", name, "': ", std::strerror(errno),
                             ".");
        }
      throw InputError("cannot create a temporary file beside '" + final_name + "'.");
    }

    bool
    write_all(const int fd, const char *data, std::size_t size)
    {
      while (size > 0)
        {
          const ssize_t n = ::write(fd, data, size);
          if (n < 0 && errno == EINTR)
            continue;
          if (n <= 0)
            {
              if (n == 0)
                errno = ENOSPC;
              return false;
            }
          data += n;
          size -= static_cast<std::size_t>(n);
        }
      return true;
    }

    void
    rename_into_place(const std::string &tmp, const std::string &final_name)
    {
      if (std::rename(tmp.c_str(), final_name.c_str()) != 0)
        {
          const std::string why = std::strerror(errno);
          std::remove(tmp.c_str());
          throw InputError("cannot rename '" + tmp + "' to '" + final_name + "': " + why);
        }
      record(final_name);
    }

    int
    open_in_place(const std::string &path, const bool create)
    {
      int fd = ::open(path.c_str(), O_RDWR | O_NOFOLLOW | O_CLOEXEC);
      if (fd < 0 && errno == ENOENT && create)
        fd = ::open(path.c_str(), O_RDWR | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, 0644);
      HYBEAM_CHECK_INPUT(fd >= 0, "cannot open '", path, "': ", std::strerror(errno),
                         errno == ELOOP ? " (it is a symbolic link; HyBeam does not write "
                                          "through links)" :
                                          "",
                         ".");
      struct stat st;
      if (::fstat(fd, &st) != 0 || !S_ISREG(st.st_mode))
        {
          ::close(fd);
          throw InputError("'" + path +
                           "' is not a regular file; HyBeam writes only its own files.");
        }
      record(path);
      return fd;
    }

    void
    ensure_folder(const std::string &path)
    {
      std::error_code ec;
      const auto      status = fs::symlink_status(path, ec);
      if (status.type() == fs::file_type::not_found)
        {
          fs::create_directory(path, ec);
          HYBEAM_CHECK_INPUT(!ec, "cannot create the folder '", path, "': ", ec.message(), ".");
          record(path, true);
          return;
        }
      HYBEAM_CHECK_INPUT(status.type() == fs::file_type::directory, "'", path,
                         "' is not a folder (",
                         status.type() == fs::file_type::symlink ? "a symbolic link" :
                                                                   "another kind of file",
                         "); HyBeam does not write through links. Remove it or choose another "
                         "--output.");
      record(path, true);
    }

    void
    set_run_folder(const std::string &folder, const bool read_existing)
    {
      Manifest &m = manifest();
      m.folder    = absolute_normal(folder);
      m.seen.clear();
      m.list.clear();
      if (read_existing)
        for (const auto &e : read_manifest(folder))
          m.seen.insert(e);
    }

    void
    record(const std::string &path, const bool is_folder)
    {
      Manifest &m = manifest();
      if (m.folder.empty())
        return;
      const fs::path rel = fs::path(absolute_normal(path)).lexically_relative(m.folder);
      if (rel.empty() || *rel.begin() == ".." || rel == ".")
        return;
      const std::string entry = rel.string() + (is_folder ? "/" : "");
      if (entry == manifest_name || !m.seen.insert(entry).second)
        return;
      m.list.push_back(entry);
      const std::string file = (fs::path(m.folder) / manifest_name).string();
      const int         fd =
        ::open(file.c_str(), O_WRONLY | O_APPEND | O_CREAT | O_NOFOLLOW | O_CLOEXEC, 0644);
      HYBEAM_CHECK_INPUT(fd >= 0, "cannot write the list of files '", file,
                         "': ", std::strerror(errno), ".");
      const std::string line = entry + "\n";
      const bool        ok   = write_all(fd, line.data(), line.size());
      ::close(fd);
      HYBEAM_CHECK_INPUT(ok, "writing the list of files '", file, "' failed (disk full?).");
    }

    const std::vector<std::string> &
    recorded()
    {
      return manifest().list;
    }

    std::vector<std::string>
    read_manifest(const std::string &folder)
    {
      std::vector<std::string> entries;
      const std::string        file = (fs::path(folder) / manifest_name).string();
      std::error_code          ec;
      if (fs::symlink_status(file, ec).type() != fs::file_type::regular)
        return entries;
      std::ifstream in(file);
      std::string   line;
      while (std::getline(in, line))
        if (!line.empty())
          entries.push_back(line);
      return entries;
    }
  } // namespace safe_file

  void
  write_file_atomically(const std::string &file_name, const std::string &content)
  {
    const auto tmp = safe_file::create_temporary(file_name);
    const bool ok  = safe_file::write_all(tmp.fd, content.data(), content.size());
    const int  err = errno;
    if (::close(tmp.fd) != 0 || !ok)
      {
        std::remove(tmp.name.c_str());
        throw InputError("writing '" + file_name + "' failed (" + std::strerror(ok ? errno : err) +
                         "; disk full?). The previous version is intact.");
      }
    safe_file::rename_into_place(tmp.name, file_name);
  }
} // namespace hybeam
