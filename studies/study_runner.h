// Shared machinery of the study commands (private to studies/): run specs,
// the result cache in the run folders, tables, HDF5, plots.
#pragma once

#include <hybeam/io/hdf5_table.h>
#include <hybeam/studies/processes.h>
#include <hybeam/studies/search.h>
#include <hybeam/studies/studies.h>
#include <hybeam/studies/summary.h>

#include <functional>
#include <iosfwd>
#include <map>
#include <optional>
#include <string>
#include <vector>

namespace hybeam
{
  namespace studies
  {
    /// One run of the case: its folder is output_root/name (run/name = name).
    struct RunSpec
    {
      std::string              output_root;
      std::string              name;
      std::vector<std::string> overrides; ///< the study's --set plus this run's own
      /// What the run stands for in the study, for the progress lines
      /// ("notch/depth = 0.002 m, v = 19.1 m/s", "mode = fem"); empty: the name.
      std::string point;
      /// > 0: continue the run in the folder from its checkpoint to this end
      /// time [s] (hybeam --restart, --set run/end time=...).
      double continue_to = 0.;
      std::string
      folder() const;
      std::string
      label() const
      {
        return point.empty() ? name : point;
      }
    };

    /// --max-end-time by default: this many times the run's run/end time.
    constexpr double default_max_end_time_factor = 4.;

    /// What became of a run (now or earlier).
    struct RunRecord
    {
      RunSpec                spec;
      bool                   cached      = false; ///< completed earlier, not rerun
      int                    exit_code   = -1;
      int                    term_signal = 0;
      std::string            message;        ///< the child's last error line
      std::string            status;         ///< summary status, or "no summary"
      double                 wall_time = 0.; ///< [s] (of the earlier run when cached)
      std::optional<Summary> summary;
      /// Times the run was continued from its checkpoint (an earlier run:
      /// the restarts its log.txt marks).
      unsigned int continued = 0;
      /// Completed, did not fail, its impact has not finished and it reached
      /// the maximum end time (continue_unfinished()).
      bool unfinished = false;

      bool
      completed() const
      {
        return exit_code == 0 && status == "completed" && summary.has_value();
      }
      /// "completed", "exit 3: <message>", ...
      std::string
      describe() const;
    };

    /// Case file, overrides, options, the pool and the output stream.
    class StudyContext
    {
    public:
      StudyContext(const StudyOptions &options, std::ostream &out);

      /// The case name (run/name of the case, or its file name).
      std::string
      case_name() const
      {
        return name;
      }
      /// Folder of the study: output_root/<case><suffix>.
      std::string
      study_folder(const std::string &suffix) const;

      /**
       * Read and check the case with @p overrides (throws InputError) and
       * return what its used_parameters.prm will hold.
       */
      std::string
      used_parameters(const std::vector<std::string> &overrides) const;

      /// The completed earlier run of @p spec if its folder holds one with
      /// the same parameters (none with --rerun). @p quiet: say nothing
      /// about a folder with other parameters.
      std::optional<RunRecord>
      cached(const RunSpec &spec, bool quiet = false) const;

      /// Every override a child run gets: the spec's, the thread counts,
      /// run/name = the spec's name.
      std::vector<std::string>
      child_overrides(const RunSpec &spec) const;

      /**
       * Run the specs (cached ones are not rerun), jobs at a time. Each
       * start and end prints a line naming the run's point, the runs of the
       * study done and the time left for the whole study, estimated from
       * the mean wall time of its runs so far; @p later_runs: how many runs
       * the study expects after these (a search's later rounds).
       */
      std::vector<RunRecord>
      run(const std::vector<RunSpec> &specs, double later_runs = 0.);

      /**
       * Studies judge finished impacts only (docs/studies.md, "When an
       * impact is finished"): every completed record that did not fail
       * (@p failed) and whose summary.json says impact/finished = false is
       * continued from its checkpoint to twice its time, at most to
       * max_end_time(), jobs at a time, until it fails, finishes or reaches
       * that time (then its `unfinished` is set). Returns the records.
       */
      std::vector<RunRecord>
      continue_unfinished(std::vector<RunRecord>                        records,
                          const std::function<bool(const RunRecord &)> &failed);
      /// The end time a run may be continued to: --max-end-time, or 4 x its
      /// run/end time [s].
      double
      max_end_time(const RunSpec &spec) const;

      const StudyOptions &
      options() const
      {
        return opts;
      }
      std::ostream &
      out() const
      {
        return stream;
      }
      unsigned int
      n_jobs() const
      {
        return pool.n_jobs();
      }

      /// Run the plot script (plots.py beside the executable, find_plot_script())
      /// with python3 from PATH (find_python()) and @p args; print what was
      /// written or why the plots were skipped. Returns whether it worked.
      bool
      plot(const std::vector<std::string> &args, const std::string &log_file) const;

    private:
      StudyOptions             opts;
      std::ostream            &stream;
      std::string              name;
      std::string              exe;
      mutable ProcessPool      pool;
      std::vector<std::string> thread_overrides;
      // Progress of the whole study: runs finished (not cached) and their
      // summed wall time.
      std::size_t runs_finished = 0;
      double      finished_wall = 0.;
    };

    /// A duration for reading: "42 s", "3.5 min", "1.2 h".
    std::string
    duration_text(double seconds);

    /// CSV: fields quoted when they hold a comma, a quote or a line break.
    std::string
    csv_line(const std::vector<std::string> &fields);
    /// Number with 10 significant digits ("" for NaN).
    std::string
    num(double x);
    /// Number with 6 significant digits, for tables meant for reading.
    std::string
    short_num(double x);

    /**
     * A column of a study table, written to the CSV (header "name [unit]",
     * or "name" without unit) and to the HDF5 file (dataset "name" with '/'
     * made '.', its unit and description as attributes; number columns as
     * doubles, NaN for an empty cell; integer columns as ints, -1 for an
     * empty cell; text as fixed-length strings).
     */
    struct TableColumn
    {
      enum class Kind
      {
        number,
        integer,
        text
      };
      std::string              name, unit, description;
      Kind                     kind = Kind::number;
      std::vector<std::string> cells;
    };
    /// The CSV text of @p columns (all of the same length).
    std::string
    csv_table(const std::vector<TableColumn> &columns);
    /// The HDF5 table of @p columns, with the attributes every study table
    /// has: case (the case file), hybeam version and git revision.
    Hdf5Table
    hdf5_table(const std::vector<TableColumn> &columns, const StudyContext &context);
    /// Kind::number if every cell of @p cells is a number (or empty), else text.
    TableColumn::Kind
    kind_of(const std::vector<std::string> &cells);

    /// The run figures both study tables take from summary.json, in this
    /// order: final and peak midspan deflection, peak contact force, final
    /// striker velocity, max plastic strain, eroded cells; their columns
    /// (no cells yet) ...
    std::vector<TableColumn>
    summary_figure_columns();
    /// ... and a run's cells for them.
    std::vector<std::string>
    summary_figures(const Summary &s);
    /// Whether the run's impact finished, the time it reached and how often
    /// the study continued it (docs/studies.md): their columns ...
    std::vector<TableColumn>
    impact_columns();
    /// ... and a run's cells for them.
    std::vector<std::string>
    impact_cells(const RunRecord &r);

    /// A ballistic-limit search of one case (a sweep point or the whole
    /// command): its folder, its overrides, the search and its runs.
    struct SearchJob
    {
      std::string                 folder; ///< holds v_<velocity>/ and the tables
      std::string                 label;  ///< for messages
      std::string                 point;  ///< the sweep point's text (empty: none)
      std::vector<std::string>    overrides;
      BracketSearch               search;
      std::map<double, RunRecord> runs; ///< by velocity

      SearchJob(const std::string              &folder,
                const std::string              &label,
                const std::vector<std::string> &overrides,
                const BallisticLimitOptions    &b,
                const std::string              &point = "");
      RunSpec
      spec(double v) const;
    };

    /// Run all searches together (k points each a round, k = jobs / active
    /// searches), then write each one's tables. Interrupted: the tables of
    /// what is known are written, then the exception goes on.
    void
    run_searches(std::vector<SearchJob>      &searches,
                 const BallisticLimitOptions &b,
                 StudyContext                &context);

    /// ballistic_limit.{csv,h5,json,png} of a search.
    void
    write_search_tables(const SearchJob             &s,
                        const BallisticLimitOptions &b,
                        const StudyContext          &context,
                        bool                         plots);

    /// The exit code and message a finished search ends with.
    int
    search_exit_code(const SearchJob &s, const BallisticLimitOptions &b, std::string &message);
  } // namespace studies
} // namespace hybeam
