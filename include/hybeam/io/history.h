#pragma once

#include <chrono>
#include <fstream>
#include <string>
#include <utility>
#include <vector>

namespace hybeam
{
  /**
   * The run's time history: one row per history step with time, step,
   * energies, striker, clamp reactions and probes. Written as history.csv
   * (plain text, header "name [unit]") and, when HDF5 is available, as
   * history.h5 (growable chunked datasets with units as attributes).
   * Rows are flushed at least every `flush_interval` seconds of wall time.
   */
  /// Whether closing an HDF5 history failed (e.g. the disk was full).
  /// HDF5 1.10 then crashes when it shuts down at MPI_Finalize, so the
  /// command exits without finalising (app/main.cc); everything written
  /// before is on disk.
  bool
  hdf5_close_failed();

  class History
  {
  public:
    struct Column
    {
      std::string name;
      std::string unit;
      /// A count (step, eroded cells, broken springs): a 64-bit integer
      /// dataset in history.h5 (the value given is rounded).
      bool integer = false;
    };
    /// Text attributes of history.h5 (name, value): what the run is.
    using Attributes = std::vector<std::pair<std::string, std::string>>;

    /// @p csv_file and @p h5_file (empty: no HDF5). @p append: continue an
    /// existing history (restart); rows with time greater than
    /// @p restart_time are dropped first. A new history.h5 gets the
    /// @p attributes and, as string-list attributes, "columns" and "units"
    /// (the column names and their units, "1" for none) in column order.
    History(const std::string         &csv_file,
            const std::string         &h5_file,
            const std::vector<Column> &columns,
            bool                       append       = false,
            double                     restart_time = 0.,
            const Attributes          &attributes   = {});
    ~History();

    void
    add_row(const std::vector<double> &values);
    void
    flush();
    const std::vector<Column> &
    columns() const
    {
      return cols;
    }
    std::size_t
    n_rows() const
    {
      return rows_written;
    }

    double flush_interval = 2.; ///< [s] wall time

  private:
    void
    open_h5(bool append, double restart_time, const Attributes &attributes);
    void
    write_h5_rows();

    std::string                           file;
    std::string                           h5_file;
    long long                             h5 = -1; ///< hid_t of the file
    std::vector<long long>                h5_sets; ///< one dataset per column
    std::vector<std::vector<double>>      pending; ///< rows not yet in the .h5
    unsigned long long                    h5_rows = 0;
    std::vector<Column>                   cols;
    std::ofstream                         out;
    std::size_t                           rows_written = 0;
    std::chrono::steady_clock::time_point last_flush;
  };
} // namespace hybeam
