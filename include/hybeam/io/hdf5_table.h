#pragma once

#include <string>
#include <variant>
#include <vector>

namespace hybeam
{
  /**
   * A table written as an HDF5 file: one 1-D dataset per column (double,
   * int or fixed-length text), each with a "unit" attribute ("1" for a
   * number without unit, and for text) and a "description" attribute, plus
   * scalar attributes of the file (text, double or integer). write() creates
   * the file under a temporary name and renames it, so a crash never leaves
   * a half-written table (as write_file_atomically).
   */
  class Hdf5Table
  {
  public:
    void
    add_column(const std::string         &name,
               const std::vector<double> &values,
               const std::string         &unit,
               const std::string         &description);
    void
    add_column(const std::string      &name,
               const std::vector<int> &values,
               const std::string      &unit,
               const std::string      &description);

    /// A text column: fixed-length strings (NUL-padded to the longest).
    void
    add_column(const std::string              &name,
               const std::vector<std::string> &values,
               const std::string              &unit,
               const std::string              &description);

    void
    set_attribute(const std::string &name, const std::string &value);
    void
    set_attribute(const std::string &name, double value);
    void
    set_attribute(const std::string &name, long long value);

    std::size_t
    n_columns() const
    {
      return columns.size();
    }

    /// Write @p file_name; InputError naming the file and the part that failed.
    void
    write(const std::string &file_name) const;

  private:
    struct Column
    {
      std::string name, unit, description;
      std::variant<std::vector<double>, std::vector<int>, std::vector<std::string>> values;
    };
    struct Attribute
    {
      std::string                                  name;
      std::variant<std::string, double, long long> value;
    };
    std::vector<Column>    columns;
    std::vector<Attribute> attributes;
  };
} // namespace hybeam
