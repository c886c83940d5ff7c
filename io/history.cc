#include <hybeam/core/exceptions.h>
#include <hybeam/io/history.h>

#include "hdf5_helpers.h"

#include <cmath>
#include <cstdio>
#include <iomanip>
#include <sstream>

namespace hybeam
{
  History::History(const std::string         &csv_file,
                   const std::string         &h5_name,
                   const std::vector<Column> &columns,
                   const bool                 append,
                   const double               restart_time,
                   const Attributes          &attributes)
    : file(csv_file)
    , h5_file(h5_name)
    , cols(columns)
  {
    if (!h5_file.empty())
      open_h5(append, restart_time, attributes);
    if (append)
      {
        // Keep the header and the rows up to the restart time.
        std::ifstream      in(file);
        std::string        line;
        std::ostringstream kept;
        bool               header = true;
        while (std::getline(in, line))
          {
            if (header)
              {
                kept << line << '\n';
                header = false;
                continue;
              }
            const double t = std::strtod(line.c_str(), nullptr);
            if (t <= restart_time * (1 + 1e-12))
              {
                kept << line << '\n';
                ++rows_written;
              }
          }
        in.close();
        out.open(file, std::ios::trunc);
        out << kept.str();
      }
    else
      {
        out.open(file, std::ios::trunc);
        for (unsigned int i = 0; i < cols.size(); ++i)
          out << (i ? "," : "") << cols[i].name
              << (cols[i].unit.empty() ? "" : " [" + cols[i].unit + "]");
        out << '\n';
      }
    HYBEAM_CHECK_INPUT(out.good(), "cannot write the history file '", file, "'.");
    out << std::setprecision(12);
    last_flush = std::chrono::steady_clock::now();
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
  }

  // HDF5 layout: one 1D dataset per column (growable, chunked, with a
  // "unit" attribute), all of the same length. Rows are kept in memory and
  // written at flush(), followed by H5Fflush, so the file on disk is
  // consistent except during the flush itself (a kill -9 leaves the rows up
  // to the last flush).
  void
  History::open_h5(const bool append, const double restart_time, const Attributes &attributes)
  {
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
    if (append)
      {
        h5 = H5Fopen(h5_file.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
        HYBEAM_CHECK_INPUT(h5 >= 0, "cannot open the history file '", h5_file, "' to continue it.");
        for (const auto &c : cols)
          {
            const hid_t d = H5Dopen2(h5, c.name.c_str(), H5P_DEFAULT);
            HYBEAM_CHECK_INPUT(d >= 0, "history file '", h5_file, "' has no dataset '", c.name,
                               "'.");
            h5_sets.push_back(d);
          }
        // Keep the rows up to the restart time.
        const hid_t space = H5Dget_space(h5_sets[0]);
        hsize_t     n     = 0;
        H5Sget_simple_extent_dims(space, &n, nullptr);
        H5Sclose(space);
        std::vector<double> t(n);
        if (n > 0)
          H5Dread(h5_sets[0], H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, t.data());
        hsize_t keep = 0;
        while (keep < n && t[keep] <= restart_time * (1 + 1e-12))
          ++keep;
        for (const auto d : h5_sets)
          H5Dset_extent(d, &keep);
        h5_rows = keep;
        H5Fflush(h5, H5F_SCOPE_GLOBAL);
        return;
      }
    h5 = H5Fcreate(h5_file.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
    HYBEAM_CHECK_INPUT(h5 >= 0, "cannot create the history file '", h5_file, "'.");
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
    for (unsigned int i = 0; i < values.size(); ++i)
      out << (i ? "," : "") << values[i];
    out << '\n';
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
    out.flush();
    HYBEAM_CHECK_INPUT(out.good(), "writing the history file '", file, "' failed (disk full?).");
    write_h5_rows();
    last_flush = std::chrono::steady_clock::now();
  }
} // namespace hybeam
