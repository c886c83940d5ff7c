#pragma once

#include <chrono>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

namespace hybeam
{
  /// Whether closing an HDF5 history failed (e.g. the disk was full).
  /// HDF5 1.10 then crashes when it shuts down at MPI_Finalize, so the
  /// command exits without finalising (app/main.cc); everything written
  /// before is on disk.
  bool
  hdf5_close_failed();

  /// The length of the history at a checkpoint: rows, and bytes of
  /// history.csv (header included).
  struct HistoryLength
  {
    unsigned long long rows      = 0;
    unsigned long long csv_bytes = 0;
  };

  /// How a restart continues the history.
  struct HistoryResume
  {
    bool   active = false;
    double time   = 0.; ///< the checkpoint's time
    /// The length the checkpoint recorded; without it (a checkpoint of an
    /// older HyBeam) the rows with time greater than `time` are dropped.
    bool          have_length = false;
    HistoryLength length;
    /// The checkpoint's copy of history.h5 (empty: continue the file in
    /// place).
    std::string h5_copy;
  };

  /**
   * The run's time history: one row per history step with time, step,
   * energies, striker, clamp reactions and probes. Written as history.csv
   * (plain text, header "name [unit]"; each row written whole by one
   * write()) and, when HDF5 is available, as history.h5 (growable chunked
   * datasets with units as attributes; rows written in batches at least
   * every `flush_interval` seconds of wall time and at flush()).
   */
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

    using Length = HistoryLength;
    using Resume = HistoryResume;

    /// @p csv_file and @p h5_file (empty: no HDF5). @p resume: continue an
    /// existing history (restart), cut to the checkpoint's length first.
    /// A new history.h5 gets the @p attributes and, as string-list
    /// attributes, "columns" and "units" (the column names and their units,
    /// "1" for none) in column order.
    ///
    /// Every row of history.csv is written whole by one write() (no
    /// buffering), so a kill leaves whole rows; history.h5 gets the rows in
    /// batches at flush(), each followed by H5Fflush.
    History(const std::string         &csv_file,
            const std::string         &h5_file,
            const std::vector<Column> &columns,
            const Resume              &resume     = {},
            const Attributes          &attributes = {});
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
    /// The current length (rows, CSV bytes).
    Length
    length() const
    {
      return {rows_written, csv_bytes};
    }
    /// flush() and copy history.h5 (consistent after the flush) to
    /// @p copy_name through a temporary file (no-op without HDF5).
    void
    copy_h5(const std::string &copy_name);

    double flush_interval = 2.; ///< [s] wall time

  private:
    void
    open_h5(const Resume &resume, const Attributes &attributes);
    void
    open_csv(const Resume &resume);
    void
    write_h5_rows();

    std::string                           file;
    std::string                           h5_file;
    long long                             h5 = -1; ///< hid_t of the file
    std::vector<long long>                h5_sets; ///< one dataset per column
    std::vector<std::vector<double>>      pending; ///< rows not yet in the .h5
    unsigned long long                    h5_rows = 0;
    std::vector<Column>                   cols;
    int                                   fd           = -1; ///< history.csv
    std::size_t                           rows_written = 0;
    unsigned long long                    csv_bytes    = 0;
    std::chrono::steady_clock::time_point last_flush;
    std::ostringstream                    row_text;
  };
} // namespace hybeam
