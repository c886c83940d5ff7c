#pragma once

#include <fstream>
#include <iostream>
#include <memory>
#include <streambuf>
#include <string>

namespace hybeam
{
  /**
   * The run's log: what goes to the screen also goes to log.txt in the run
   * folder. Only rank 0 writes. With `quiet` the screen gets nothing but
   * log.txt still gets everything.
   */
  class Log
  {
  public:
    Log();
    ~Log();

    /// Start copying to @p file_name (appending when @p append).
    void
    open_file(const std::string &file_name, bool append);
    /// Stop copying to the file (the screen goes on).
    void
    close_file();
    void
    set_quiet(bool quiet);
    void
    set_active(bool active); ///< false on ranks other than 0

    /// Whether stdout is a terminal (and the log is not quiet).
    bool
    screen_is_terminal() const;

    std::ostream &
    stream();

    template <typename T>
    Log &
    operator<<(const T &t)
    {
      stream() << t;
      return *this;
    }
    Log &
    operator<<(std::ostream &(*manip)(std::ostream &))
    {
      stream() << manip;
      return *this;
    }

    /// Write a line to the screen only (progress bars); never to log.txt.
    void
    screen_only(const std::string &text);
    /// Write to log.txt only.
    void
    file_only(const std::string &text);

    void
    flush();

  private:
    class TeeBuffer;
    std::ofstream                 file;
    std::unique_ptr<TeeBuffer>    buffer;
    std::unique_ptr<std::ostream> out;
    bool                          quiet  = false;
    bool                          active = true;
  };
} // namespace hybeam
