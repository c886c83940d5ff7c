#include <hybeam/core/exceptions.h>
#include <hybeam/io/history.h>

#include "hdf5_helpers.h"

#include <hybeam/io/run_folder.h>
#include <hybeam/io/safe_file.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <sstream>

#include <sys/stat.h>
#include <unistd.h>

namespace hybeam
{
  History::History(const std::string         &csv_file,
                   const std::string         &h5_name,
                   const std::vector<Column> &columns,
                   const Resume              &resume,
                   const Attributes          &attributes)
    : file(csv_file)
    , h5_file(h5_name)
    , cols(columns)
  {
    row_text << std::setprecision(12);
    if (!h5_file.empty())
      open_h5(resume, attributes);
    open_csv(resume);
    last_flush = std::chrono::steady_clock::now();
  }

  void
  History::open_csv(const Resume &resume)
  {
    if (resume.active && resume.have_length)
      {
        // Cut history.csv to the length the checkpoint recorded: the rows
        // written after it (a torn one included) are dropped.
        fd = safe_file::open_in_place(file, false);
        struct stat st;
        HYBEAM_CHECK_INPUT(::fstat(fd, &st) == 0, "cannot read the history file '", file, "'.");
        const auto bytes = static_cast<unsigned long long>(st.st_size);
        HYBEAM_CHECK_INPUT(bytes >= resume.length.csv_bytes, "--restart: the history file '", file,
                           "' has ", bytes, " bytes, fewer than the ", resume.length.csv_bytes,
                           " the checkpoint recorded; it was changed after the run. Rerun the "
                           "case from the start.");
        HYBEAM_CHECK_INPUT(::ftruncate(fd, static_cast<off_t>(resume.length.csv_bytes)) == 0,
                           "cannot cut the history file '", file,
                           "' to its checkpoint length: ", std::strerror(errno), ".");
        std::string text(resume.length.csv_bytes, '\0');
        const bool  read_ok =
          ::pread(fd, text.data(), text.size(), 0) == static_cast<ssize_t>(text.size());
        const auto lines =
          static_cast<unsigned long long>(std::count(text.begin(), text.end(), '\n'));
        HYBEAM_CHECK_INPUT(read_ok && !text.empty() && text.back() == '\n' &&
                             lines == resume.length.rows + 1,
                           "--restart: the history file '", file, "' does not hold the ",
                           resume.length.rows,
                           " whole rows the checkpoint recorded; it was changed after the run. "
                           "Rerun the case from the start.");
        ::lseek(fd, 0, SEEK_END);
        csv_bytes    = resume.length.csv_bytes;
        rows_written = resume.length.rows;
        return;
      }
    std::string content;
    if (resume.active)
      {
        // A checkpoint without the history's length: keep the header and
        // the whole rows up to the restart time.
        const int   in = safe_file::open_in_place(file, false);
        std::string all;
        char        buffer[65536];
        for (ssize_t n; (n = ::read(in, buffer, sizeof(buffer))) > 0;)
          all.append(buffer, static_cast<std::size_t>(n));
        ::close(in);
        bool header = true;
        for (std::size_t start = 0, end; (end = all.find('\n', start)) != std::string::npos;
             start             = end + 1)
          {
                        const std::string line = all.substr(start, end + 1 - start);
                        if (!header && !(std::strtod(line.c_str(), nullptr) <= resume.time * (1 + 1e-12)))
              continue;
            if (!header)
              ++rows_written;
            header = false;
                        content += line;
          }
      }
    else
      {
        for (unsigned int i = 0; i < cols.size(); ++i)
          content +=
            (i ? "," : "") + cols[i].name + (cols[i].unit.empty() ? "" : " [" + cols[i].unit + "]");
        content += '\n';
      }
    const auto tmp = safe_file::create_temporary(file);
    fd             = tmp.fd;
    HYBEAM_CHECK_INPUT(safe_file::write_all(fd, content.data(), content.size()),
                       "cannot write the history file '", file, "': ", std::strerror(errno), ".");
    safe_file::rename_into_place(tmp.name, file);
    csv_bytes = content.size();
  }

  namespace
  {
    bool close_failed = false;
  }

  bool
  hdf5_close_failed()
  {
    return close_failed;
  }

  History::~History()
  {
    try
      {
        flush();
      }
    catch (...)
      {
        // never throw from a destructor
      }
    for (const auto d : h5_sets)
      if (H5Dclose(d) < 0)
        close_failed = true;
    if (h5 >= 0 && H5Fclose(h5) < 0)
      close_failed = true;
    if (fd >= 0)
      ::close(fd);
  }

  // HDF5 layout: one 1D dataset per column (growable, chunked, with a
  // "unit" attribute), all of the same length. Rows are kept in memory and
  // written at flush(), followed by H5Fflush, so the file on disk is
  // consistent except during the flush itself (a kill -9 leaves the rows up
  // to the last flush).
  void
  History::open_h5(const Resume &resume, const Attributes &attributes)
  {
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
    if (resume.active)
      {
        std::error_code ec;
        if (!resume.h5_copy.empty() && std::filesystem::exists(resume.h5_copy, ec))
          {
            // The checkpoint's copy of history.h5 replaces the file: a kill
            // while history.h5 was being written may have left it unreadable.
            std::ifstream      in(resume.h5_copy, std::ios::binary);
            std::ostringstream bytes;
            bytes << in.rdbuf();
            HYBEAM_CHECK_INPUT(in.good(), "--restart: cannot read '", resume.h5_copy, "'.");
            write_file_atomically(h5_file, bytes.str());
          }
        h5 = H5Fopen(h5_file.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
        HYBEAM_CHECK_INPUT(h5 >= 0, "cannot open the history file '", h5_file, "' to continue it.");
        for (const auto &c : cols)
          {
            const hid_t d = H5Dopen2(h5, c.name.c_str(), H5P_DEFAULT);
            HYBEAM_CHECK_INPUT(d >= 0, "history file '", h5_file, "' has no dataset '", c.name,
                               "'.");
            h5_sets.push_back(d);
          }
        // Keep the rows up to the checkpoint.
        const hid_t space = H5Dget_space(h5_sets[0]);
        hsize_t     n     = 0;
        H5Sget_simple_extent_dims(space, &n, nullptr);
        H5Sclose(space);
        hsize_t keep = 0;
        if (resume.have_length)
          {
            keep = resume.length.rows;
            HYBEAM_CHECK_INPUT(n >= keep, "--restart: the history file '", h5_file, "' has ", n,
                               " rows, fewer than the ", keep,
                               " the checkpoint recorded. Rerun the case from the start.");
          }
        else
          {
            std::vector<double> t(n);
            if (n > 0)
              H5Dread(h5_sets[0], H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, t.data());
            while (keep < n && t[keep] <= resume.time * (1 + 1e-12))
              ++keep;
          }
        for (const auto d : h5_sets)
          H5Dset_extent(d, &keep);
        h5_rows = keep;
        H5Fflush(h5, H5F_SCOPE_GLOBAL);
        return;
      }
    // Created exclusively under a temporary name (never through a link)
    // and renamed into place.
    const std::string tmp = safe_file::temporary_name(h5_file);
    h5                    = H5Fcreate(tmp.c_str(), H5F_ACC_EXCL, H5P_DEFAULT, H5P_DEFAULT);
    HYBEAM_CHECK_INPUT(h5 >= 0, "cannot create the history file '", tmp, "'.");
    safe_file::rename_into_place(tmp, h5_file);
    for (const auto &c : cols)
      {
        hsize_t     dims = 0, maxdims = H5S_UNLIMITED, chunk = 256;
        const hid_t space = H5Screate_simple(1, &dims, &maxdims);
        const hid_t props = H5Pcreate(H5P_DATASET_CREATE);
        H5Pset_chunk(props, 1, &chunk);
        const hid_t d = H5Dcreate2(h5, c.name.c_str(), c.integer ? H5T_STD_I64LE : H5T_IEEE_F64LE,
                                   space, H5P_DEFAULT, props, H5P_DEFAULT);
        H5Pclose(props);
        H5Sclose(space);
        HYBEAM_CHECK_INPUT(d >= 0, "cannot create dataset '", c.name, "' in '", h5_file, "'.");
        h5_sets.push_back(d);
        HYBEAM_CHECK_INPUT(hdf5::write_string_attribute(d, "unit", hdf5::unit_text(c.unit)),
                           "cannot write the unit of '", c.name, "' in '", h5_file, "'.");
      }
    std::vector<std::string> names, units;
    for (const auto &c : cols)
      {
        names.push_back(c.name);
        units.push_back(hdf5::unit_text(c.unit));
      }
    bool ok = hdf5::write_string_list_attribute(h5, "columns", names) &&
              hdf5::write_string_list_attribute(h5, "units", units);
    for (const auto &[name, value] : attributes)
      ok = ok && hdf5::write_string_attribute(h5, name, value);
    HYBEAM_CHECK_INPUT(ok, "cannot write the file attributes of '", h5_file, "'.");
    H5Fflush(h5, H5F_SCOPE_GLOBAL);
  }

  void
  History::write_h5_rows()
  {
    if (h5 < 0 || pending.empty())
      return;
    const hsize_t          n_new = pending.size();
    const hsize_t          total = h5_rows + n_new;
    std::vector<double>    column(n_new);
    std::vector<long long> counts(n_new);
    for (unsigned int c = 0; c < h5_sets.size(); ++c)
      {
        for (hsize_t r = 0; r < n_new; ++r)
          {
            column[r] = c < pending[r].size() ? pending[r][c] : 0.;
            counts[r] = std::isfinite(column[r]) ? std::llround(column[r]) : 0;
          }
        HYBEAM_CHECK_INPUT(H5Dset_extent(h5_sets[c], &total) >= 0, "cannot extend '", cols[c].name,
                           "' in '", h5_file, "' (disk full?).");
        const hid_t fspace = H5Dget_space(h5_sets[c]);
        H5Sselect_hyperslab(fspace, H5S_SELECT_SET, &h5_rows, nullptr, &n_new, nullptr);
        const hid_t mspace = H5Screate_simple(1, &n_new, nullptr);
        // Counts from memory as integers; HDF5 converts to the dataset's
        // type (a history.h5 of an older build continued by a restart may
        // hold them as doubles).
        const herr_t status =
          cols[c].integer ?
            H5Dwrite(h5_sets[c], H5T_NATIVE_LLONG, mspace, fspace, H5P_DEFAULT, counts.data()) :
            H5Dwrite(h5_sets[c], H5T_NATIVE_DOUBLE, mspace, fspace, H5P_DEFAULT, column.data());
        H5Sclose(mspace);
        H5Sclose(fspace);
        HYBEAM_CHECK_INPUT(status >= 0, "writing '", h5_file, "' failed (disk full?).");
      }
    h5_rows = total;
    pending.clear();
    HYBEAM_CHECK_INPUT(H5Fflush(h5, H5F_SCOPE_GLOBAL) >= 0, "flushing '", h5_file,
                       "' failed (disk full?).");
  }

  void
  History::add_row(const std::vector<double> &values)
  {
    // One write() per row: a kill leaves whole rows.
    row_text.str("");
    for (unsigned int i = 0; i < values.size(); ++i)
      row_text << (i ? "," : "") << values[i];
    row_text << '\n';
    const std::string row = row_text.str();
    if (!safe_file::write_all(fd, row.data(), row.size()))
      {
        const std::string why = std::strerror(errno);
        // Cut a partly written row off again.
        if (::ftruncate(fd, static_cast<off_t>(csv_bytes)) == 0)
          ::lseek(fd, 0, SEEK_END);
        throw InputError("writing the history file '" + file + "' failed (" + why +
                         "; disk full?).");
      }
    csv_bytes += row.size();
    ++rows_written;
    if (h5 >= 0)
      pending.push_back(values);
    const auto now = std::chrono::steady_clock::now();
    if (std::chrono::duration<double>(now - last_flush).count() > flush_interval)
      flush();
  }

  void
  History::flush()
  {
    write_h5_rows();
    last_flush = std::chrono::steady_clock::now();
  }

  void
  History::copy_h5(const std::string &copy_name)
  {
    flush();
    if (h5 < 0)
      return;
    std::ifstream      in(h5_file, std::ios::binary);
    std::ostringstream bytes;
    bytes << in.rdbuf();
    HYBEAM_CHECK_INPUT(in.good(), "cannot read the history file '", h5_file,
                       "' for the checkpoint.");
    write_file_atomically(copy_name, bytes.str());
  }
} // namespace hybeam
