#pragma once

#include <string>
#include <vector>

namespace hybeam
{
  /**
   * Writing into a run folder without following links out of it.
   *
   * Temporary files are created exclusively (O_CREAT | O_EXCL | O_NOFOLLOW)
   * under a fresh name beside the final one and renamed onto it; a rename
   * replaces a link at the final name instead of writing through it. Files
   * opened in place (history.csv, log.txt) are opened with O_NOFOLLOW, and
   * the folders HyBeam writes into (steps/, checkpoint/) must not be links.
   *
   * The manifest: every file and folder HyBeam writes in a run folder is
   * listed in its `.hybeam-files` (one path a line, relative to the folder,
   * folders ending in '/'); --overwrite removes only what is listed there.
   */
  namespace safe_file
  {
    /// The manifest's name in a run folder.
    extern const char *const manifest_name;

    /// Create @p path exclusively (it must not exist, not even as a link)
    /// for writing; the file descriptor. Throws InputError naming the file.
    int
    create_exclusive(const std::string &path);

    /// A new temporary file beside @p final_name (final_name.tmp.PID.N),
    /// created exclusively: its name and file descriptor.
    struct Temporary
    {
      std::string name;
      int         fd = -1;
    };
    Temporary
    create_temporary(const std::string &final_name);

    /// A fresh temporary name beside @p final_name that does not exist yet
    /// (for libraries that create the file themselves exclusively, e.g.
    /// H5Fcreate with H5F_ACC_EXCL).
    std::string
    temporary_name(const std::string &final_name);

    /// Write all of @p size bytes (retrying short writes); false on error.
    bool
    write_all(int fd, const char *data, std::size_t size);

    /// Rename @p tmp onto @p final_name and record final_name in the
    /// manifest. Throws InputError (and removes tmp) on failure.
    void
    rename_into_place(const std::string &tmp, const std::string &final_name);

    /// Open an existing regular file (not a link) for reading and writing
    /// (O_RDWR | O_NOFOLLOW), or create it exclusively if @p create and it
    /// does not exist. Throws InputError naming the file.
    int
    open_in_place(const std::string &path, bool create);

    /// Create the folder @p path if it is missing (and record it); refuse
    /// one that is a symbolic link or not a folder.
    void
    ensure_folder(const std::string &path);

    /// From now on record the files written below @p folder in its manifest
    /// (the run folder of this process). @p read_existing: skip what the
    /// manifest lists already (MPI rank 0; the other ranks only append).
    void
    set_run_folder(const std::string &folder, bool read_existing = true);
    /// Record @p path (a file, or a folder when @p is_folder) in the
    /// manifest if it lies in the run folder.
    void
    record(const std::string &path, bool is_folder = false);
    /// The paths (relative, folders with a trailing '/') recorded by this
    /// process so far.
    const std::vector<std::string> &
    recorded();
    /// The entries of @p folder's manifest (empty if it has none).
    std::vector<std::string>
    read_manifest(const std::string &folder);
  } // namespace safe_file
} // namespace hybeam
