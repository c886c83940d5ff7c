// HDF5 pieces shared by the writers in io/ (history.cc, hdf5_table.cc);
// private to io/, the only module that includes hdf5.h.
#pragma once

#include <hdf5.h>

#include <string>
#include <vector>

namespace hybeam
{
  namespace hdf5
  {
    /// A fixed-length string attribute @p name = @p value on @p object (an
    /// empty value is written as one space: HDF5 has no empty fixed-length
    /// string). Returns whether it was written.
    bool
    write_string_attribute(hid_t object, const std::string &name, const std::string &value);

    /// @p values as one buffer of fixed-length strings, each NUL-padded to
    /// the longest (at least 1); @p type gets the HDF5 string type (close it
    /// with H5Tclose).
    std::string
    fixed_length_strings(const std::vector<std::string> &values, hid_t &type);

    /// A 1-D attribute of fixed-length strings (each padded with NULs to the
    /// longest; an empty list is written as one blank). Returns whether it
    /// was written.
    bool
    write_string_list_attribute(hid_t                           object,
                                const std::string              &name,
                                const std::vector<std::string> &values);

    /// The text of a unit attribute: @p unit, or "1" for a number without unit.
    inline std::string
    unit_text(const std::string &unit)
    {
      return unit.empty() ? "1" : unit;
    }
  } // namespace hdf5
} // namespace hybeam
