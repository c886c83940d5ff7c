#pragma once

#include <chrono>
#include <map>
#include <string>

namespace hybeam
{
  /**
   * Wall time and call count of named phases of the time step (what the
   * log's "wall time by phase" table shows). A section is timed by a Scope
   * object for its lifetime. Only the steady wall clock is read (no CPU
   * time, so no system call per section: a hybrid step opens a dozen).
   */
  class PhaseTimer
  {
  public:
    struct Section
    {
      double        wall  = 0.; ///< total wall time [s]
      unsigned long calls = 0;
    };

    class Scope
    {
    public:
      Scope(PhaseTimer &timer, const std::string &name)
        : section(timer.sections[name])
        , start(std::chrono::steady_clock::now())
      {}
      ~Scope()
      {
        section.wall +=
          std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
        ++section.calls;
      }
      Scope(const Scope &) = delete;
      Scope &
      operator=(const Scope &) = delete;

    private:
      Section                              &section;
      std::chrono::steady_clock::time_point start;
    };

    /// Every section opened so far, by name.
    const std::map<std::string, Section> &
    summary() const
    {
      return sections;
    }

  private:
    std::map<std::string, Section> sections;
  };
} // namespace hybeam
