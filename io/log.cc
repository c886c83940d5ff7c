#include <hybeam/io/log.h>
#include <hybeam/io/safe_file.h>

#include <filesystem>

#include <unistd.h>

namespace hybeam
{
  // Copies every character to the screen (unless quiet) and to the file.
  class Log::TeeBuffer : public std::streambuf
  {
  public:
    explicit TeeBuffer(Log &log)
      : log(log)
    {}

  protected:
    int
    overflow(int c) override
    {
      if (c == EOF)
        return !EOF;
      if (!log.active)
        return c;
      const char ch = static_cast<char>(c);
      if (!log.quiet)
        std::cout.put(ch);
      if (log.file.is_open())
        log.file.put(ch);
      return c;
    }

    std::streamsize
    xsputn(const char *s, std::streamsize n) override
    {
      if (!log.active)
        return n;
      if (!log.quiet)
        std::cout.write(s, n);
      if (log.file.is_open())
        log.file.write(s, n);
      return n;
    }

    int
    sync() override
    {
      if (!log.quiet)
        std::cout.flush();
      if (log.file.is_open())
        log.file.flush();
      return 0;
    }

  private:
    Log &log;
  };

  Log::Log()
    : buffer(std::make_unique<TeeBuffer>(*this))
    , out(std::make_unique<std::ostream>(buffer.get()))
  {}

  Log::~Log()
  {
    flush();
  }

  void
  Log::open_file(const std::string &file_name, const bool append)
  {
    if (!active)
      return;
    // The file is HyBeam's own regular file, never a link: created
    // exclusively (a new log) or checked to be one (a restart appends).
    std::error_code ec;
    if (!append)
      std::filesystem::remove(file_name, ec); // a link itself, not what it points to
    ::close(safe_file::open_in_place(file_name, true));
    file.open(file_name, std::ios::app);
  }

  void
  Log::close_file()
  {
    flush();
    if (file.is_open())
      file.close();
  }

  void
  Log::set_quiet(const bool q)
  {
    quiet = q;
  }

  void
  Log::set_active(const bool a)
  {
    active = a;
  }

  bool
  Log::screen_is_terminal() const
  {
    return active && !quiet && isatty(STDOUT_FILENO);
  }

  std::ostream &
  Log::stream()
  {
    return *out;
  }

  void
  Log::screen_only(const std::string &text)
  {
    if (active && !quiet)
      std::cout << text << std::flush;
  }

  void
  Log::file_only(const std::string &text)
  {
    if (active && file.is_open())
      file << text << std::flush;
  }

  void
  Log::flush()
  {
    out->flush();
  }
} // namespace hybeam
