#pragma once

#include <string>
#include <utility>
#include <vector>

namespace hybeam
{
  namespace app
  {
    /**
     * A sub-command of `hybeam`. Each has its entry in the table in
     * commands.cc: a name, one line for --help, and a function that gets
     * the arguments after the name and returns the exit code (it throws
     * InputError for bad input).
     */
    struct Command
    {
      std::string name;
      std::string usage;
      std::string summary;
      int (*run)(const std::vector<std::string> &args);
      /// The help page's body: what the command does, its options (option,
      /// what it does) and examples.
      std::string                                      description;
      std::vector<std::pair<std::string, std::string>> options;
      std::vector<std::string>                         examples;
    };

    const std::vector<Command> &
    commands();

    /// Everything main() does inside its try block.
    int
    dispatch(const std::vector<std::string> &args);

    std::string
    help_text();
    /// `hybeam COMMAND --help`: usage, description, options, examples.
    std::string
    command_help(const Command &c);
    std::string
    version_text();
  } // namespace app
} // namespace hybeam
